"""What the report's page says (issue 10, item 6 report bullets, items 2 and 20), on
hand-made documents of the new data contract: paths never absolute to the machine,
a self-contained reproduction snippet, the plot limit stated, cells coloured against
the tolerance applied to each and that tolerance shown, bounded heat maps for huge
names, ``vacuous`` robots and ``not_compared`` cells."""

from __future__ import annotations

import html
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from helpers.report_docs import (
    DEFAULT_TOL,
    WIDENED_TOL,
    all_agree,
    comparison,
    document,
    invalid_robot,
    robot,
)

from mtr_dyn.report import PLOT_AGREEING, render, write_report
from mtr_dyn.report.plots import MAX_LABEL_CHARS, heatmap_svg
from mtr_dyn.validation import PAIRS, QUANTITIES

ERD_TAIL = "share/example-robot-data/robots/panda_description/urdf/panda.urdf"
#: A heat map may be this wide whatever the names (pt): 9 in edge + colour bar +
#: 24-character labels at 6-8 pt, with margin; a 10,000-character name gave 57,000 pt.
MAX_HEATMAP_PT = 1000.0
#: The snippet's M against mtr_dyn's own (lecture formulas): the cross-check's default
#: tolerance (the two agree to ~1e-15 on ur5; a wrong joint map is off by O(1)).
SNIPPET_RTOL = 1e-10


def _cells(page: str) -> dict[str, tuple[str, str, str]]:
    """Summary cells by title: (class, style, text)."""
    out = {}
    for m in re.finditer(r'<td class="c([^"]*)" style="([^"]*)" title="([^"]*)">(.*?)</td>', page):
        out[html.unescape(m.group(3))] = (m.group(1), m.group(2), m.group(4))
    return out


# ----------------------------------------------------------------------- paths --
def test_no_absolute_paths_of_the_machine(tmp_path, monkeypatch):
    home = tmp_path / "home" / "user"
    work = home / "project"
    work.mkdir(parents=True)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    site = home / ".venv/lib/python3.11/site-packages/cmeel.prefix"
    erd = f"{site}/lib/python3.11/site-packages/../../../{ERD_TAIL}"
    a = all_agree("panda")
    a["urdf_path"] = erd
    a["srdf_path"] = str(site / "share/example-robot-data/robots/panda_description/srdf/p.srdf")
    b = all_agree("mine")
    b["urdf_path"] = str(work / "robots" / "mine.urdf")
    b["findings"] = [{"kind": "loader_note", "body": None,
                      "detail": f"read {home / 'elsewhere' / 'x.urdf'} and {site}/pin/x.py"}]
    doc = document([a, b])
    doc["command"] = f"mtr-dyn report --urdf {work / 'robots' / 'mine.urdf'}"
    out = work / "site"
    write_report(doc, out)
    for text in ((out / "index.html").read_text("utf-8"), (out / "results.json").read_text()):
        assert str(home) not in text and "site-packages/" not in text
        assert "example-robot-data:robots/panda_description/urdf/panda.urdf" in text
        assert "example-robot-data:robots/panda_description/srdf/p.srdf" in text
        assert "robots/mine.urdf" in text and "~/elsewhere/x.urdf" in text
    data = json.loads((out / "results.json").read_text())
    assert data["robots"][1]["urdf_path"] == "robots/mine.urdf"


