"""The HTML discrepancy report: one self-contained page from a cross-check document.

``write_report(doc, out_dir)`` writes ``out_dir/index.html`` and ``out_dir/results.json``
(each atomically) and nothing else. The page needs no network: styles are inline,
plots are inline SVG from matplotlib. Every name (robot, link, joint) comes from input
files and reaches the page only through Jinja2's autoescaping or matplotlib's SVG text
escaping; nothing from the input is marked safe.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
from pathlib import Path
from typing import Any

from markupsafe import Markup

from .atomic import write_text_atomic

#: Robots that agree get plots only if they are among this many with the largest
#: worst error relative to tolerance (keeps the page small: SVG plots are ~30-80 KiB).
PLOT_AGREEING = 3
#: Colour scale of the summary cells: log10 of the relative error.
LOG_MIN, LOG_MAX = -17.0, 0.0
#: Heat maps larger than this many dofs get every k-th tick label only.
MAX_TICK_LABELS = 40
STATUS_ORDER = {"disagree": 0, "error": 1, "agree": 2}
PAIR_SHORT = {
    "mtr_dyn~pinocchio": "ours~pin",
    "mtr_dyn~mujoco": "ours~mj",
    "pinocchio~mujoco": "pin~mj",
}
FINDING_LABELS = {
    "body_model_differs": "a body's model differs between engines",
    "quantity_disagrees": "a quantity disagrees",
    "mujoco_refused": "MuJoCo refused the URDF",
    "mujoco_raw_inertias": "MuJoCo compiled with bounds, raw inertias restored",
    "mujoco_importer_changed": "MuJoCo's importer changed an inertia",
    "engine_refused": "an engine refused the model",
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


# ------------------------------------------------------------------ colours --
def _cmap_norm():
    import matplotlib.colors as mcolors
    from matplotlib import colormaps

    return colormaps["RdYlGn_r"], mcolors.TwoSlopeNorm(vmin=LOG_MIN, vcenter=-10.0, vmax=LOG_MAX)


def _norm_for(tol: float):
    import matplotlib.colors as mcolors

    centre = min(max(math.log10(tol), LOG_MIN + 1), LOG_MAX - 1)
    return mcolors.TwoSlopeNorm(vmin=LOG_MIN, vcenter=centre, vmax=LOG_MAX)


def log10_error(x: float) -> float:
    """log10 of a relative error, clipped to the colour scale (0 maps to its bottom)."""
    if not math.isfinite(x):
        return LOG_MAX
    return min(max(math.log10(x) if x > 0 else LOG_MIN, LOG_MIN), LOG_MAX)


def cell_style(rel: float, tol: float) -> str:
    """CSS background/foreground for a summary cell (text stays readable)."""
    import matplotlib.colors as mcolors

    cmap, _ = _cmap_norm()
    r, g, b, _a = cmap(_norm_for(tol)(log10_error(rel)))
    lum = 0.299 * r + 0.587 * g + 0.114 * b
    fg = "#000" if lum > 0.5 else "#fff"
    return f"background:{mcolors.to_hex((r, g, b))};color:{fg}"


# ------------------------------------------------------------------ plots --
def _svg(fig: Any, salt: str) -> Markup:
    """A matplotlib figure as inline SVG (text as <text>, escaped by matplotlib)."""
    import matplotlib
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": salt}):
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = buf.getvalue()
    text = text[text.index("<svg") :]  # drop the XML declaration and DOCTYPE
    # Ids are unique per salt; matplotlib escapes every text it writes (&lt; &amp; ...).
    text = re.sub(r"<!--.*?-->|<metadata>.*?</metadata>", "", text, flags=re.S)
    return Markup(text)  # generated SVG, not input text


def _figure(w: float, h: float):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(w, h), dpi=72)
    return fig, ax


def legend_svg(tol: float) -> Markup:
    """Colour bar of the summary matrix with the tolerance marked."""
    import matplotlib as mpl

    cmap, _ = _cmap_norm()
    fig, ax = _figure(6.5, 0.55)
    norm = _norm_for(tol)
    cb = fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), cax=ax, orientation="horizontal")
    cb.set_ticks(list(range(int(LOG_MIN), int(LOG_MAX) + 1, 2)))
    cb.ax.axvline(math.log10(tol), color="k", lw=2)
    cb.ax.text(math.log10(tol), 1.15, f"tolerance {tol:.0e}", ha="center", va="bottom",
               transform=cb.ax.get_xaxis_transform(), fontsize=9)
    cb.set_label("log10 of the worst relative error over the samples", fontsize=9)
    cb.ax.tick_params(labelsize=8)
    return _svg(fig, "legend")


def heatmap_svg(delta: list[list[float]], dof_names: list[str], title: str, salt: str) -> Markup:
    """|ΔM| at the worst sample as a heat map (log10), dof names on both axes."""
    import matplotlib.colors as mcolors
    import numpy as np

    D = np.asarray(delta, dtype=float)
    n = D.shape[0]
    size = min(max(3.0, 0.16 * n + 2.0), 9.0)
    fig, ax = _figure(size + 1.2, size)
    pos = D[D > 0]
    vmin = float(pos.min()) if pos.size else 1e-18
    vmax = float(pos.max()) if pos.size else 1e-17
    if vmax <= vmin:
        vmax = vmin * 10
    im = ax.imshow(
        np.where(D > 0, D, np.nan),
        norm=mcolors.LogNorm(vmin=vmin, vmax=vmax),
        cmap="magma_r",
        interpolation="nearest",
    )
    step = max(1, math.ceil(n / MAX_TICK_LABELS))
    ticks = list(range(0, n, step))
    names = list(dof_names) if len(dof_names) == n else [str(i) for i in range(n)]
    fs = 8 if n <= 20 else 6
    # Names come from input files: no mathtext ("$...$" would be parsed, or fail).
    ax.set_xticks(ticks, [names[i] for i in ticks], rotation=90, fontsize=fs, parse_math=False)
    ax.set_yticks(ticks, [names[i] for i in ticks], fontsize=fs, parse_math=False)
    ax.set_title(title, fontsize=9, parse_math=False)
    cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03)
    cb.set_label("|ΔM| (kg m², kg m, kg)", fontsize=8)
    cb.ax.tick_params(labelsize=7)
    return _svg(fig, salt)


def distribution_svg(
    comparisons: list[dict[str, Any]], quantities: list[str], tol: float, salt: str
) -> Markup:
    """log10 relative error of every sample, per quantity (rows) and pair (markers)."""
    fig, ax = _figure(7.0, 0.28 * len(quantities) + 1.0)
    markers = {"mtr_dyn~pinocchio": "o", "mtr_dyn~mujoco": "s", "pinocchio~mujoco": "^"}
    offsets = {"mtr_dyn~pinocchio": -0.22, "mtr_dyn~mujoco": 0.0, "pinocchio~mujoco": 0.22}
    colours = {
        "mtr_dyn~pinocchio": "#1f77b4",
        "mtr_dyn~mujoco": "#d62728",
        "pinocchio~mujoco": "#2ca02c",
    }
    seen = set()
    for c in comparisons:
        if c["quantity"] not in quantities:
            continue
        y = quantities.index(c["quantity"]) + offsets.get(c["pair"], 0.0)
        xs = [log10_error(r) for r in c["rel_per_sample"]]
        label = PAIR_SHORT.get(c["pair"], c["pair"]) if c["pair"] not in seen else None
        seen.add(c["pair"])
        ax.scatter(xs, [y] * len(xs), s=12, marker=markers.get(c["pair"], "o"), alpha=0.7,
                   c=colours.get(c["pair"], "#555"),
                   label=label, linewidths=0)
    ax.axvline(math.log10(tol), color="k", lw=1, ls="--")
    ax.set_yticks(range(len(quantities)), quantities, fontsize=8)
    ax.set_xlim(LOG_MIN, LOG_MAX)
    ax.set_xticks(range(int(LOG_MIN), int(LOG_MAX) + 1, 2))
    ax.tick_params(axis="x", labelsize=8)
    ax.set_xlabel("log10 relative error per sample (dashed: tolerance)", fontsize=8)
    ax.invert_yaxis()
    ax.grid(axis="x", lw=0.3)
    if seen:
        ax.legend(fontsize=7, loc="upper left", ncol=3, frameon=False, bbox_to_anchor=(0, 1.12))
    return _svg(fig, salt)


# ------------------------------------------------------------------ content --
def _fmt_vec(x: list[float], prec: int = 5) -> str:
    return "[" + ", ".join(f"{v:.{prec}g}" for v in x) + "]"


def _worst_key(r: dict[str, Any], tolerances: dict[str, float]) -> float:
    """Worst error relative to tolerance over every comparison of a robot."""
    return max(
        (c["max_rel"] / max(c["tolerance"], 1e-300) for c in r.get("comparisons", [])),
        default=0.0,
    )


def snippet(r: dict[str, Any], quantity: str, w: dict[str, Any]) -> str:
    """Python that reproduces the worst sample with the engines' own calls."""
    fb = r.get("floating_base", False)
    conv = r.get("conventions") or {}
    arm = bool(conv.get("armature"))
    lines = [
        "import numpy as np",
        "import pinocchio as pin",
        "",
        f"urdf = {r.get('urdf_path')!r}",
        "# mtr_dyn's joint order (q, v, a below are in this order, after the base)",
        f"joint_names = {r.get('joint_names')!r}",
        f"q = np.array({w['q']!r})",
        f"v = np.array({w['v']!r})",
        f"a = np.array({w['a']!r})",
        "",
        "model = pin.buildModelFromUrdf(urdf"
        + (", pin.JointModelFreeFlyer()" if fb else "")
        + ", mimic=False)",
    ]
    if arm:
        lines.append(
            "# armature from the SRDF (rotor inertia * gear ratio²), by joint name:\n"
            f"# {conv['armature']!r}"
        )
    lines += [
        "data = model.createData()",
        "# q mapping: Pinocchio orders joints by its tree and stores a continuous joint",
        "# as (cos θ, sin θ); map ours by name."
        + (
            " Free flyer: ours = Pinocchio's (x, y, z, qx, qy, qz, qw),"
            "\n# v = [Rᵀ ṗ, ω_base] in both (root placement identity)."
            if fb
            else ""
        ),
        "q_pin, v_pin, a_pin = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)",
    ]
    n0, m0 = (7, 6) if fb else (0, 0)
    if fb:
        lines.append("q_pin[:7], v_pin[:6], a_pin[:6] = q[:7], v[:6], a[:6]")
    lines += [
        "for k, name in enumerate(joint_names):",
        "    j = model.joints[model.getJointId(name)]",
        "    if j.nq == 2:",
        f"        q_pin[j.idx_q:j.idx_q + 2] = np.cos(q[{n0} + k]), np.sin(q[{n0} + k])",
        "    else:",
        f"        q_pin[j.idx_q] = q[{n0} + k]",
        f"    v_pin[j.idx_v], a_pin[j.idx_v] = v[{m0} + k], a[{m0} + k]",
        "M = pin.crba(model, data, q_pin)",
        "b = pin.nonLinearEffects(model, data, q_pin, v_pin)  # C(q, v) v + g(q)",
        "g = pin.computeGeneralizedGravity(model, data, q_pin)",
        "tau = pin.rnea(model, data, q_pin, v_pin, a_pin)",
        "",
        "# MuJoCo: the same URDF without visuals (mtr_dyn's importer text), then mj_fullM",
        "import mujoco",
        "from mtr_dyn.engines.mujoco_engine import mujoco_urdf_text",
        "spec = mujoco.MjSpec.from_string(mujoco_urdf_text(urdf))",
    ]
    if fb:
        lines += [
            "spec.compiler.alignfree = False",
            "spec.worldbody.first_body().add_freejoint(name='root')",
        ]
    lines += [
        "m = spec.compile(); d = mujoco.MjData(m)",
        "for k, name in enumerate(joint_names):",
        f"    d.qpos[m.jnt_qposadr[m.joint(name).id]] = q[{n0} + k]",
    ]
    if fb:
        lines += [
            "d.qpos[:3], d.qpos[3:7] = q[:3], [q[6], q[3], q[4], q[5]]  # quaternion (w, x, y, z)",
            "# qvel = [ṗ_world, ω_base]: M_ours = S M_mj Sᵀ with S = blkdiag(Rᵀ, I, P)",
        ]
    lines += [
        "mujoco.mj_forward(m, d)",
        "M_mj = np.zeros((m.nv, m.nv)); mujoco.mj_fullM(m, M_mj, d.qM)  # MuJoCo's dof order",
        f"# worst: {quantity}, {w.get('pair')}, relative error {w.get('max_rel', 0):.3e}, "
        f"sample {w.get('sample')}",
    ]
    return "\n".join(lines)


