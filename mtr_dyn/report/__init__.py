"""The HTML discrepancy report: one self-contained page from a cross-check document.

``write_report(doc, out_dir)`` writes ``out_dir/index.html`` and ``out_dir/results.json``
together (both from the same run, or neither: see its docstring). The page needs no
network: styles are inline, plots are inline SVG from matplotlib. Every name (robot,
link, joint) comes from input files and reaches the page only through Jinja2's
autoescaping or matplotlib's SVG text escaping; nothing from the input is marked safe.
Both files carry the published form of the document (:mod:`.public`): no lone
surrogates, no absolute paths of the machine that ran it.

A robot's ``status`` is ``disagree``, ``invalid`` (its model has a finding of severity
error, whatever the engines said), ``error``, ``vacuous`` (nothing with dynamics was
compared) or ``agree``. Its ``not_compared`` list (``quantity``, ``pair``, ``reason``)
names comparisons that were skipped: a quantity no pair compared is a "not compared"
cell, never coloured. Each comparison's ``tolerance`` is the one applied to it; the
summary's cell of a quantity is coloured by its worst pair against that pair's
tolerance and names the odd engine of the robot's ``votes`` (:mod:`.summary`). The
header lists the document's ``engines`` block; a robot's page its votes and
``engines_absent``. Documents without those keys (older runs) render too.
"""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path
from typing import Any

from mtr_dyn.atomic import write_files_together
from mtr_dyn.engines.base import AS_LOADED_ENGINE, ENGINES
from mtr_dyn.report.fault_table import fault_references, fault_rows
from mtr_dyn.report.plots import (
    PAIR_SHORT,
    distribution_svg,
    heatmap_svg,
    legend_svg,
    short_label,
)
from mtr_dyn.report.public import public
from mtr_dyn.report.snippet import snippet
from mtr_dyn.report.summary import (
    derivative_rows,
    engines_block,
    implementations,
    made_comparisons,
    not_compared,
    not_compared_groups,
    prose_list,
    ratio,
    summary_rows,
    vote_rows,
)

#: Robots that agree get plots only if they are among this many with the largest worst
#: error relative to tolerance (keeps the page small: SVG plots are ~30-80 KiB each).
PLOT_AGREEING = 3
#: A robot's "a quantity disagrees" findings (one per failed quantity and pair) are
#: listed open up to this many; more (ten pairs) go into a collapsed list.
OPEN_PER_PAIR_FINDINGS = 9
#: Statuses in the order the page groups them (problems first).
STATUSES: tuple[str, ...] = ("disagree", "invalid", "error", "vacuous", "agree")
#: Statuses the page counts only when a robot has them ("0 invalid" says nothing new
#: on a run of valid models).
COUNTED_WHEN_PRESENT: tuple[str, ...] = ("invalid",)
STATUS_ORDER = {s: i for i, s in enumerate(STATUSES)}
FINDING_LABELS = {
    "body_model_differs": "a body's model differs between engines",
    "quantity_disagrees": "a quantity disagrees",
    "mujoco_refused": "MuJoCo refused the URDF",
    "mujoco_raw_inertias": "MuJoCo compiled with bounds, raw inertias restored",
    "mujoco_importer_changed": "MuJoCo's importer changed an inertia",
    "engine_refused": "an engine refused the model",
    "engine_crashed": "an engine crashed: compared without it",
    "engine_log": "engine messages",
    "inertia_not_positive_definite": "inertia not positive definite",
    "inertia_triangle_inequality": "inertia violates the triangle inequality",
    "massless_moving_body": "moving body without mass",
    "ill_conditioned_mass_matrix": "ill-conditioned mass matrix",
    "not_compared": "not compared",
    "coriolis_matrix": "Coriolis matrix",
    "loader_note": "loader note",
    "mtr_dyn_failed": "mtr_dyn failed",
    "body_table_failed": "model table failed",
}


def _fmt_vec(x: list[float], prec: int = 5) -> str:
    return "[" + ", ".join(f"{v:.{prec}g}" for v in x) + "]"


def _worst_key(r: dict[str, Any]) -> float:
    """Worst error relative to its tolerance over the comparisons of a robot that were
    made (not those listed as not compared)."""
    return max((ratio(c) for c in made_comparisons(r)), default=0.0)


