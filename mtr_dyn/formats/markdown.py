"""A Markdown summary of a results document, for a pull request or
``$GITHUB_STEP_SUMMARY``: one table row per robot (status, worst error, the vote's
odd engine, the failed quantities), then one line per cause (the element and its line,
the bodies and the failed quantities it explains)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from mtr_dyn.engines.base import MJCF_REFERENCE
from mtr_dyn.validation.causes import cause_text, group_failures
from mtr_dyn.validation.quantities import NAMES as QUANTITIES
from mtr_dyn.validation.results import STATUSES

_MARK = {"agree": "✅", "disagree": "❌", "vacuous": "⚠️", "error": "⚠️", "invalid": "❌"}


def cell(text: object) -> str:
    """``text`` safe in a table cell: one line, ``|`` and backslash escaped, and
    ``<``, ``>``, ``&`` as entities (GitHub renders inline HTML)."""
    s = " ".join(str(text).split())
    s = s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return s.replace("\\", "\\\\").replace("|", "\\|").replace("`", "\\`") or " "


def _odd(robot: Mapping[str, Any]) -> str:
    """Who the votes outvote, with the body they name: ``mtr_dyn (body 'link3')``."""
    out: list[str] = []
    for v in robot.get("votes", []):
        if v["verdict"] == "no_majority":
            out.append("no majority")
        elif v["verdict"] in ("odd_one_out", "minority", "reference_decides"):
            who = ", ".join(v["minority"])
            if v["verdict"] == "reference_decides":  # a tie MuJoCo's compiled model broke
                ref = v.get("reference") or MJCF_REFERENCE.name
                who += f" (differ from {ref}, which defines MJCF)"
            out.append(f"{who} (body {v['body']!r})" if v.get("body") else who)
    return "; ".join(dict.fromkeys(out)) or "–"


def robot_row(robot: Mapping[str, Any]) -> str:
    comps = robot.get("comparisons", [])
    if comps:
        w = max(comps, key=lambda c: c["max_rel"])
        worst = f"{w['max_rel']:.1e} ({w['pair']})"
    else:
        worst = "–"
    failed = sorted({c["quantity"] for c in comps if not c["passed"]}, key=QUANTITIES.index)
    status = f"{_MARK.get(robot['status'], '')} {robot['status']}".strip()
    if robot.get("error"):
        status += ": " + str(robot["error"])
    cells = (robot["name"], status, worst, _odd(robot), ", ".join(failed) or "–")
    return "| " + " | ".join(cell(c) for c in cells) + " |"


def cause_lines(robot: Mapping[str, Any]) -> list[str]:
    """One list item per cause of a robot that explains a failed comparison:
    ``- **robot**: text (link 'X', line N); bodies ...; quantities ...``."""
    failed = [(c["quantity"], c["pair"]) for c in robot.get("comparisons", []) if not c["passed"]]
    groups, _ = group_failures(robot.get("causes") or [], failed)
    out = []
    for cause, fs in groups:
        first = (cause.get("elements") or [{}])[0]
        at = f" ({first.get('tag')} {first.get('name')!r}, line {first['line']})" if first.get(
            "line") else ""
        quantities = ", ".join(dict.fromkeys(q for q, _ in fs))
        text = (f"{cause_text(cause, quantities=False)}{at}; bodies "
                f"{', '.join(cause['bodies'])}; {len(fs)} failed pairs of {quantities}")
        out.append(f"- **{cell(robot['name'])}**: {cell(text)}")
    return out


def to_markdown(doc: Mapping[str, Any]) -> str:
    """A heading with the counts, the table, and the implementations compared."""
    robots = doc["robots"]
    counts = {s: sum(r["status"] == s for r in robots) for s in STATUSES}
    said = ", ".join(
        f"{n} {s}" for s, n in counts.items() if n or s not in ("vacuous", "invalid")
    )
    lines = [
        f"### mtr-dyn check: {len(robots)} robots, {said}",
        "",
        "| robot | status | worst relative error | odd engine (vote) | failed quantities |",
        "|---|---|---|---|---|",
        *(robot_row(r) for r in robots),
        "",
    ]
    causes = [line for r in robots for line in cause_lines(r)]
    if causes:
        lines += ["Causes (one per difference, at the element that causes it):", "", *causes, ""]
    versions = doc.get("versions", {})
    impl = [f"{n} {versions.get(n, '')}".strip() for n in doc.get("implementations", [])]
    tolerances = doc.get("tolerances") or {}
    tol = f", relative tolerance {max(tolerances.values()):.0e}" if tolerances else ""
    lines.append(
        f"Compared: {cell(', '.join(impl))}; {doc.get('samples')} samples, "
        f"seed {doc.get('seed')}{tol}."
    )
    lines += model_lines(robots)
    return "\n".join(lines) + "\n"


def model_lines(robots: list[Mapping[str, Any]]) -> list[str]:
    """A list of the model findings of severity error or warning, one item each:
    ``- ❌ **error** robot: kind on 'body' (file:line): detail``; none: no lines."""
    from mtr_dyn.formats import model_finding_text

    items = [
        f"- {'❌' if f['severity'] == 'error' else '⚠️'} **{f['severity']}** "
        f"{cell(r['name'])}: {cell(model_finding_text(f, short=True).split(' ', 1)[1])}"
        for r in robots
        for f in r.get("findings", [])
        if f.get("severity") in ("error", "warning")
    ]
    if not items:
        return []
    return ["", "Model findings (error: the model is invalid; warning: valid but suspect):",
            "", *items]
