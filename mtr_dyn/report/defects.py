"""The report's first section: the catalogue of engine defects the run found (the
document's ``defects``), one row per defect with its robots and bodies."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

#: Bodies shown per robot before "and N more" (a dropped subtree can name dozens).
BODIES_SHOWN = 6


def _bodies_text(bodies: list[str]) -> str:
    shown = ", ".join(bodies[:BODIES_SHOWN])
    more = len(bodies) - BODIES_SHOWN
    return shown + (f" and {more} more" if more > 0 else "")


def _bundle_text(did: Mapping[str, Any] | None) -> str:
    if not did:
        return ""
    if "skipped" in did:
        return f"not written: {did['skipped']}"
    how = "; ".join(n for n in did.get("steps") or () if n.startswith("not minimised"))
    return (f"{did['robot']}: {did['bodies_before']} -> {did['bodies_after']} bodies"
            f"{f' ({how})' if how else ''}; reproduce.py exits {did['exit']}")


def defect_rows(doc: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Per defect: ``id``, ``engine``, ``version``, ``kind``, ``summary``, ``robots``
    ([(robot, its bodies in words)]) and ``bundle`` (what ``--bundle`` wrote, in words;
    '' without it). Plain strings: the template escapes them."""
    out = []
    for d in doc.get("defects") or ():
        bodies = d.get("bodies") or {}
        out.append({
            "id": str(d.get("id", "")), "engine": str(d.get("engine", "")),
            "version": str(d.get("version", "")), "kind": str(d.get("kind", "")),
            "summary": str(d.get("summary", "")),
            "robots": [(str(r), _bodies_text([str(b) for b in bodies.get(r) or []]))
                       for r in d.get("robots") or ()],
            "bundle": _bundle_text(d.get("bundle")),
        })
    return out


__all__ = ["BODIES_SHOWN", "defect_rows"]