def _failed_by_quantity(comps: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The failed comparisons grouped by quantity (first-seen order): quantity, pairs
    [(pair, max_rel)]: one entry per quantity keeps ten pairs readable."""
    out: dict[str, list[tuple[str, float]]] = {}
    for c in comps:
        if not c["passed"]:
            out.setdefault(c["quantity"], []).append((c["pair"], float(c["max_rel"])))
    return [{"quantity": q, "pairs": ps} for q, ps in out.items()]


def _summary_rows(doc: dict[str, Any], quantities: list[str]) -> list[dict[str, Any]]:
    """One row per robot, one cell per quantity (see :mod:`.summary`), problems first."""
    return summary_rows(doc, quantities, STATUS_ORDER)


#: Columns of the per-body table, in order (keys of the results' ``body_table`` rows).
BODY_SOURCES = ("urdf", "mtr_dyn", *(r.name for r in ENGINES), "as_loaded")


def body_source_labels(r: dict[str, Any]) -> dict[str, str]:
    """Column headings of the per-body table: in an "as loaded" row the compared
    Pinocchio is the loader's model, and Pinocchio's column is Pinocchio from the URDF.
    Drake's and iDynTree's columns are their links as they parsed them, combined into
    our bodies (each engine's heading is its record's ``body_label``)."""
    labels = {s: s for s in BODY_SOURCES}
    labels["as_loaded"] = "as loaded"
    labels.update({rec.name: rec.body_label for rec in ENGINES})
    if r.get("source") == "as loaded":
        labels[AS_LOADED_ENGINE] = f"{AS_LOADED_ENGINE} (URDF)"
    return labels


def _finding_label(f: dict[str, Any]) -> str:
    """A finding's label: its kind in words, prefixed ``error:``/``warning:`` by its
    severity, and ``(line N)`` where the model file has its element."""
    label = FINDING_LABELS.get(f["kind"], f["kind"].replace("_", " "))
    severity = f.get("severity", "info")
    if severity != "info":
        label = f"{severity}: {label}"
    if f.get("line"):
        label += f" (line {f['line']})"
    return label


def _robot_context(i: int, r: dict[str, Any], with_plots: bool) -> dict[str, Any]:
    from mtr_dyn.validation.quantities import NAMES as QUANTITIES

    skipped = not_compared(r)
    comps = made_comparisons(r)
    body_rows = r.get("body_table") or []
    dof_names = list(r.get("dof_names") or [])
    ctx: dict[str, Any] = {
        "index": i,
        "id": f"robot-{i}",
        "r": r,
        "failed": _failed_by_quantity(comps),
        "not_compared": not_compared_groups(r, QUANTITIES),
        "absent": dict(r.get("engines_absent") or {}),
        "votes": vote_rows(r, QUANTITIES),
        "causes": list(r.get("causes") or []),
        "derivatives": derivative_rows(r),
        "findings": [
            {"label": _finding_label(f), **f}
            for f in r.get("findings", []) if f["kind"] != "quantity_disagrees"
        ],
        "per_pair": [
            {"label": FINDING_LABELS["quantity_disagrees"], **f}
            for f in r.get("findings", []) if f["kind"] == "quantity_disagrees"
        ],
        "differing": [b for b in body_rows if b.get("differs")],
        "others": [b for b in body_rows if not b.get("differs")],
        "sources": [s for s in BODY_SOURCES if any(s in b for b in body_rows)],
        "source_labels": body_source_labels(r),
        "heatmap": None,
        "distribution": None,
        "worst": None,
        "plots_left_out": not with_plots and bool(comps),
        "names_cut": any(short_label(n) != n for n in dof_names),
    }
    quantities = [q for q in QUANTITIES if any(c["quantity"] == q for c in comps)]
    worst = {k: w for k, w in (r.get("worst") or {}).items()
             if (k, w.get("pair")) not in skipped}
    if worst:
        def ratio(item):
            qn, w = item
            c = next((c for c in comps if c["quantity"] == qn and c["pair"] == w["pair"]), None)
            return w["max_rel"] / (c["tolerance"] if c else 1.0)

        qn, w = max(worst.items(), key=ratio)
        ctx["worst"] = {
            "quantity": qn,
            **w,
            "q_text": _fmt_vec(w["q"], 6),
            "v_text": _fmt_vec(w["v"], 6),
            "a_text": _fmt_vec(w["a"], 6),
            "snippet": snippet(r, qn, w),
        }
    if with_plots:
        deltas = {p: d for p, d in (r.get("mass_matrix_delta") or {}).items()
                  if ("mass_matrix", p) not in skipped}
        if deltas:
            mm = {c["pair"]: c["max_rel"] for c in comps if c["quantity"] == "mass_matrix"}
            pair = max(deltas, key=lambda p: mm.get(p, 0.0))
            ctx["heatmap"] = heatmap_svg(
                deltas[pair], dof_names,
                f"|ΔM| {PAIR_SHORT.get(pair, pair)} at its worst sample", f"heat{i}",
            )
            ctx["heatmap_pair"] = pair
        if comps:
            ctx["distribution"] = distribution_svg(comps, quantities, f"dist{i}")
    return ctx


def render(doc: dict[str, Any], plot_agreeing: int = PLOT_AGREEING) -> str:
    """The page as a string.

    Args:
        doc: a cross-check document (``validation.results_document``); its strings are
            shown as given (``write_report`` passes the published form).
        plot_agreeing: how many agreeing robots get plots (those whose worst error is
            closest to its tolerance); every other robot gets them.
    """
    import platform

    import jinja2

    from mtr_dyn.report.defects import defect_rows
    from mtr_dyn.validation.quantities import NAMES as QUANTITIES

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("mtr_dyn", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["fmt_vec"] = _fmt_vec
    env.filters["g"] = lambda x, p=4: f"{x:.{p}g}"
    tols = doc.get("tolerances") or {}
    robots = doc.get("robots", [])
    ranked = sorted((i for i, r in enumerate(robots) if r["status"] == "agree"),
                    key=lambda i: -_worst_key(robots[i]))
    plot_agree = set(ranked[: max(plot_agreeing, 0)])
    contexts = [
        _robot_context(i, r, r["status"] != "agree" or i in plot_agree)
        for i, r in enumerate(robots)
    ]
    contexts.sort(key=lambda c: (STATUS_ORDER.get(c["r"]["status"], len(STATUSES)), c["index"]))
    counts = {s: sum(r["status"] == s for r in robots) for s in STATUSES}
    versions = dict(doc.get("versions") or {})
    versions.setdefault("python", platform.python_version())
    return env.get_template("report.html.j2").render(
        doc=doc,
        run_id=str(doc.get("run_id", "")),
        versions=versions,
        tolerances=tols,
        quantities=list(QUANTITIES),
        engines=engines_block(doc),
        against=prose_list(n for n in implementations(doc) if n != "mtr_dyn"),
        rows=_summary_rows(doc, list(QUANTITIES)),
        robots=contexts,
        statuses=[s for s in STATUSES if counts[s] or s not in COUNTED_WHEN_PRESENT],
        counts=counts,
        legend=legend_svg(),
        open_per_pair=OPEN_PER_PAIR_FINDINGS,
        plot_agreeing=max(plot_agreeing, 0),
        n_agree=len(ranked),
        plotted_agree=[robots[i]["name"] for i in ranked[: max(plot_agreeing, 0)]],
        drift=drift_context(doc.get("references")),
        fault_injection=fault_rows(doc.get("fault_injection") or []),
        fault_references=fault_references(doc.get("fault_injection") or []),
        defects=defect_rows(doc),
    )


def drift_context(refs: dict[str, Any] | None) -> dict[str, Any] | None:
    """The reference-drift section (``report --references``): per verified robot its
    anchor, whether anything moved, and the drifts; None without a references folder."""
    if not refs:
        return None
    robots = list(refs.get("robots") or [])
    drifts = list(refs.get("drifts") or [])
    rows = [
        {
            "robot": name,
            "anchor": f"drift-{i}",
            "drifts": [d for d in drifts if d.get("robot") == name],
        }
        for i, name in enumerate(robots)
    ]
    return {
        "dir": refs.get("dir", ""),
        "status": refs.get("status", ""),
        "errors": list(refs.get("errors") or []),
        "rows": rows,
        "anchors": {r["robot"]: r for r in rows},
    }


def write_report(
    doc: dict[str, Any], out_dir: str | os.PathLike[str], plot_agreeing: int = PLOT_AGREEING
) -> Path:
    """Write ``out_dir/index.html`` and ``out_dir/results.json`` together; returns the
    HTML path.

    Both files are rendered and encoded first, from the published form of ``doc``
    (:func:`.public.public`: surrogate escapes as backslash escapes, paths relative to
    example-robot-data, the current folder or ``~``) with a fresh ``run_id`` that both
    carry (``<meta name="mtr-dyn-run">`` and ``"run_id"``). Only then is anything
    written: with :func:`mtr_dyn.atomic.write_files_together`, into a new hidden run
    folder ``out_dir/.mtr_dyn-run-*``, committed by one atomic switch of the link
    ``out_dir/.mtr_dyn-current``, through which ``index.html`` and ``results.json``
    are links. A kill at any instant leaves the old pair or the new one; a failure
    before the commit (bad text, full disk) leaves the old pair. The next run removes
    what a killed run left behind. Nothing else in ``out_dir`` is touched; only the
    leaf folder ``out_dir`` is created.
    """
    published = public(doc)
    published["run_id"] = secrets.token_hex(8)
    html = render(published, plot_agreeing)
    files = {
        "index.html": html.encode("utf-8"),
        "results.json": json.dumps(published, indent=1, allow_nan=False,
                                   default=str).encode("utf-8"),
    }
    return write_files_together(out_dir, files)["index.html"]


__all__ = ["OPEN_PER_PAIR_FINDINGS", "PLOT_AGREEING", "STATUSES", "render", "write_report"]