# --------------------------------------------------------------------- snippet --
@pytest.mark.engines
@pytest.mark.timeout(120)
def test_snippet_runs_without_mtr_dyn_and_gives_ours_m(tmp_path, monkeypatch):
    import mtr_dyn
    from mtr_dyn.validation import standard_sources

    src = standard_sources(["ur5"])[0]
    model = mtr_dyn.load_urdf(src.urdf_path)
    q = np.random.default_rng(3).uniform(-1.5, 1.5, model.nq)
    r = robot("ur5", "agree", [comparison("mass_matrix", PAIRS[0], 1e-15)],
              urdf_path=src.urdf_path, joint_names=list(model.joint_names),
              dof_names=list(model.dof_names), nq=model.nq, nv=model.nv,
              worst={"mass_matrix": {"pair": PAIRS[0], "max_rel": 1e-15, "sample": 0,
                                     "q": q.tolist(), "v": [0.1] * model.nv,
                                     "a": [0.2] * model.nv}})
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "site"
    page = (write_report(document([r]), out)).read_text("utf-8")
    code = html.unescape(re.search(r'<pre class="snippet">(.*?)</pre>', page, re.S).group(1))
    assert not re.search(r"^\s*(import|from)\s+mtr_dyn", code, re.M)
    # Any attempt to import mtr_dyn fails in the child (the venv has it installed).
    guard = "import sys\nsys.modules['mtr_dyn'] = None\n"
    check = "\nassert not [m for m in sys.modules if m.startswith('mtr_dyn') and sys.modules[m]]\n"
    run = subprocess.run([sys.executable, "-I", "-c", guard + code + check], cwd=tmp_path,
                         capture_output=True, text=True, timeout=100)
    assert run.returncode == 0, run.stderr[-3000:]
    got = {m.group(1): np.array(json.loads(m.group(2)))
           for m in re.finditer(r"M \((\w+)\): (.*)", run.stdout)}
    expected = mtr_dyn.mass_matrix(model, q)
    for engine in ("Pinocchio", "MuJoCo"):
        err = np.linalg.norm(got[engine] - expected) / np.linalg.norm(expected)
        assert err < SNIPPET_RTOL, (engine, err)


def test_snippet_compiler_text_matches_the_engine_module():
    from mtr_dyn.engines.mujoco.adapter import COMPILER_XML
    from mtr_dyn.report.snippet import COMPILER_XML as SNIPPET_XML

    assert SNIPPET_XML == COMPILER_XML


# ------------------------------------------------------------------ plot limit --
def test_page_says_which_agreeing_robots_get_plots():
    robots = [all_agree(f"arm{i}", rel=10.0 ** -(16 - i)) for i in range(5)]
    for r in robots:
        r["mass_matrix_delta"] = {PAIRS[0]: [[1e-16, 0.0], [0.0, 2e-16]]}
    page = render(document(robots))
    assert PLOT_AGREEING == 3
    note = html.unescape(re.sub(r"\s+", " ", re.search(
        r'<p class="note" id="plot-limit">(.*?)</p>', page, re.S).group(1)))
    assert "at most 3 of the agreeing robots" in note
    assert "(3 of 5 agreeing: arm4, arm3, arm2)" in note
    assert "plot_agreeing" in note
    assert page.count("No plots: only the 3 agreeing robots") == 2
    assert page.count("<svg") == 1 + 2 * 3  # legend + heat map and distribution each
    assert render(document(robots), plot_agreeing=5).count("<svg") == 1 + 2 * 5


# ------------------------------------------------------------------- tolerance --
def test_cells_coloured_against_the_tolerance_applied_and_show_it():
    fd = "forward_dynamics"
    ratio = 1e-3  # both cells are three orders below their own tolerance
    widened = robot("widened", "agree", [comparison(fd, PAIRS[0], ratio * WIDENED_TOL,
                                                    tol=WIDENED_TOL)])
    plain = robot("plain", "agree", [comparison(fd, PAIRS[0], ratio * DEFAULT_TOL)])
    page = render(document([widened, plain]))
    cells = _cells(page)
    w = next(v for k, v in cells.items() if k.startswith(f"{fd}: worst pair {PAIRS[0]} 3.20e-10"))
    p = next(v for k, v in cells.items() if k.startswith(f"{fd}: worst pair {PAIRS[0]} 1.00e-13"))
    assert w[1] == p[1]  # same colour: same distance to the tolerance applied
    wt = next(k for k in cells if k.startswith(f"{fd}: worst pair {PAIRS[0]} 3.20e-10"))
    assert "tolerance applied 3.2e-07" in wt and "default 1e-10" in wt
    assert "<sup>*</sup>" in w[2] and "widened" in w[0]
    assert "<sup>*</sup>" not in p[2]
    legend = page[page.index('<div class="legend">'):page.index('id="summary-table"')]
    assert "tolerance 1e-10" not in legend
    assert "tolerance applied to the cell" in legend


