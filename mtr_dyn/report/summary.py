"""The report's summary matrix, engines block and votes, from a cross-check document.

One row per robot and one cell per quantity. A cell shows the worst relative error over
the pairs that compared the quantity and is coloured by the worst pair: the largest
``max_rel / tolerance``, each comparison against the tolerance applied to it. Where the
robot's vote for the quantity names an odd engine (``votes``, verdict ``odd_one_out``)
the cell names it; where the vote found no majority, the cell says so. A quantity no
pair compared is "not compared" (the reasons in the tooltip), never agreement.

Documents written before the five implementations (no ``engines``, ``votes``,
``engines_absent``) render too: the missing keys read as empty.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from typing import Any

from mtr_dyn.engines.base import ENGINES, MJCF_REFERENCE
from mtr_dyn.report.plots import cell_style

#: The label of a pair whose derivatives were compared with a finite-difference
#: reference (``RobotResult.finite_difference_pairs``; same text as
#: ``validation.results.FINITE_DIFFERENCE_LABEL``, a test checks they agree).
FD_LABEL = "finite-difference reference"
#: Tolerance assumed for a quantity missing from the document's "tolerances".
DEFAULT_TOLERANCE = 1e-10
#: The reference engines, in the order of ``validation.results.REFERENCE_ENGINES``
#: (used where that name does not exist yet, or the document has no engines block).
REFERENCES: tuple[str, ...] = tuple(rec.name for rec in ENGINES)
#: How the page writes each implementation in prose (the engines' record titles).
LABELS = {"mtr_dyn": "mtr_dyn", **{rec.name: rec.title for rec in ENGINES}}
#: Verdicts that mark a vote's row on the page: someone differs, or no one can tell.
FLAGGED_VERDICTS = ("odd_one_out", "minority", "no_majority", "reference_decides")
#: Verdicts of a vote (``RobotResult.votes``), in words.
VERDICTS = {
    "agree": "all agree",
    "odd_one_out": "one differs from all the others",
    "minority": "a minority differs from the majority",
    "no_majority": "no majority",
    "too_few": "too few to vote (fewer than three implementations compared it)",
    "reference_decides": f"no majority; {MJCF_REFERENCE.title}'s compiler, which defines "
    "MJCF, decides",
}


def derivative_quantities() -> tuple[str, ...]:
    """The derivative quantities, from the table (``validation.quantities``; read when a
    page is made, so that importing the report does not import the validation side)."""
    from mtr_dyn.validation import quantities

    return quantities.DERIVATIVE_NAMES


def reference_engines() -> tuple[str, ...]:
    """``validation.results.REFERENCE_ENGINES`` where it exists, else :data:`REFERENCES`."""
    from mtr_dyn.validation import results

    return tuple(getattr(results, "REFERENCE_ENGINES", REFERENCES))


def pairs_of_robot(r: dict[str, Any]) -> list[str]:
    """The pairs a robot's result mentions (compared or not), in first-seen order."""
    seen: dict[str, None] = {}
    for entry in itertools.chain(r.get("comparisons") or [], r.get("not_compared") or []):
        seen.setdefault(entry["pair"], None)
    return list(seen)


def not_compared(r: dict[str, Any]) -> dict[tuple[str, str], str]:
    """(quantity, pair) -> reason, for the comparisons a robot's result skipped."""
    return {(n["quantity"], n["pair"]): n.get("reason", "") for n in r.get("not_compared") or []}


def made_comparisons(r: dict[str, Any]) -> list[dict[str, Any]]:
    """The comparisons that were made (those listed as not compared left out)."""
    skipped = not_compared(r)
    return [c for c in r.get("comparisons") or [] if (c["quantity"], c["pair"]) not in skipped]


def ratio(c: dict[str, Any], default_tol: float = DEFAULT_TOLERANCE) -> float:
    """A comparison's error relative to the tolerance applied to it."""
    return float(c["max_rel"]) / max(float(c.get("tolerance", default_tol)), 1e-300)


def short_error(x: float) -> str:
    """A relative error in few characters: "6e-4"; "=" for exactly equal (a "0" would
    read as 10⁰), "inf" for an infinite one."""
    if not math.isfinite(x):
        return "inf"
    if x <= 0:
        return "="
    mantissa, exponent = f"{x:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def vote_mark(vote: dict[str, Any] | None) -> str | None:
    """What a summary cell says of its vote: the odd engine, the minority, or that there
    is no majority; None where all agree or too few voted."""
    if not vote:
        return None
    verdict = vote.get("verdict")
    if verdict == "odd_one_out" and vote.get("odd"):
        return f"{vote['odd']} ✗"
    if verdict in ("minority", "reference_decides") and vote.get("minority"):
        return ", ".join(vote["minority"]) + " ✗"
    if verdict == "no_majority":
        return "no majority"
    return None


def _grouped_reasons(skipped: dict[str, str]) -> str:
    """"pair, pair: reason; pair: reason" with the pairs of one reason together."""
    by_reason: dict[str, list[str]] = {}
    for pair, why in skipped.items():
        by_reason.setdefault(why or "no reason given", []).append(pair)
    return "; ".join(f"{', '.join(ps)}: {why}" for why, ps in by_reason.items())


