"""Colours and inline SVG plots of the report (matplotlib, Agg, text kept as <text>).

The summary cells are coloured by the error *relative to the tolerance applied to that
cell*, ``log10(max_rel / tolerance)``: 0 is at tolerance, whatever the tolerance is
(forward dynamics gets one widened by cond(M) per robot), so that one legend describes
every cell truthfully.
"""

from __future__ import annotations

import io
import itertools
import math
import re
from typing import Any

from markupsafe import Markup

from mtr_dyn.engines.base import ENGINES

#: Clip of a relative error's log10 (0 maps to the bottom): float64 round-off is ~1e-16.
LOG_MIN, LOG_MAX = -17.0, 0.0
#: Colour scale of the summary cells: log10(error / tolerance) from 12 orders below
#: tolerance (round-off on a 1e-10 tolerance: deep green) to 6 above (red).
RATIO_MIN, RATIO_MAX = -12.0, 6.0
#: Heat maps larger than this many dofs get every k-th tick label only.
MAX_TICK_LABELS = 40
#: Tick labels longer than this are cut with an ellipsis (a 10,000-character joint name
#: made a 57,000 pt wide figure); the full names are listed on the page.
MAX_LABEL_CHARS = 24
#: Heat map edge (inches at 72 dpi): grows with the dofs, bounded.
HEATMAP_MIN_IN, HEATMAP_MAX_IN = 3.0, 9.0
#: Short names of the implementations in plot labels.
SHORT = {"mtr_dyn": "ours", **{rec.name: rec.short for rec in ENGINES}}
#: Every pair of the five implementations (``validation.results.PAIRS`` order), short.
PAIR_SHORT = {f"{a}~{b}": f"{SHORT[a]}~{SHORT[b]}"
              for a, b in itertools.combinations(SHORT, 2)}
#: Marker and colour of each pair in the distribution plot, in PAIR_SHORT order.
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "<", ">", "*")
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")


def log10_error(x: float) -> float:
    """log10 of a relative error, clipped to [LOG_MIN, LOG_MAX] (0 maps to the bottom)."""
    if not math.isfinite(x):
        return LOG_MAX
    return min(max(math.log10(x) if x > 0 else LOG_MIN, LOG_MIN), LOG_MAX)


def log10_ratio(rel: float, tol: float) -> float:
    """log10(rel / tol), clipped to the colour scale (an exact 0 maps to its bottom)."""
    if not math.isfinite(rel):
        return RATIO_MAX
    if rel <= 0 or tol <= 0:
        return RATIO_MIN
    return min(max(math.log10(rel) - math.log10(tol), RATIO_MIN), RATIO_MAX)


def _cmap_norm():
    import matplotlib.colors as mcolors
    from matplotlib import colormaps

    norm = mcolors.TwoSlopeNorm(vmin=RATIO_MIN, vcenter=0.0, vmax=RATIO_MAX)
    return colormaps["RdYlGn_r"], norm


def cell_style(rel: float, tol: float) -> str:
    """CSS background/foreground of a summary cell: colour of log10(rel / tol)."""
    import matplotlib.colors as mcolors

    cmap, norm = _cmap_norm()
    r, g, b, _a = cmap(norm(log10_ratio(rel, tol)))
    lum = 0.299 * r + 0.587 * g + 0.114 * b
    fg = "#000" if lum > 0.5 else "#fff"
    return f"background:{mcolors.to_hex((r, g, b))};color:{fg}"


def short_label(name: str, limit: int = MAX_LABEL_CHARS) -> str:
    """``name`` cut to ``limit`` characters, the last one an ellipsis."""
    return name if len(name) <= limit else name[: limit - 1] + "…"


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


def legend_svg() -> Markup:
    """Colour bar of the summary cells: log10(error / the cell's own tolerance)."""
    import matplotlib as mpl

    cmap, norm = _cmap_norm()
    fig, ax = _figure(6.5, 0.55)
    cb = fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), cax=ax, orientation="horizontal")
    cb.set_ticks(list(range(int(RATIO_MIN), int(RATIO_MAX) + 1, 2)))
    cb.ax.axvline(0.0, color="k", lw=2)
    cb.ax.text(0.0, 1.15, "at the cell's tolerance", ha="center", va="bottom",
               transform=cb.ax.get_xaxis_transform(), fontsize=9)
    cb.set_label("colour: log10(worst relative error / tolerance applied to the cell)",
                 fontsize=9)
    cb.ax.tick_params(labelsize=8)
    return _svg(fig, "legend")