def _summary_rows(doc: dict[str, Any], quantities: list[str], pairs: list[str]):
    rows = []
    tols = doc.get("tolerances", {})
    for i, r in enumerate(doc.get("robots", [])):
        by = {(c["quantity"], c["pair"]): c for c in r.get("comparisons", [])}
        cells = []
        for qn in quantities:
            for p in pairs:
                c = by.get((qn, p))
                if c is None:
                    cells.append({"text": "–", "style": "", "title": f"{qn} {p}: not compared",
                                  "failed": False})
                    continue
                tol = c.get("tolerance", tols.get(qn, 1e-10))
                e = log10_error(c["max_rel"])
                cells.append({
                    # exactly equal: "=" (a "0" would read as 10⁰)
                    "text": f"{round(e):d}" if c["max_rel"] > 0 else "=",
                    "style": cell_style(c["max_rel"], tol),
                    "title": f"{qn} {p}: {c['max_rel']:.2e} (tolerance {tol:.0e})",
                    "failed": not c["passed"],
                })
        rows.append({"index": i, "name": r["name"], "status": r["status"], "cells": cells})
    rows.sort(key=lambda x: (STATUS_ORDER.get(x["status"], 3), x["index"]))
    return rows


def _robot_context(
    i: int, r: dict[str, Any], with_plots: bool, tolerance: float
) -> dict[str, Any]:
    from .crosscheck import QUANTITIES

    comps = r.get("comparisons", [])
    failed = [c for c in comps if not c["passed"]]
    body_rows = r.get("body_table") or []
    differing = [b for b in body_rows if b.get("differs")]
    ctx: dict[str, Any] = {
        "index": i,
        "id": f"robot-{i}",
        "r": r,
        "failed": failed,
        "findings": [
            {"label": FINDING_LABELS.get(f["kind"], f["kind"].replace("_", " ")), **f}
            for f in r.get("findings", [])
        ],
        "differing": differing,
        "others": [b for b in body_rows if not b.get("differs")],
        "sources": [s for s in ("urdf", "mtr_dyn", "pinocchio", "mujoco")
                    if any(s in b for b in body_rows)],
        "heatmap": None,
        "distribution": None,
        "worst": None,
    }
    quantities = [q for q in QUANTITIES if any(c["quantity"] == q for c in comps)]
    if r.get("worst"):
        def ratio(item):
            qn, w = item
            c = next((c for c in comps if c["quantity"] == qn and c["pair"] == w["pair"]), None)
            return w["max_rel"] / (c["tolerance"] if c else 1.0)

        qn, w = max(r["worst"].items(), key=ratio)
        ctx["worst"] = {
            "quantity": qn,
            **w,
            "q_text": _fmt_vec(w["q"], 6),
            "v_text": _fmt_vec(w["v"], 6),
            "a_text": _fmt_vec(w["a"], 6),
            "snippet": snippet(r, qn, w),
        }
    if with_plots:
        deltas = r.get("mass_matrix_delta") or {}
        if deltas:
            mm = {c["pair"]: c["max_rel"] for c in comps if c["quantity"] == "mass_matrix"}
            pair = max(deltas, key=lambda p: mm.get(p, 0.0))
            ctx["heatmap"] = heatmap_svg(
                deltas[pair],
                r.get("dof_names") or [],
                f"|ΔM| {PAIR_SHORT.get(pair, pair)} at its worst sample",
                f"heat{i}",
            )
            ctx["heatmap_pair"] = pair
        if comps:
            ctx["distribution"] = distribution_svg(comps, quantities, tolerance, f"dist{i}")
    return ctx