def quantity_cell(qn: str, comps: Sequence[dict[str, Any]], skipped: dict[str, str],
                  vote: dict[str, Any] | None, default_tol: float,
                  fd_pairs: Iterable[str] = ()) -> dict[str, Any]:
    """One summary cell for quantity ``qn`` of one robot.

    Args:
        comps: the comparisons of ``qn`` that were made (any pairs).
        skipped: pair -> reason, the pairs that did not compare ``qn``.
        vote: the robot's vote for ``qn``, or None.
        default_tol: the quantity's default tolerance (a cell whose worst pair had
            another one is marked).
        fd_pairs: the robot's pairs with a finite-difference reference.

    Returns:
        text, vote (the vote mark or None), cls, style, title, failed, mark (tolerance
        other than the default), fd (a derivative some pair compared with a
        finite-difference reference).
    """
    if not comps:
        why = (_grouped_reasons(skipped) if skipped
               else "no values (an engine did not load or the check failed)")
        return {"text": "nc", "vote": None, "cls": "nc", "style": "", "failed": False,
                "mark": False, "fd": False, "title": f"{qn}: not compared: {why}"}
    fd = sorted({c["pair"] for c in comps} & set(fd_pairs)) if qn in derivative_quantities() else []
    worst = max(comps, key=lambda c: ratio(c, default_tol))
    tol = float(worst.get("tolerance", default_tol))
    widened = not _same(tol, default_tol)
    n_pairs = len({c["pair"] for c in comps})
    title = (f"{qn}: worst pair {worst['pair']} {float(worst['max_rel']):.2e} "
             f"(tolerance applied {tol:.1e}" + (f", default {default_tol:.0e})" if widened else ")")
             + f"; {n_pairs} of {n_pairs + len(skipped)} pairs compared")
    if fd:
        title += f"; {FD_LABEL} (compared within its own tolerance): {', '.join(fd)}"
    if skipped:
        title += f"; not compared: {_grouped_reasons(skipped)}"
    if vote and vote.get("text"):
        title += f"; vote: {vote['text']}"
    elif vote and vote.get("verdict"):
        title += f"; vote: {VERDICTS.get(vote['verdict'], vote['verdict'])}"
    return {
        "text": short_error(float(worst["max_rel"])),
        "vote": vote_mark(vote),
        "cls": "",
        "style": cell_style(float(worst["max_rel"]), tol),
        "title": title,
        "failed": any(not c.get("passed", True) for c in comps),
        "mark": widened,
        "fd": bool(fd),
    }


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-12 * max(abs(a), abs(b))