def heatmap_svg(delta: list[list[float]], dof_names: list[str], title: str, salt: str) -> Markup:
    """|ΔM| at the worst sample as a heat map (log10), dof names on both axes (cut to
    :data:`MAX_LABEL_CHARS`); the figure's size is bounded whatever the names."""
    import matplotlib.colors as mcolors
    import numpy as np

    D = np.asarray(delta, dtype=float)
    n = D.shape[0]
    size = min(max(HEATMAP_MIN_IN, 0.16 * n + 2.0), HEATMAP_MAX_IN)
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
    labels = [short_label(names[i]) for i in ticks]
    fs = 8 if n <= 20 else 6
    # Names come from input files: no mathtext ("$...$" would be parsed, or fail).
    ax.set_xticks(ticks, labels, rotation=90, fontsize=fs, parse_math=False)
    ax.set_yticks(ticks, labels, fontsize=fs, parse_math=False)
    ax.set_title(short_label(title, 80), fontsize=9, parse_math=False)
    cb = fig.colorbar(im, ax=ax, fraction=0.046, pad=0.03)
    cb.set_label("|ΔM| (kg m², kg m, kg)", fontsize=8)
    cb.ax.tick_params(labelsize=7)
    return _svg(fig, salt)


def distribution_svg(comparisons: list[dict[str, Any]], quantities: list[str], salt: str) -> Markup:
    """log10 relative error of every sample, per quantity (rows) and pair (markers); a
    short black bar marks the tolerance applied to each quantity and pair."""
    pairs = list(dict.fromkeys(c["pair"] for c in comparisons if c["quantity"] in quantities))
    known = list(PAIR_SHORT)
    style = {p: (known.index(p) if p in known else len(known) + k) for k, p in enumerate(pairs)}
    # Pairs spread over ±0.33 of a row, so that ten pairs stay apart.
    step = 0.66 / max(len(pairs) - 1, 1)
    offsets = {p: (k * step - 0.33 if len(pairs) > 1 else 0.0) for k, p in enumerate(pairs)}
    markers = {p: MARKERS[style[p] % len(MARKERS)] for p in pairs}
    colours = {p: COLOURS[style[p] % len(COLOURS)] for p in pairs}
    fig, ax = _figure(7.0, (0.28 + 0.04 * max(len(pairs) - 3, 0)) * len(quantities) + 1.0)
    # One scatter and one set of tolerance bars per pair (not per comparison): ten pairs
    # times nine quantities made 90 artists per plot, the report's slowest part.
    half = 0.4 * step if len(pairs) > 1 else 0.11
    for p in pairs:
        xs: list[float] = []
        ys: list[float] = []
        bars: list[tuple[float, float]] = []
        for c in comparisons:
            if c["pair"] != p or c["quantity"] not in quantities:
                continue
            y = quantities.index(c["quantity"]) + offsets[p]
            xs += [log10_error(r) for r in c["rel_per_sample"]]
            ys += [y] * len(c["rel_per_sample"])
            if c.get("tolerance", 0) > 0:
                bars.append((log10_error(c["tolerance"]), y))
        ax.scatter(xs, ys, s=12, marker=markers[p], alpha=0.7, c=colours[p],
                   label=PAIR_SHORT.get(p, p), linewidths=0)
        if bars:
            bx, by = zip(*bars, strict=True)
            ax.vlines(bx, [y - half for y in by], [y + half for y in by], color="k", lw=1.5)
    ax.set_yticks(range(len(quantities)), quantities, fontsize=8)
    ax.set_xlim(LOG_MIN, LOG_MAX)
    ax.set_xticks(range(int(LOG_MIN), int(LOG_MAX) + 1, 2))
    ax.tick_params(axis="x", labelsize=8)
    ax.set_xlabel("log10 relative error per sample (bar: the tolerance applied)", fontsize=8)
    ax.invert_yaxis()
    ax.grid(axis="x", lw=0.3)
    if pairs:
        ax.legend(fontsize=7, loc="lower left", ncol=5, frameon=False, bbox_to_anchor=(0, 1.0))
    return _svg(fig, salt)


__all__ = [
    "PAIR_SHORT",
    "SHORT",
    "cell_style",
    "distribution_svg",
    "heatmap_svg",
    "legend_svg",
    "log10_error",
    "log10_ratio",
    "short_label",
]
