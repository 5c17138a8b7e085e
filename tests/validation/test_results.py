"""``mtr_dyn.validation.results``: the names the validation side agrees on (pairs of
implementations) and the records it passes around, JSON-ready."""

from __future__ import annotations

import itertools
import json

from mtr_dyn.validation.results import (
    IMPLEMENTATIONS,
    PAIRS,
    QUANTITIES,
    TOLERANCES,
    Comparison,
    FindingRecord,
    RobotResult,
    pairs_of,
)


def test_every_pair_of_implementations_once_in_order() -> None:
    assert len(PAIRS) == math_comb(len(IMPLEMENTATIONS), 2)
    assert len(set(PAIRS)) == len(PAIRS)
    for p in PAIRS:
        a, b = p.split("~")
        assert IMPLEMENTATIONS.index(a) < IMPLEMENTATIONS.index(b)
    # The pairs of the three-implementation check keep their names (stored results).
    assert {"mtr_dyn~pinocchio", "mtr_dyn~mujoco", "pinocchio~mujoco"} <= set(PAIRS)


def math_comb(n: int, k: int) -> int:
    return len(list(itertools.combinations(range(n), k)))


def test_pairs_of_is_the_pairs_among_the_names_in_pairs_order() -> None:
    assert pairs_of(["mujoco", "mtr_dyn"]) == ("mtr_dyn~mujoco",)
    assert pairs_of(["drake", "nonsense", "pinocchio", "mtr_dyn"]) == (
        "mtr_dyn~pinocchio",
        "mtr_dyn~drake",
        "pinocchio~drake",
    )
    assert pairs_of(["mtr_dyn"]) == ()
    assert pairs_of(IMPLEMENTATIONS) == PAIRS
    for k in range(len(IMPLEMENTATIONS) + 1):
        for names in itertools.combinations(IMPLEMENTATIONS, k):
            assert len(pairs_of(names)) == math_comb(k, 2)


def test_every_quantity_has_a_tolerance() -> None:
    assert set(TOLERANCES) == set(QUANTITIES)
    assert all(0.0 < t < 1e-6 for t in TOLERANCES.values())


def test_a_robot_result_is_json_ready() -> None:
    c = Comparison("gravity", PAIRS[0], 1e-16, 1e-15, 1e-10, True, 0, [1e-15, 1e-16])
    r = RobotResult(
        "arm", "urdf", 2, 2, "agree", None, comparisons=[c],
        findings=[FindingRecord("note", "link1", "said")],
    )
    doc = json.loads(json.dumps(r.to_json(), allow_nan=False))
    assert doc["comparisons"] == [
        {"quantity": "gravity", "pair": PAIRS[0], "max_abs": 1e-16, "max_rel": 1e-15,
         "tolerance": 1e-10, "passed": True, "worst_sample": 0, "rel_per_sample": [1e-15, 1e-16]}
    ]
    assert doc["findings"] == [{"kind": "note", "body": "link1", "detail": "said",
                                "severity": "info", "file": None, "line": None}]
    assert doc["name"] == "arm" and doc["status"] == "agree" and doc["votes"] == []
    # fresh lists per record, not one shared default
    assert RobotResult("b", "urdf", 0, 0, "agree", None).comparisons is not r.comparisons