def votes_by_quantity(r: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """A robot's votes (``votes``, absent in older documents) by quantity."""
    return {v["quantity"]: v for v in r.get("votes") or [] if "quantity" in v}


def summary_rows(doc: dict[str, Any], quantities: Sequence[str],
                 order: dict[str, int]) -> list[dict[str, Any]]:
    """One row per robot (index, name, status, engines, cells: one per quantity), sorted
    by status in ``order`` (problems first), then by the document's order."""
    tols = doc.get("tolerances") or {}
    rows = []
    for i, r in enumerate(doc.get("robots", [])):
        made = made_comparisons(r)
        skipped = not_compared(r)
        votes = votes_by_quantity(r)
        fd_pairs = list(r.get("finite_difference_pairs") or [])
        cells = []
        for qn in quantities:
            comps = [c for c in made if c["quantity"] == qn]
            done = {c["pair"] for c in comps}
            skip = {p: why for (q, p), why in skipped.items() if q == qn and p not in done}
            cells.append(quantity_cell(qn, comps, skip, votes.get(qn),
                                       float(tols.get(qn, DEFAULT_TOLERANCE)), fd_pairs))
        loaded = list(r.get("engines_loaded") or [])
        absent = dict(r.get("engines_absent") or {})
        title = "compared: " + (", ".join(loaded) or "none")
        if absent:
            title += "; absent: " + "; ".join(f"{k}: {v}" for k, v in absent.items())
        rows.append({"index": i, "name": r["name"], "status": r["status"], "cells": cells,
                     "engines": len(loaded), "engines_title": title})
    rows.sort(key=lambda x: (order.get(x["status"], len(order)), x["index"]))
    return rows


def not_compared_groups(r: dict[str, Any], quantities: Sequence[str]) -> list[dict[str, Any]]:
    """A robot's ``not_compared`` grouped by reason, then by pair: [{reason, pairs:
    [{pair, quantities (text: "every quantity" when all of ``quantities``)}]}]."""
    by_reason: dict[str, dict[str, list[str]]] = {}
    for n in r.get("not_compared") or []:
        why = n.get("reason") or "no reason given"
        by_reason.setdefault(why, {}).setdefault(n["pair"], []).append(n["quantity"])
    out = []
    for why, pairs in by_reason.items():
        items = []
        for pair, qs in pairs.items():
            every = set(quantities) <= set(qs)
            items.append({"pair": pair, "quantities": "every quantity" if every else ", ".join(qs)})
        out.append({"reason": why, "pairs": items})
    return out


def derivative_rows(r: dict[str, Any]) -> list[dict[str, Any]]:
    """The robot's comparisons of the derivative quantities, one row per quantity and
    pair: quantity, pair, max_rel, tolerance, passed, reference (:data:`FD_LABEL` for
    a pair with a finite-difference reference, else "exact") and methods (each
    implementation's ``derivative_method``, "?" where the document has none)."""
    fd = set(r.get("finite_difference_pairs") or [])
    methods = dict(r.get("derivative_methods") or {})
    order = {q: i for i, q in enumerate(derivative_quantities())}
    rows = [
        {"quantity": c["quantity"], "pair": c["pair"], "max_rel": float(c["max_rel"]),
         "tolerance": float(c.get("tolerance", DEFAULT_TOLERANCE)),
         "passed": bool(c.get("passed", True)),
         "reference": FD_LABEL if c["pair"] in fd else "exact",
         "methods": " ~ ".join(methods.get(n, "?") for n in c["pair"].split("~"))}
        for c in made_comparisons(r) if c["quantity"] in order
    ]
    return sorted(rows, key=lambda x: order[x["quantity"]])


# ------------------------------------------------------------- engines block --
def engines_block(doc: dict[str, Any]) -> list[dict[str, str]]:
    """Per reference engine: name, label, state ("installed", "not installed", "not
    selected", "not recorded") and the text the header shows (version or message).

    From the document's ``engines`` block; a document without one gives what its
    ``versions`` say (Pinocchio and MuJoCo only: the others were not recorded)."""
    block = doc.get("engines")
    versions = doc.get("versions") or {}
    names = list(reference_engines())
    if isinstance(block, dict):
        names += [n for n in block if n not in names]
    out = []
    for name in names:
        entry = block.get(name) if isinstance(block, dict) else None
        if entry is not None:
            message = entry.get("message")
            if not entry.get("selected", True):
                state, text = "not selected", "not selected"
            elif not entry.get("installed", False):
                state, text = "not installed", "not installed"
            else:
                state, text = "installed", str(entry.get("version") or "installed")
            if message:
                text += f" ({message})"
        elif name in versions:
            installed = versions[name] != "not installed"
            state = "installed" if installed else "not installed"
            text = str(versions[name])
        else:
            state, text = "not recorded", "not recorded in this document"
        out.append({"name": name, "label": LABELS.get(name, name), "state": state,
                    "text": text})
    return out


def implementations(doc: dict[str, Any]) -> list[str]:
    """The implementations the run compared: the document's ``implementations``, else
    mtr_dyn and the installed engines of :func:`engines_block`."""
    given = doc.get("implementations")
    if given:
        return [str(x) for x in given]
    return ["mtr_dyn"] + [e["name"] for e in engines_block(doc) if e["state"] == "installed"]


def prose_list(names: Iterable[str]) -> str:
    """"A, B and C" with the implementations' labels."""
    words = [LABELS.get(n, n) for n in names]
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " and " + words[-1]


# ---------------------------------------------------------------------- votes --
def vote_rows(r: dict[str, Any], quantities: Sequence[str]) -> list[dict[str, Any]]:
    """A robot's votes in the order of ``quantities`` (others after), each with the
    verdict in words and its groups as text."""
    votes = votes_by_quantity(r)
    order = [q for q in quantities if q in votes] + [q for q in votes if q not in quantities]
    out = []
    for q in order:
        v = votes[q]
        verdict = v.get("verdict", "")
        words = VERDICTS.get(verdict, verdict)
        if verdict == "odd_one_out" and v.get("odd"):
            words = f"{v['odd']} differs from all the others"
        elif verdict == "minority" and v.get("minority"):
            words = f"{', '.join(v['minority'])} differ from the majority"
        elif verdict == "reference_decides" and v.get("minority"):
            verb = "differs" if len(v["minority"]) == 1 else "differ"
            title = LABELS.get(v.get("reference") or MJCF_REFERENCE.name, MJCF_REFERENCE.title)
            words = (f"no majority; {title}'s compiler defines MJCF: "
                     f"{', '.join(v['minority'])} {verb} from it")
        groups = [" = ".join(g) for g in v.get("groups") or []]
        out.append({
            "quantity": q,
            "verdict": verdict,
            "words": words,
            "groups": groups,
            "worst_pair": v.get("worst_pair"),
            "worst_rel": v.get("worst_rel"),
            "tolerance": v.get("tolerance"),
            "text": v.get("text") or "",
            "flagged": verdict in FLAGGED_VERDICTS,
        })
    return out


__all__ = [
    "DEFAULT_TOLERANCE",
    "FD_LABEL",
    "LABELS",
    "REFERENCES",
    "VERDICTS",
    "derivative_quantities",
    "derivative_rows",
    "engines_block",
    "implementations",
    "made_comparisons",
    "not_compared",
    "not_compared_groups",
    "pairs_of_robot",
    "prose_list",
    "quantity_cell",
    "ratio",
    "reference_engines",
    "short_error",
    "summary_rows",
    "vote_mark",
    "vote_rows",
]
