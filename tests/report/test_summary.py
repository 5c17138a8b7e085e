"""``mtr_dyn.report.summary``: the small pure pieces of the report's summary table:
short errors, ratios to the applied tolerance, the vote's mark, the pairs and the
comparisons a robot's result holds, and lists in prose."""

from __future__ import annotations

import math

import pytest
from helpers.report_docs import comparison, robot

from mtr_dyn.report.summary import (
    made_comparisons,
    not_compared,
    pairs_of_robot,
    prose_list,
    ratio,
    short_error,
    vote_mark,
)


@pytest.mark.parametrize(("x", "text"), [
    (6.1e-4, "6e-4"), (1e-15, "1e-15"), (2.4e-10, "2e-10"), (2.6e-10, "3e-10"), (3.0, "3e0"),
    (0.0, "="), (math.inf, "inf"), (math.nan, "inf"),
])
def test_short_error(x: float, text: str) -> None:
    assert short_error(x) == text


def test_a_short_error_reads_back_within_its_one_digit() -> None:
    for x in (7.7e-3, 1.04e-12, 9.6e-7):
        back = float(short_error(x))
        assert abs(back - x) <= 0.5 * 10 ** math.floor(math.log10(x)) + 1e-30


def test_ratio_is_against_the_comparisons_own_tolerance() -> None:
    assert ratio({"max_rel": 1e-7, "tolerance": 1e-5}) == pytest.approx(1e-2)
    assert ratio({"max_rel": 1e-12}) == pytest.approx(1e-2)  # the default 1e-10
    assert ratio({"max_rel": 1.0, "tolerance": 0.0}) == pytest.approx(1e300)


def test_vote_marks() -> None:
    assert vote_mark({"verdict": "odd_one_out", "odd": "drake"}) == "drake ✗"
    assert vote_mark({"verdict": "minority", "minority": ["mujoco", "drake"]}) == "mujoco, drake ✗"
    assert vote_mark({"verdict": "no_majority"}) == "no majority"
    assert vote_mark({"verdict": "agree"}) is None
    assert vote_mark(None) is None


def test_pairs_and_the_comparisons_made() -> None:
    r = robot("arm", "agree", [comparison("gravity", "b~c", 1e-15),
                               comparison("gravity", "a~b", 1e-15),
                               comparison("jacobian", "a~b", 0.0)],
              not_compared=[{"quantity": "jacobian", "pair": "a~b", "reason": "no frame"},
                            {"quantity": "gravity", "pair": "a~d", "reason": "absent"}])
    assert pairs_of_robot(r) == ["b~c", "a~b", "a~d"]
    assert not_compared(r) == {("jacobian", "a~b"): "no frame", ("gravity", "a~d"): "absent"}
    made = made_comparisons(r)
    assert [(c["quantity"], c["pair"]) for c in made] == [("gravity", "b~c"), ("gravity", "a~b")]


def test_prose_lists_use_the_labels() -> None:
    assert prose_list([]) == ""
    assert prose_list(["mujoco"]) == "MuJoCo"
    assert prose_list(["pinocchio", "mujoco", "other"]) == "Pinocchio, MuJoCo and other"
