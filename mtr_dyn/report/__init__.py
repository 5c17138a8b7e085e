"""The HTML discrepancy report: one self-contained page from a cross-check document.

``write_report(doc, out_dir)`` writes ``out_dir/index.html`` and ``out_dir/results.json``
together (both from the same run, or neither: see its docstring). The page needs no
network: styles are inline, plots are inline SVG from matplotlib. Every name (robot,
link, joint) comes from input files and reaches the page only through Jinja2's
autoescaping or matplotlib's SVG text escaping; nothing from the input is marked safe.
Both files carry the published form of the document (:mod:`.public`): no lone
surrogates, no absolute paths of the machine that ran it.

A robot's ``status`` is ``disagree``, ``error``, ``vacuous`` (nothing with dynamics was
compared) or ``agree``. Its ``not_compared`` list (``quantity``, ``pair``, ``reason``)
names comparisons that were skipped: shown as "not compared" cells, never coloured.
Each comparison's ``tolerance`` is the one applied to it; cells are coloured against it.
"""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path
from typing import Any

from ..atomic import write_files_together
from .plots import (
    PAIR_SHORT,
    cell_style,
    distribution_svg,
    heatmap_svg,
    legend_svg,
    log10_error,
    short_label,
)
from .public import public
from .snippet import snippet

#: Robots that agree get plots only if they are among this many with the largest worst
#: error relative to tolerance (keeps the page small: SVG plots are ~30-80 KiB each).
PLOT_AGREEING = 3
#: Statuses in the order the page groups them (problems first).
STATUSES: tuple[str, ...] = ("disagree", "error", "vacuous", "agree")
STATUS_ORDER = {s: i for i, s in enumerate(STATUSES)}
#: Tolerance assumed for a quantity missing from the document's "tolerances".
DEFAULT_TOLERANCE = 1e-10
FINDING_LABELS = {
    "body_model_differs": "a body's model differs between engines",
    "quantity_disagrees": "a quantity disagrees",
    "mujoco_refused": "MuJoCo refused the URDF",
    "mujoco_raw_inertias": "MuJoCo compiled with bounds, raw inertias restored",
    "mujoco_importer_changed": "MuJoCo's importer changed an inertia",
    "engine_refused": "an engine refused the model",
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
    skipped = _not_compared(r)
    return max(
        (c["max_rel"] / max(c["tolerance"], 1e-300) for c in r.get("comparisons", [])
         if (c["quantity"], c["pair"]) not in skipped),
        default=0.0,
    )


def _not_compared(r: dict[str, Any]) -> dict[tuple[str, str], str]:
    return {(n["quantity"], n["pair"]): n.get("reason", "") for n in r.get("not_compared") or []}


def _cell(qn: str, p: str, c: dict[str, Any] | None, skipped: str | None,
          default_tol: float) -> dict[str, Any]:
    """One summary cell: text, CSS, tooltip, failed and widened-tolerance flags."""
    if skipped is not None:
        return {"text": "nc", "cls": "nc", "style": "", "failed": False, "mark": False,
                "title": f"{qn} {p}: not compared: {skipped or 'no reason given'}"}
    if c is None:
        return {"text": "–", "cls": "", "style": "", "failed": False, "mark": False,
                "title": f"{qn} {p}: no value (an engine did not load or failed)"}
    tol = float(c.get("tolerance", default_tol))
    widened = not _same(tol, default_tol)
    title = f"{qn} {p}: {c['max_rel']:.2e} (tolerance applied {tol:.1e}"
    title += f", default {default_tol:.0e})" if widened else ")"
    return {
        # exactly equal: "=" (a "0" would read as 10⁰)
        "text": f"{round(log10_error(c['max_rel'])):d}" if c["max_rel"] > 0 else "=",
        "cls": "",
        "style": cell_style(c["max_rel"], tol),
        "title": title,
        "failed": not c["passed"],
        "mark": widened,
    }


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= 1e-12 * max(abs(a), abs(b))


def _summary_rows(doc: dict[str, Any], quantities: list[str], pairs: list[str]):
    rows = []
    tols = doc.get("tolerances") or {}
    for i, r in enumerate(doc.get("robots", [])):
        by = {(c["quantity"], c["pair"]): c for c in r.get("comparisons", [])}
        skipped = _not_compared(r)
        cells = [
            _cell(qn, p, by.get((qn, p)), skipped.get((qn, p)),
                  float(tols.get(qn, DEFAULT_TOLERANCE)))
            for qn in quantities for p in pairs
        ]
        rows.append({"index": i, "name": r["name"], "status": r["status"], "cells": cells})
    rows.sort(key=lambda x: (STATUS_ORDER.get(x["status"], len(STATUSES)), x["index"]))
    return rows


#: Columns of the per-body table, in order (keys of the results' ``body_table`` rows).
BODY_SOURCES = ("urdf", "mtr_dyn", "pinocchio", "mujoco", "as_loaded")


def body_source_labels(r: dict[str, Any]) -> dict[str, str]:
    """Column headings of the per-body table: in an "as loaded" row the compared
    Pinocchio is the loader's model, and the "pinocchio" column is Pinocchio from the URDF."""
    labels = {s: s for s in BODY_SOURCES}
    labels["as_loaded"] = "as loaded"
    if r.get("source") == "as loaded":
        labels["pinocchio"] = "pinocchio (URDF)"
    return labels


def _robot_context(i: int, r: dict[str, Any], with_plots: bool) -> dict[str, Any]:
    from ..validation import QUANTITIES

    skipped = _not_compared(r)
    comps = [c for c in r.get("comparisons", []) if (c["quantity"], c["pair"]) not in skipped]
    body_rows = r.get("body_table") or []
    dof_names = list(r.get("dof_names") or [])
    ctx: dict[str, Any] = {
        "index": i,
        "id": f"robot-{i}",
        "r": r,
        "failed": [c for c in comps if not c["passed"]],
        "not_compared": list(r.get("not_compared") or []),
        "findings": [
            {"label": FINDING_LABELS.get(f["kind"], f["kind"].replace("_", " ")), **f}
            for f in r.get("findings", [])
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

    from ..validation import PAIRS, QUANTITIES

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
        pairs=list(PAIRS),
        pair_short=PAIR_SHORT,
        rows=_summary_rows(doc, list(QUANTITIES), list(PAIRS)),
        robots=contexts,
        statuses=STATUSES,
        counts=counts,
        legend=legend_svg(),
        plot_agreeing=max(plot_agreeing, 0),
        n_agree=len(ranked),
        plotted_agree=[robots[i]["name"] for i in ranked[: max(plot_agreeing, 0)]],
        fault_injection=doc.get("fault_injection") or [],
    )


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


__all__ = ["PLOT_AGREEING", "STATUSES", "render", "write_report"]
