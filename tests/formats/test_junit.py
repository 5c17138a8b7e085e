"""``mtr_dyn.formats.junit``: JUnit XML with one test case per robot x quantity x pair,
counts that add up, and any name from a model file carried as text.

A real check through every format: tests/formats/test_formats.py.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from helpers.report_docs import all_agree, comparison, document, invalid_robot, robot
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.formats.junit import to_junit
from mtr_dyn.validation import PAIRS, QUANTITIES


def _parse(doc: dict) -> ET.Element:
    return ET.fromstring(to_junit(doc).encode("utf-8"))


def test_counts_add_up_per_suite_and_in_total() -> None:
    pair = PAIRS[0]
    bad = robot("bad", "disagree", [comparison("gravity", pair, 0.1),
                                    comparison("mass_matrix", pair, 1e-16)],
                not_compared=[{"quantity": "jacobian", "pair": pair, "reason": "no frame"}])
    err = robot("err", "error", [], error="refused")
    root = _parse(document([all_agree("ok"), bad, err]))
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["ok", "bad", "err"]
    expected = {
        "ok": (len(QUANTITIES) * len(PAIRS), 0, 0, 0),
        "bad": (3, 1, 0, 1),
        "err": (1, 0, 1, 0),
    }
    for s in suites:
        cases = s.findall("testcase")
        seen = (len(cases), sum(c.find("failure") is not None for c in cases),
                sum(c.find("error") is not None for c in cases),
                sum(c.find("skipped") is not None for c in cases))
        assert seen == expected[s.get("name")]
        assert tuple(int(s.get(k)) for k in ("tests", "failures", "errors", "skipped")) == seen
    for k, i in (("tests", 0), ("failures", 1), ("errors", 2), ("skipped", 3)):
        assert int(root.get(k)) == sum(v[i] for v in expected.values())


def test_case_names_are_quantity_and_pair_under_the_robot() -> None:
    root = _parse(document([robot("arm", "disagree", [comparison("gravity", PAIRS[0], 0.1)])]))
    (case,) = root.iter("testcase")
    assert case.get("classname") == "arm"
    assert case.get("name") == f"gravity::{PAIRS[0]}"
    assert case.find("failure").get("type") == "disagree"


@given(st.text(min_size=1))
def test_any_robot_name_is_valid_xml(name: str) -> None:
    root = _parse(document([robot(name, "error", [], error=name)]))
    shown = root.find("testsuite").get("name")
    # The characters XML cannot carry become U+FFFD; the others come back unchanged.
    assert len(shown) == len(name)
    assert all(a == b or b == "\ufffd" for a, b in zip(name, shown, strict=True))


def test_an_invalid_model_is_one_failure_of_type_invalid_though_the_engines_agree() -> None:
    root = _parse(document([invalid_robot("rod", "rod.urdf", 7)]))
    (suite,) = root.findall("testsuite")
    assert int(suite.get("failures")) == 1 and int(root.get("failures")) == 1
    (case,) = [c for c in suite.iter("testcase") if c.find("failure") is not None]
    assert case.get("name") == "model::-"
    failure = case.find("failure")
    assert failure.get("type") == "invalid"
    assert failure.get("message").startswith("invalid model: inertia_triangle_inequality")
    assert "on 'rod' (rod.urdf:7)" in failure.text
