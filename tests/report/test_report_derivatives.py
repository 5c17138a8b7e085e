"""The report's derivative quantities (issue 14): their summary columns, the
"finite-difference reference" label of pairs whose engine differentiates by finite
differences (cell mark and per-robot table), on hand-made documents (no engine)."""

from __future__ import annotations

import html
import re

import pytest
from helpers.report_docs import DEFAULT_TOL, comparison, document, robot

from mtr_dyn.report import render
from mtr_dyn.report.summary import FD_LABEL, derivative_quantities, derivative_rows
from mtr_dyn.validation import QUANTITIES
from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES, FINITE_DIFFERENCE_LABEL

#: A finite-difference tolerance of these documents (the engines name the real one).
FD_TOL = 1e-6
PAIRS3 = ("mtr_dyn~pinocchio", "mtr_dyn~mujoco", "pinocchio~mujoco")
FD_PAIRS = ["mtr_dyn~mujoco", "pinocchio~mujoco"]


def _doc(fd_rel: float = 3e-8) -> dict:
    comps = []
    for q in QUANTITIES:
        for p in PAIRS3:
            fd = q in DERIVATIVE_QUANTITIES and p in FD_PAIRS
            comps.append(comparison(q, p, fd_rel if fd else 1e-15, FD_TOL if fd else DEFAULT_TOL))
    methods = {"mtr_dyn": "analytical", "pinocchio": "analytical",
               "mujoco": "finite differences"}
    r = robot("arm", "agree", comps, finite_difference_pairs=FD_PAIRS, derivative_methods=methods,
              engines_loaded=["mtr_dyn", "pinocchio", "mujoco"])
    return document([r])


def _cells(page: str) -> list[tuple[str, str]]:
    table = page[page.index('id="summary-table"'):page.index("</table>", page.index(
        'id="summary-table"'))]
    row = re.search(r'<tr class="row-\w+">(.*?)</tr>', table, re.S).group(1)
    return [(html.unescape(m.group(1)), m.group(2)) for m in re.finditer(
        r'<td class="c[^"]*" style="[^"]*" title="([^"]*)">(.*?)</td>', row)]


def test_labels_agree_and_the_derivatives_are_the_validations():
    assert FD_LABEL == FINITE_DIFFERENCE_LABEL
    assert derivative_quantities() == DERIVATIVE_QUANTITIES


def test_summary_has_a_column_per_derivative_marked_fd_where_a_pair_used_one():
    page = render(_doc())
    head = page[page.index('id="summary-table"'):page.index("</thead>")]
    for q in DERIVATIVE_QUANTITIES:
        assert f'<th class="q">{q.replace("_", " ")}</th>' in head
    cells = dict(zip(QUANTITIES, _cells(page), strict=True))
    for q in QUANTITIES:
        title, inner = cells[q]
        marked = 'class="fd"' in inner
        assert marked == (q in DERIVATIVE_QUANTITIES), q
        assert (FD_LABEL in title) == marked, title
    title = cells["inverse_dynamics_derivatives"][0]
    assert "mtr_dyn~mujoco, pinocchio~mujoco" in title
    assert "worst pair mtr_dyn~mujoco 3.00e-08 (tolerance applied 1.0e-06" in title


def test_no_fd_mark_without_finite_difference_pairs():
    doc = _doc()
    doc["robots"][0]["finite_difference_pairs"] = []
    page = render(doc)
    assert not any('class="fd"' in inner for _, inner in _cells(page))
    # An older document (no such key) renders without it too.
    del doc["robots"][0]["finite_difference_pairs"]
    page = render(doc)
    assert not any('class="fd"' in inner for _, inner in _cells(page))


def test_header_states_the_finite_difference_tolerance():
    doc = _doc()
    assert 'id="fd-tolerance"' not in render(doc)  # an older document has none
    doc["finite_difference_tolerance"] = {"rtol": FD_TOL, "step": 1e-5}
    page = render(doc)
    assert "derivatives with a finite-difference reference: 1e-06 (step 1e-05" in page


