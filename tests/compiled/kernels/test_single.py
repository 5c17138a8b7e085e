"""The single-state entries (mtr_dyn.compiled.kernels.single), called as
mtr_dyn.compiled.single_state calls them (``(fb, ib)`` of the packing, a zeroed out).

* ``mass_matrix_one``: the numpy per-body D, and the bits of the composite batch loop
  (it is that loop with L = 1, on the normalised state);
* ``jacobian_one``: the numpy geometric Jacobian of a batch (forward kinematics of the
  whole tree), at the link origin and at a point;
* the checks: a non-finite input or a quaternion off unit norm by more than the
  tolerance is refused (status 1), one within it is normalised as
  mtr_dyn.model.state.configuration does.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, inertia_scale, numpy_D, states
from helpers.tolerances import rel_err, sum_rtol

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import composite, single  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.kinematics.jacobian import geometric_jacobian  # noqa: E402
from mtr_dyn.model.state import QUATERNION_NORM_TOL, configuration  # noqa: E402


def _D(robot, q):  # noqa: ANN001, ANN202
    pk = packed(robot)
    out = np.zeros((robot.nv, robot.nv))
    return single.mass_matrix_one(q, pk.fb, pk.ib, out), out


def _J(robot, q, link, point=None):  # noqa: ANN001, ANN202
    pk = packed(robot)
    frame = robot.frame(link)
    placed = np.ascontiguousarray(
        np.concatenate([frame.placement[:3, :3], frame.placement[None, :3, 3]])
    )
    out = np.zeros((6, robot.nv))
    pt = np.zeros(3) if point is None else point
    return single.jacobian_one(q, frame.body, placed, pt, pk.fb, pk.ib, out), out


@pytest.mark.parametrize("name", CASES)
def test_mass_matrix_one(name: str) -> None:
    robot = case(name)
    q = states(robot, 2, 1)[0]
    batch = np.zeros((2, robot.nv, robot.nv))
    composite.composite_mass_matrix_states(q, *packed(robot).composite_args, batch)
    ref = numpy_D(robot, q)
    for s in range(2):
        status, D = _D(robot, q[s].copy())
        assert status == single.ST_OK
        assert np.array_equal(D, batch[s])  # the batch loop's bits
        assert rel_err(D, ref[s], inertia_scale(robot, q)) <= sum_rtol(len(robot.bodies))


@pytest.mark.parametrize("name", CASES)
def test_jacobian_one(name: str) -> None:
    """Columns over the root path only against the whole tree's numpy kinematics: the
    same per-joint steps, so a chain's round-off (sum_rtol(nb) of 1 + the largest entry)."""
    robot = case(name)
    q = states(robot, 1, 2)[0][0]
    point = np.array([0.1, -0.2, 0.05])
    tol = sum_rtol(len(robot.bodies))
    for link in robot.link_names:
        for pt in (None, point):
            status, J = _J(robot, q.copy(), link, pt)
            ref = geometric_jacobian(robot, q[None], link, None if pt is None else list(pt))[0]
            assert status == single.ST_OK
            assert rel_err(J, ref, 1.0 + float(np.abs(ref).max())) <= tol, link


def test_bad_inputs_are_refused_with_status_1() -> None:
    robot = case("tree_floating")
    q = states(robot, 1, 3)[0][0]
    link = robot.link_names[-1]
    for i in (0, 4, robot.nq - 1):
        bad = q.copy()
        bad[i] = np.nan
        assert _D(robot, bad)[0] == single.ST_BAD_INPUT
        assert _J(robot, bad, link)[0] == single.ST_BAD_INPUT
    assert _J(robot, q.copy(), link, np.array([0.0, np.inf, 0.0]))[0] == single.ST_BAD_INPUT
    off = q.copy()
    off[3:7] *= 1.0 + 2.0 * QUATERNION_NORM_TOL
    assert _D(robot, off)[0] == single.ST_BAD_INPUT


def test_quaternion_within_tolerance_is_normalised_as_configuration_does() -> None:
    robot = case("tree_floating")
    q = states(robot, 1, 4)[0][0]
    near = q.copy()
    near[3:7] *= 1.0 + 0.5 * QUATERNION_NORM_TOL
    normalised = configuration(robot, near)[0][0]
    status, D = _D(robot, near)
    assert status == single.ST_OK
    assert np.array_equal(D, _D(robot, normalised)[1])


def test_non_finite_result_is_status_2() -> None:
    """A finite q whose D overflows (q ~ 1e300 on a prismatic joint) is status 2."""
    robot = case("tree")
    j = next(j for j, joint in enumerate(robot.joints) if not joint.is_revolute)
    q = np.zeros(robot.nq)
    q[robot.q_index(j)] = 1e300
    assert _D(robot, q)[0] == single.ST_NOT_FINITE
