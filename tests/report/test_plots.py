"""report/plots.py: the SVG figures are well-formed XML whose text names what they show
(series, axis labels, cut names); the clipping of the colour and error scales."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import pytest

pytest.importorskip("matplotlib")

from mtr_dyn.report import plots  # noqa: E402

SVG = "{http://www.w3.org/2000/svg}"


def _texts(svg: str) -> str:
    root = ET.fromstring(str(svg))  # raises on malformed XML
    assert root.tag == f"{SVG}svg"
    return " ".join("".join(t.itertext()) for t in root.iter(f"{SVG}text"))


def test_log_scales_clip_and_map_zero_and_nan_to_the_ends() -> None:
    assert plots.log10_error(1e-8) == pytest.approx(-8)
    assert plots.log10_error(0.0) == plots.LOG_MIN
    assert plots.log10_error(math.inf) == plots.LOG_MAX
    assert plots.log10_error(1e300) == plots.LOG_MAX
    assert plots.log10_ratio(1e-12, 1e-10) == pytest.approx(-2)
    assert plots.log10_ratio(0.0, 1e-10) == plots.RATIO_MIN
    assert plots.log10_ratio(math.nan, 1e-10) == plots.RATIO_MAX


def test_short_label_keeps_short_names_and_cuts_long_ones() -> None:
    assert plots.short_label("elbow") == "elbow"
    cut = plots.short_label("x" * 50, 10)
    assert len(cut) == 10 and cut.endswith("…") and cut.startswith("x" * 9)


def test_distribution_svg_names_its_pairs_and_quantities() -> None:
    comps = [
        {"quantity": "mass_matrix", "pair": "mtr_dyn~pinocchio", "rel_per_sample": [1e-15, 2e-14],
         "tolerance": 1e-10},
        {"quantity": "gravity", "pair": "mtr_dyn~mujoco", "rel_per_sample": [0.0, 3e-12],
         "tolerance": 1e-10},
        {"quantity": "gravity", "pair": "my~pair", "rel_per_sample": [1e-3],
         "tolerance": 1e-10},
    ]
    text = _texts(plots.distribution_svg(comps, ["mass_matrix", "gravity"], "t1"))
    for word in ("mass_matrix", "gravity", plots.PAIR_SHORT["mtr_dyn~pinocchio"],
                 plots.PAIR_SHORT["mtr_dyn~mujoco"], "my~pair", "log10 relative error"):
        assert word in text, word


def test_heatmap_svg_escapes_and_cuts_the_dof_names() -> None:
    names = ["a<b&c", "elbow", "j" * 40]
    delta = [[0.0, 1e-12, 0.0], [1e-12, 0.0, 1e-9], [0.0, 1e-9, 1e-15]]
    svg = plots.heatmap_svg(delta, names, "ΔM of arm $x$", "t2")
    text = _texts(svg)  # "<" and "&" in a name must not break the XML
    assert "a<b&c" in text and "elbow" in text and plots.short_label("j" * 40) in text
    assert "ΔM of arm $x$" in text  # no mathtext: the title as written


def test_salt_makes_ids_differ_and_the_legend_says_what_zero_is() -> None:
    comps = [{"quantity": "gravity", "pair": "p", "rel_per_sample": [1e-12],
              "tolerance": 1e-10}]
    a = str(plots.distribution_svg(comps, ["gravity"], "one"))
    b = str(plots.distribution_svg(comps, ["gravity"], "two"))
    # Two figures inlined in one page must not share the hashed ids (clip paths) that
    # their elements refer to.
    ids = lambda s: {e.get("id") for e in ET.fromstring(s).iter(f"{SVG}clipPath")}  # noqa: E731
    assert ids(a) and not ids(a) & ids(b)
    assert ids(a) == ids(str(plots.distribution_svg(comps, ["gravity"], "one")))
    assert "at the cell's tolerance" in _texts(plots.legend_svg())