def test_document_records_the_engines_finite_difference_tolerance():
    from mtr_dyn.engines import derivative_methods
    from mtr_dyn.validation.document import results_document

    doc = results_document([], 0, 1, engines=("pinocchio",))
    assert doc["finite_difference_tolerance"] == {
        "rtol": derivative_methods.MUJOCO_FD_RTOL, "step": derivative_methods.MUJOCO_FD_STEP}


def test_robot_page_lists_each_derivative_pair_with_its_reference():
    r = _doc()["robots"][0]
    rows = derivative_rows(r)
    assert [(x["quantity"], x["pair"]) for x in rows] == [
        (q, p) for q in DERIVATIVE_QUANTITIES for p in PAIRS3]
    for x in rows:
        assert x["reference"] == (FD_LABEL if x["pair"] in FD_PAIRS else "exact")
        assert x["tolerance"] == (FD_TOL if x["pair"] in FD_PAIRS else DEFAULT_TOL)
    by_pair = {x["pair"]: x["methods"] for x in rows}
    assert by_pair["mtr_dyn~mujoco"] == "analytical ~ finite differences"
    assert by_pair["mtr_dyn~pinocchio"] == "analytical ~ analytical"
    page = render(_doc())
    table = page[page.index('<table class="derivatives">'):]
    table = table[:table.index("</table>")]
    assert table.count(f"<td>{FD_LABEL}</td>") == len(DERIVATIVE_QUANTITIES) * len(FD_PAIRS)
    assert table.count("<td>exact</td>") == len(DERIVATIVE_QUANTITIES)


def test_a_failed_derivative_pair_opens_the_table_and_is_flagged():
    page = render(_doc(fd_rel=3e-5))  # above FD_TOL
    assert '<details class="derivatives" open>' in page
    assert page.count('<tr class="failed"><td>') == len(DERIVATIVE_QUANTITIES) * len(FD_PAIRS)
    assert '<details class="derivatives">' not in page


# --------------------------------------------------------------------- snippet --
#: The snippet's ∂g/∂q against ours (exact both): the check's default tolerance.
SNIPPET_RTOL = 1e-10


def _run_snippet(tmp_path, quantity: str):
    import json
    import subprocess
    import sys

    import numpy as np

    import mtr_dyn
    from mtr_dyn.report.snippet import snippet
    from mtr_dyn.validation import standard_sources

    src = standard_sources(["ur5"])[0]
    model = mtr_dyn.load_urdf(src.urdf_path)
    q = np.random.default_rng(3).uniform(-1.5, 1.5, model.nq)
    r = robot("ur5", "agree", [], urdf_path=src.urdf_path, joint_names=list(model.joint_names),
              dof_names=list(model.dof_names), nq=model.nq, nv=model.nv)
    w = {"pair": "mtr_dyn~pinocchio", "max_rel": 1e-15, "sample": 0, "q": q.tolist(),
         "v": [0.1] * model.nv, "a": [0.2] * model.nv}
    code = snippet(r, quantity, w)
    run = subprocess.run([sys.executable, "-I", "-c", code], cwd=tmp_path,
                         capture_output=True, text=True, timeout=100)
    assert run.returncode == 0, run.stderr[-3000:]
    got = {m.group(1): np.array(json.loads(m.group(2)))
           for m in re.finditer(r"^(.*?) \(Pinocchio\): (.*)$", run.stdout, re.M)}
    return model, q, got



@pytest.mark.engines
@pytest.mark.timeout(120)
def test_snippet_of_a_derivative_prints_pinocchios_in_our_order(tmp_path):
    import numpy as np

    import mtr_dyn

    model, q, got = _run_snippet(tmp_path, "gravity_derivatives")
    ours = mtr_dyn.gravity_derivatives(model, q)
    err = np.linalg.norm(got["dg/dq"] - ours) / np.linalg.norm(ours)
    assert err < SNIPPET_RTOL, err
    n = model.nv
    _, _, got = _run_snippet(tmp_path, "inverse_dynamics_derivatives")
    assert got["[dtau/dq | dtau/dv]"].shape == (n, 2 * n)
    _, _, got = _run_snippet(tmp_path, "forward_dynamics_derivatives")
    assert got["[dqdd/dq | dqdd/dv | dqdd/dtau]"].shape == (n, 3 * n)