# ------------------------------------------------------------------- heat maps --
def test_heatmap_size_bounded_for_huge_names():
    names = ["j" * 10_000, "k" * 10_000]
    svg = str(heatmap_svg([[1e-15, 2e-15], [2e-15, 1e-16]], names, "t", "t"))
    width = float(re.search(r'<svg[^>]*width="([\d.]+)pt"', svg).group(1))
    height = float(re.search(r'<svg[^>]*height="([\d.]+)pt"', svg).group(1))
    assert width < MAX_HEATMAP_PT and height < MAX_HEATMAP_PT, (width, height)
    assert "j" * (MAX_LABEL_CHARS - 1) + "…" in svg and "j" * MAX_LABEL_CHARS not in svg


def test_full_dof_names_listed_when_labels_are_cut():
    r = robot("long", "disagree", [comparison("mass_matrix", PAIRS[0], 1e-3)],
              dof_names=["a" * 300, "b"], mass_matrix_delta={PAIRS[0]: [[1e-3, 0], [0, 0]]})
    page = render(document([r]))
    assert f"<li>{'a' * 300}</li>" in page
    assert "labels are cut to 24 characters" in page


# ----------------------------------------------------- vacuous and not compared --
def test_vacuous_robots_and_not_compared_cells():
    reason = "M is zero in every engine (no <inertial>)"
    skipped = [{"quantity": q, "pair": p, "reason": reason}
               for q in QUANTITIES if q not in ("jacobian", "potential_energy") for p in PAIRS]
    vac = robot("empty_arm", "vacuous",
                # a comparison of two zeros: listed as not compared, so never "="/green
                [comparison("mass_matrix", p, 0.0) for p in PAIRS]
                + [comparison("jacobian", p, 1e-16) for p in PAIRS],
                not_compared=skipped,
                findings=[{"kind": "engine_log", "body": None,
                           "detail": "MuJoCo: 'Inertia matrix is too close to singular' x9"}])
    bad = robot("bad", "disagree", [comparison("gravity", PAIRS[0], 1e-3)])
    err = robot("broken", "error", [], error="cannot read broken.urdf")
    page = render(document([all_agree("fine"), vac, bad, err]))
    title = re.search(r"<title>(.*?)</title>", page).group(1)
    assert title == "mtr_dyn cross-check: 1 disagree, 1 error, 1 vacuous, 1 agree"
    assert 'class="status status-vacuous">1 vacuous<' in page
    groups = re.findall(r'<tr class="group"><th colspan="\d+">(\w+)</th>', page)
    assert groups == ["disagree", "error", "vacuous", "agree"]
    cells = _cells(page)
    nc = [(k, v) for k, v in cells.items() if ": not compared: " in k]
    # One cell per quantity: the vacuous robot's skipped quantities carry the reason.
    skipped_q = {s["quantity"] for s in skipped}
    with_reason = [(k, v) for k, v in nc if k.endswith(html.unescape(html.escape(reason)))]
    assert {k.split(":")[0] for k, _ in with_reason} == skipped_q
    for _, (cls, style, text) in nc:
        assert "nc" in cls.split() and style == "" and text == "nc"
    assert "Not compared:" in page and "engine messages" in page
    assert page.index('id="robot-1"') < page.index('id="robot-0"')  # vacuous before agree


def test_lone_surrogates_become_backslash_escapes():
    from mtr_dyn.report.public import escape_surrogates

    text = escape_surrogates(os.fsdecode(b"ro\xffbot") + "-\ud800")
    assert text == "ro\\xffbot-\\ud800"
    text.encode("utf-8")  # encodes now


# ------------------------------------------------------------- invalid models --
def test_an_invalid_model_is_counted_coloured_grouped_and_its_finding_placed() -> None:
    page = render(document([all_agree("fine"), invalid_robot("rod", "rod.urdf", 7)]))
    title = re.search(r"<title>(.*?)</title>", page).group(1)
    assert title == "mtr_dyn cross-check: 0 disagree, 1 invalid, 0 error, 0 vacuous, 1 agree"
    assert 'class="status status-invalid">1 invalid<' in page
    assert re.search(r"\.status-invalid \{ background: #[0-9a-f]{6}; \}", page)
    groups = re.findall(r'<tr class="group"><th colspan="\d+">(\w+)</th>', page)
    assert groups == ["invalid", "agree"]
    assert "error: inertia violates the triangle inequality (line 7) — rod:" in html.unescape(page)


def test_a_run_of_valid_models_counts_no_invalid() -> None:
    page = render(document([all_agree("fine")]))
    title = re.search(r"<title>(.*?)</title>", page).group(1)
    assert "invalid" not in title
