"""validation/references/drift.py: where a stored reference and today's values differ
most, named by dof, Jacobian row and link; which bodies a file edit changed."""

from __future__ import annotations

import math

import numpy as np

from mtr_dyn.validation.references.drift import body_changes, relative_error, worst_place

DOFS = ["shoulder", "elbow", "wrist"]


def test_relative_error_is_the_worst_state() -> None:
    stored = np.array([[3.0, 4.0], [1.0, 0.0]])
    now = stored.copy()
    now[1, 0] += 1e-6  # state 1: 1e-6 on a norm of 1
    assert relative_error(stored, now) == np.float64(relative_error(stored, now))
    assert math.isclose(relative_error(stored, now), 1e-6, rel_tol=1e-3)
    assert relative_error(stored, stored) == 0.0


def test_worst_place_of_a_matrix_a_vector_and_a_jacobian() -> None:
    M = np.zeros((2, 3, 3))
    M2 = M.copy()
    M2[1, 2, 0] = 1.0
    assert worst_place("mass_matrix", M, M2, DOFS, []) == "wrist,shoulder"
    g, g2 = np.zeros((1, 3)), np.zeros((1, 3))
    g2[0, 1] = -5.0
    assert worst_place("gravity", g, g2, DOFS, []) == "elbow"
    # Two links stacked: row 6 + 4 is the second link's ω_y.
    J, J2 = np.zeros((1, 12, 3)), np.zeros((1, 12, 3))
    J2[0, 10, 2] = 1.0
    assert worst_place("jacobian", J, J2, DOFS, ["upper", "fore"]) == "fore wy,wrist"


def test_worst_place_of_mismatched_shapes_is_none() -> None:
    assert worst_place("gravity", np.zeros((1, 3)), np.zeros((1, 4)), DOFS, []) is None
    assert worst_place("gravity", np.zeros((0, 3)), np.zeros((0, 3)), DOFS, []) is None


def test_body_changes_name_each_edit_largest_first() -> None:
    body = {"mass": 2.0, "com": [0.0, 0.0, 0.0], "inertia": [1.0, 0, 0, 1.0, 0, 1.0]}
    stored = [{"body": "a", **body}, {"body": "b", **body}, {"body": "gone", **body}]
    now = [{"body": "a", **body, "mass": 2.2},  # 10 % heavier
           {"body": "b", **body, "com": [0.0, 2e-4, 0.0]},  # 0.2 mm against 1 mm
           {"body": "new", **body}]
    changes = body_changes(stored, now)
    assert changes[:2] in ([("gone", "removed", math.inf), ("new", "added", math.inf)],
                           [("new", "added", math.inf), ("gone", "removed", math.inf)])
    rest = changes[2:]
    assert [(n, p) for n, p, _ in rest] == [("b", "com"), ("a", "mass")]
    assert math.isclose(rest[0][2], 0.2) and math.isclose(rest[1][2], 0.1)
    assert body_changes(stored, stored) == []


def test_grouped_lines_join_alike_drifts_across_engines() -> None:
    from mtr_dyn.validation.references.drift import Drift, grouped_lines

    def d(engine, quantity, rel, kind="model_file", where="j2,j2"):
        return Drift("arm", kind, engine, quantity, rel, where, "follows the model change")

    drifts = [d("mtr_dyn", "mass_matrix", 3.2e-3), d("pinocchio", "mass_matrix", 3.2e-3),
              d("mujoco", "mass_matrix", 3.2e-3 * 1.5),  # another size: its own line
              d("pinocchio", "gravity", 1e-3, kind="engine"),
              Drift("arm", "reference_file", None, None, None, "values", "is empty")]
    lines = grouped_lines(drifts)
    assert lines == [
        "arm: model_file mass_matrix moved 3.2e-03 relative in mtr_dyn, pinocchio (worst at "
        "j2,j2): follows the model change",
        "arm: model_file mass_matrix moved 4.8e-03 relative in mujoco (worst at j2,j2): "
        "follows the model change",
        "arm: engine gravity moved 1.0e-03 relative in pinocchio (worst at j2,j2): follows "
        "the model change",
        "arm: reference_file at values: is empty",
    ]
