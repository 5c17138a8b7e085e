"""The HTML report, rendered from a real run of a few robots: one that agrees (panda),
one that disagrees by construction (MuJoCo's copy of one body gets a heavier mass),
one MuJoCo refuses (an inertia that violates the triangle inequality); the last two
carry hostile names (``<script>``, quotes, ``javascript:``) in robot, link and joint
names, which must reach the page as text (the run: tests/helpers/small_report.py)."""

from __future__ import annotations

import json

import pytest
from helpers.small_report import JOINT_NAME, LINK_NAME, ROBOT_NAME, small_report_doc
from markupsafe import escape


@pytest.fixture(scope="module")
def small_doc(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        return small_report_doc(tmp_path_factory.mktemp("urdf"), mp)


@pytest.fixture(scope="module")
def written(small_doc, tmp_path_factory):
    from mtr_dyn.report import write_report

    out = tmp_path_factory.mktemp("report")
    (out / "keep.txt").write_text("not ours")
    index = write_report(small_doc, out)
    return out, index, index.read_text(encoding="utf-8")


@pytest.mark.engines
def test_the_run_has_one_of_each_status(small_doc):
    statuses = [r["status"] for r in small_doc["robots"]]
    assert statuses == ["agree", "disagree", "error"], [
        (r["name"], r["status"], r["error"]) for r in small_doc["robots"]
    ]
    hostile = small_doc["robots"][1]
    failed = {c["quantity"] for c in hostile["comparisons"] if not c["passed"]}
    assert "mass_matrix" in failed
    assert any(b["body"] == LINK_NAME and "mujoco" in b["differs"] for b in hostile["body_table"])


@pytest.mark.engines
def test_files_written_and_nothing_else_touched(written, small_doc):
    out, index, _ = written
    from mtr_dyn.atomic import CURRENT, RUN_PREFIX

    assert index == out / "index.html"
    names = sorted(p.name for p in out.iterdir())
    runs = [n for n in names if n.startswith(RUN_PREFIX)]
    assert len(runs) == 1  # the hidden run folder that both public names show
    assert sorted(set(names) - set(runs)) == [CURRENT, "index.html", "keep.txt", "results.json"]
    assert sorted(p.name for p in (out / runs[0]).iterdir()) == ["index.html", "results.json"]
    assert (out / "keep.txt").read_text() == "not ours"
    assert json.loads((out / "results.json").read_text())["robots"][1]["name"] == ROBOT_NAME
    assert not list(out.glob(".*.tmp")), "a temporary file was left behind"


@pytest.mark.engines
def test_hostile_names_are_escaped(written):
    _, _, page = written
    assert "<script>alert" not in page
    assert "<script>document.title" not in page
    assert "javascript:alert('j')<b>" not in page
    # Jinja escapes text; matplotlib escapes SVG text (dof names on the heat map axes).
    assert escape(ROBOT_NAME) in page
    assert escape(LINK_NAME) in page
    assert escape(JOINT_NAME) in page
    assert 'href="javascript:' not in page
    # Exactly one script: the page's own print helper.
    assert page.count("<script") == 1


@pytest.mark.engines
def test_page_is_self_contained(written):
    _, _, page = written
    for needle in ("http://", "https://", "<link ", "@import", "src=\""):
        hits = [line for line in page.splitlines() if needle in line]
        # the SVG namespace declarations are not fetched
        hits = [h for h in hits if "www.w3.org" not in h]
        assert not hits, f"{needle!r} in {hits[:2]}"


@pytest.mark.engines
def test_page_shows_the_disagreement(written):
    _, _, page = written
    assert 'id="summary-table"' in page
    assert "body_model_differs" not in page or "a body&#39;s model differs" in page
    assert "a body&#39;s model differs between engines" in page
    assert "MuJoCo refused the URDF" in page
    assert "inertia violates the triangle inequality" in page
    assert "pin.buildModelFromUrdf" in page and "pin.crba" in page
    assert page.count("<svg") >= 1 + 2 * 2  # legend + heat map and distribution per robot
    assert "@media print" in page
    for i in range(3):
        assert f'id="robot-{i}"' in page


@pytest.mark.engines
def test_fault_injection_hook(small_doc, tmp_path):
    from mtr_dyn.report import render

    doc = dict(small_doc)
    doc["fault_injection"] = [
        {"fault": "<i>sign of gravity</i>", "caught_by_quantity": "gravity",
         "caught_by_pair": "mtr_dyn~pinocchio", "orders_above_tolerance": 9.5,
         "by_reference": {"pinocchio": {"state": "caught", "pair": "mtr_dyn~pinocchio",
                                        "quantity": "gravity", "max_rel": 0.3,
                                        "tolerance": 1e-10, "orders_above_tolerance": 9.5}}}
    ]
    page = render(doc)
    assert "What this suite can catch" in page and "&lt;i&gt;sign of gravity" in page
    assert '<th class="ref">drake</th>' in page and 'class="caught"' in page


def test_render_without_engines_on_a_stored_shape():
    """The page renders from a document alone (no engine needed): an error row."""
    from mtr_dyn.report import render
    from mtr_dyn.validation import RobotResult, results_document

    r = RobotResult(ROBOT_NAME, "urdf", 0, 0, "error", "mtr_dyn could not load the model")
    page = render(results_document([r.to_json()], 0, 1, "x"))
    assert escape(ROBOT_NAME) in page and "<script>document" not in page


def test_heatmap_takes_hostile_joint_names_as_plain_text() -> None:
    """Joint names with '$' must not reach matplotlib's mathtext parser (it would fail on
    '$\\frac{a}{$' or render a formula); '<script>' comes out escaped in the SVG."""
    from mtr_dyn.report import heatmap_svg

    names = ["$\\frac{a}{$", "<script>alert(1)</script>$$"]
    svg = str(heatmap_svg([[1e-15, 2e-15], [2e-15, 0.0]], names, "worst $x", "t"))
    assert "<script>" not in svg and "&lt;script&gt;" in svg
    assert "\\frac{a}{" in svg


@pytest.mark.engines
def test_the_robot_page_lists_its_cause_with_the_hostile_name_escaped(small_doc, written):
    """Issue 22: the body MuJoCo reads heavier is the cause, named in the report."""
    _, _, html = written
    hostile = small_doc["robots"][1]
    (cause,) = hostile["causes"]
    assert cause["engine"] == "mujoco" and cause["bodies"] == [LINK_NAME]
    assert cause["kind"] == "mass_differs"
    assert 'class="causes"' in html
    assert f"<code>{escape(LINK_NAME)}</code>" in html and LINK_NAME not in html