def render(doc: dict[str, Any]) -> str:
    """The page as a string."""
    import platform

    import jinja2

    from .crosscheck import PAIRS, QUANTITIES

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
    tolerance = min(tols.values()) if tols else 1e-10
    robots = doc.get("robots", [])
    ranked = sorted(
        (i for i, r in enumerate(robots) if r["status"] == "agree"),
        key=lambda i: -_worst_key(robots[i], tols),
    )
    plot_agree = set(ranked[:PLOT_AGREEING])
    contexts = [
        _robot_context(i, r, r["status"] != "agree" or i in plot_agree, tolerance)
        for i, r in enumerate(robots)
    ]
    contexts.sort(key=lambda c: (STATUS_ORDER.get(c["r"]["status"], 3), c["index"]))
    counts = {s: sum(r["status"] == s for r in robots) for s in ("disagree", "error", "agree")}
    versions = dict(doc.get("versions") or {})
    versions.setdefault("python", platform.python_version())
    template = env.get_template("report.html.j2")
    return template.render(
        doc=doc,
        versions=versions,
        tolerances=tols,
        quantities=list(QUANTITIES),
        pairs=list(PAIRS),
        pair_short=PAIR_SHORT,
        rows=_summary_rows(doc, list(QUANTITIES), list(PAIRS)),
        robots=contexts,
        counts=counts,
        legend=legend_svg(tolerance),
        fault_injection=doc.get("fault_injection") or [],
    )


def write_report(doc: dict[str, Any], out_dir: str | os.PathLike[str]) -> Path:
    """Write ``out_dir/index.html`` and ``out_dir/results.json``; returns the HTML path.

    Both are written atomically; nothing else in ``out_dir`` is touched.
    """
    out = Path(out_dir)
    html = render(doc)
    write_text_atomic(out / "results.json", json.dumps(doc, indent=1, allow_nan=False,
                                                       default=str))
    index = out / "index.html"
    write_text_atomic(index, html)
    return index


__all__ = ["render", "write_report"]
