"""The report's first section is the catalogue of engine defects, escaped."""

from __future__ import annotations

from helpers.report_docs import all_agree, document

from mtr_dyn.report import render
from mtr_dyn.report.defects import BODIES_SHOWN, defect_rows

HOSTILE = "<script>alert(1)</script>"


def _doc() -> dict:
    doc = document([all_agree("arm")])
    doc["defects"] = [{
        "id": "drake-settotalmass_ignored", "engine": "drake", "version": "1.51.1",
        "kind": "settotalmass_ignored", "summary": "Drake ignores settotalmass",
        "robots": ["a/cheetah", HOSTILE], "causes": [],
        "bodies": {"a/cheetah": [f"b{i}" for i in range(BODIES_SHOWN + 3)],
                   HOSTILE: [HOSTILE]},
        "bundle": {"id": "drake-settotalmass_ignored", "robot": "a/cheetah",
                   "bodies_before": 7, "bodies_after": 1, "exit": 1}}]
    return doc


def test_the_defects_are_the_first_section() -> None:
    page = render(_doc())
    headings = page.index("<h2 ")
    assert page[headings:].startswith('<h2 id="defects">')
    assert page.index('id="defect-drake-settotalmass_ignored"') < page.index('id="summary"')
    assert "Drake ignores settotalmass" in page
    assert "a/cheetah: 7 -&gt; 1 bodies; reproduce.py exits 1" in page


def test_names_from_models_are_escaped() -> None:
    page = render(_doc())
    assert HOSTILE not in page
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in page


def test_many_bodies_are_cut_with_their_count() -> None:
    (row,) = defect_rows(_doc())
    assert row["robots"][0] == ("a/cheetah", ", ".join(f"b{i}" for i in range(BODIES_SHOWN))
                                + " and 3 more")


def test_a_loaders_bundle_says_it_was_not_minimised() -> None:
    doc = _doc()
    doc["defects"][0]["bundle"].update(bodies_before=60, bodies_after=60, steps=[
        "not minimised: the loader reads its own file"])
    (row,) = defect_rows(doc)
    assert row["bundle"] == ("a/cheetah: 60 -> 60 bodies (not minimised: the loader reads "
                             "its own file); reproduce.py exits 1")


def test_a_run_without_defects_says_so() -> None:
    page = render(document([all_agree("arm")]))
    assert 'id="no-defects"' in page
