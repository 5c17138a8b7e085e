"""``mass_matrix_second_derivatives`` and the lecture's route to ∂(C q̇)/∂q (issue 14).

References, all independent of the code under test:

* centred differences of ``mass_matrix_derivatives`` (the first derivatives, by the
  column rules) along the group increment ``integrate(q, ±h e_l)``;
* symmetry in k, l where the directions commute, and where they do not (a ball's
  three dofs) the commutator: ``∂²D[k, l] − ∂²D[l, k] = Σ_c (e_l × e_k)_c ∂D/∂q_c``;
* centred differences of ``coriolis_forces`` (link Jacobians and their rates, no
  tensor) along ``integrate`` in q and along q̇;
* ``∂(C q̇)/∂q̇ = 2 C`` (``coriolis_matrix``) on a fixed base.

The largest error of each property test is recorded (tests/helpers/record.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.record import record
from helpers.strategies import ball_robots, robots, states
from helpers.tolerances import FD_RTOL, FD_STEP, algorithm_rtol, rel_err, sum_rtol
from hypothesis import given, settings
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.mass_matrix_hessian import (
    MAX_RESULT_BYTES,
    coriolis_force_derivatives,
    coriolis_force_velocity_derivatives,
    mass_matrix_second_derivatives,
)
from mtr_dyn.errors import StateError
from mtr_dyn.model.configuration import integrate, neutral, random_configuration
from mtr_dyn.model.robot import Robot

# Each example costs O(nv⁴) twice: few examples (the profile keeps them derandomised on CI).
EXAMPLES = 20
# C q̇ is quadratic in q̇, so a centred difference in q̇ has no truncation error at
# any step: step 1 (m/s, rad/s) leaves only the round-off, ~eps of the force scale.
QD_STEP = 1.0


def _scale_D(robot: Robot) -> float:
    """``M (1 m)²``: the size of an entry of D and its derivatives (kg m²)."""
    return sum(b.mass for b in robot.bodies) * 1.0


def _scale_c(robot: Robot, v: np.ndarray) -> float:
    """``M (1 m)² |q̇|²``: the size of a Coriolis force and of its q-derivative."""
    return _scale_D(robot) * max(float(v @ v), 1.0)


def _along_q(robot: Robot, q: np.ndarray, f, h: float = FD_STEP) -> np.ndarray:  # noqa: ANN001
    """``[l, ...] = (f(q ⊕ h e_l) − f(q ⊕ −h e_l)) / 2h``, f evaluated on one batch."""
    n = robot.nv
    qs = np.repeat(q[None], n, axis=0)
    step = h * np.eye(n)
    return (f(integrate(robot, qs, step)) - f(integrate(robot, qs, -step))) / (2 * h)


def _fd_second_derivatives(robot: Robot, q: np.ndarray) -> np.ndarray:
    """``[k, l, i, j]``: the derivative along X_l of ``mass_matrix_derivatives[k]``."""
    fd = _along_q(robot, q, lambda qs: dyn.mass_matrix_derivatives(robot, qs))  # [l, k]
    return np.swapaxes(fd, 0, 1)


def _commutator_term(robot: Robot, dD: np.ndarray) -> np.ndarray:
    """``[k, l] = Σ_c (e_l × e_k)_c ∂D/∂q_c`` within each ball, 0 elsewhere."""
    n = robot.nv
    out = np.zeros((n, n, n, n))
    eye = np.eye(3)
    for j, joint in enumerate(robot.joints):
        if not joint.is_ball:
            continue
        s = robot.v_index(j)
        for a in range(3):
            for b in range(3):
                out[s + a, s + b] = np.einsum("c,cij->ij", np.cross(eye[b], eye[a]), dD[s : s + 3])
    return out


@st.composite
def _cases(draw: st.DrawFn, floating_base: bool | None, ball: bool = False) -> tuple:
    if ball:
        robot = draw(ball_robots(6, floating_base))
    else:
        robot, _ = draw(robots(6, floating_base))
    q, v, _ = draw(states(robot))
    return robot, q, v


KINDS = {
    "fixed base": dict(floating_base=False),
    "floating base": dict(floating_base=True),
    "ball joints": dict(floating_base=None, ball=True),
}


# ------------------------------------------------------------------- ∂²D --
def _check_second_derivatives(case: tuple, kind: str) -> None:
    robot, q, _ = case
    fd = _fd_second_derivatives(robot, q)
    err = rel_err(mass_matrix_second_derivatives(robot, q), fd, _scale_D(robot))
    record(f"d2D/dq2 {kind} vs central difference of dD/dq (integrate)", err, FD_RTOL)
    assert err <= FD_RTOL


@settings(max_examples=EXAMPLES)
@given(_cases(**KINDS["fixed base"]))
def test_fixed_base_matches_central_differences(case: tuple) -> None:
    _check_second_derivatives(case, "fixed base")


@settings(max_examples=EXAMPLES)
@given(_cases(**KINDS["floating base"]))
def test_floating_base_matches_central_differences_on_the_group(case: tuple) -> None:
    _check_second_derivatives(case, "floating base")
    robot, q, _ = case
    d2D = mass_matrix_second_derivatives(robot, q)
    # D does not depend on the base pose: every base entry is exactly 0.
    assert not np.any(d2D[:6]) and not np.any(d2D[:, :6])


@settings(max_examples=EXAMPLES)
@given(_cases(**KINDS["ball joints"]))
def test_ball_joints_match_central_differences_on_the_group(case: tuple) -> None:
    _check_second_derivatives(case, "ball joints")


@settings(max_examples=EXAMPLES)
@given(_cases(floating_base=False))
def test_fixed_base_1dof_is_symmetric_in_k_and_l(case: tuple) -> None:
    robot, q, _ = case
    d2D = mass_matrix_second_derivatives(robot, q)
    err = rel_err(np.swapaxes(d2D, 0, 1), d2D, _scale_D(robot))
    tol = sum_rtol(len(robot.bodies))  # same terms summed in another order
    record("d2D/dq2 fixed base symmetry in k, l", err, tol)
    assert err <= tol
    # and symmetric in i, j (D is)
    assert rel_err(np.swapaxes(d2D, 2, 3), d2D, _scale_D(robot)) <= tol


@settings(max_examples=EXAMPLES)
@given(_cases(**KINDS["ball joints"]))
def test_asymmetry_is_the_commutator_of_the_ball_directions(case: tuple) -> None:
    """``X_l X_k D − X_k X_l D = X_[X_l, X_k] D``, with ``[X_a, X_b] = X_{e_a × e_b}``
    for the dofs of one ball, 0 between all others (they commute)."""
    robot, q, _ = case
    d2D = mass_matrix_second_derivatives(robot, q)
    expected = _commutator_term(robot, dyn.mass_matrix_derivatives(robot, q))
    err = rel_err(d2D - np.swapaxes(d2D, 0, 1), expected, _scale_D(robot))
    tol = sum_rtol(len(robot.bodies))
    record("d2D/dq2 ball joints: asymmetry = commutator term", err, tol)
    assert err <= tol


def test_ball_directions_do_not_commute() -> None:
    """A ball with a subtree and an ancestor: the asymmetry is of the size of ∂D (a
    symmetrised result would fail here)."""
    robot = ball_tree(2, kinds=("revolute", "ball", "revolute"), parents=(0, 1, 2))
    q = random_configuration(robot, np.random.default_rng(0))
    d2D = mass_matrix_second_derivatives(robot, q)
    gap = np.abs(d2D - np.swapaxes(d2D, 0, 1)).max()
    assert gap > 1e-2 * np.abs(dyn.mass_matrix_derivatives(robot, q)).max()


# ------------------------------------------------------------ ∂(C q̇)/∂q --
@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=EXAMPLES)
@given(data=st.data())
def test_coriolis_force_derivatives_match_central_differences(kind: str, data) -> None:  # noqa: ANN001
    robot, q, v = data.draw(_cases(**KINDS[kind]))
    fd = _along_q(robot, q, lambda qs: dyn.coriolis_forces(robot, qs, v)).T  # [i, l]
    err = rel_err(coriolis_force_derivatives(robot, q, v), fd, _scale_c(robot, v))
    record(f"d(Cqd)/dq {kind} vs central difference of coriolis_forces", err, FD_RTOL)
    assert err <= FD_RTOL


# ------------------------------------------------------------ ∂(C q̇)/∂q̇ --
def _along_qd(robot: Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``[i, m]``: centred difference of ``coriolis_forces`` along q̇ (exact: quadratic)."""
    n = robot.nv
    step = QD_STEP * np.eye(n)
    qs = np.repeat(q[None], n, axis=0)
    plus = dyn.coriolis_forces(robot, qs, v[None] + step)
    minus = dyn.coriolis_forces(robot, qs, v[None] - step)
    return ((plus - minus) / (2 * QD_STEP)).T


@settings(max_examples=EXAMPLES)
@given(_cases(floating_base=False))
def test_velocity_derivative_is_twice_C_on_a_fixed_base(case: tuple) -> None:
    robot, q, v = case
    fd = _along_qd(robot, q, v)
    scale = _scale_D(robot) * max(float(np.abs(v).max()), QD_STEP)
    tol = sum_rtol(len(robot.bodies))  # exact difference: round-off only
    err = rel_err(2.0 * dyn.coriolis_matrix(robot, q, v), fd, scale)
    record("d(Cqd)/dqd fixed base = 2C", err, tol)
    assert err <= tol
    assert rel_err(coriolis_force_velocity_derivatives(robot, q, v), fd, scale) <= tol


@pytest.mark.parametrize("kind", ["floating base", "ball joints"])
@settings(max_examples=EXAMPLES)
@given(data=st.data())
def test_velocity_derivative_with_the_hamel_terms(kind: str, data) -> None:  # noqa: ANN001
    """``∂(C q̇)/∂q̇ = 2 C + H(p) − [H(D e_m) q̇]_m`` (module docstring)."""
    robot, q, v = data.draw(_cases(**KINDS[kind]))
    fd = _along_qd(robot, q, v)
    scale = _scale_D(robot) * max(float(np.abs(v).max()), QD_STEP)
    tol = sum_rtol(len(robot.bodies))
    err = rel_err(coriolis_force_velocity_derivatives(robot, q, v), fd, scale)
    record(f"d(Cqd)/dqd {kind} with Hamel terms", err, tol)
    assert err <= tol


def test_twice_C_alone_misses_the_hamel_terms() -> None:
    """On a floating base 2C is not ∂(C q̇)/∂q̇: the Hamel terms are of the size of C."""
    robot = ball_tree(1, kinds=("revolute", "ball"), floating_base=True)
    rng = np.random.default_rng(1)
    q, v = random_configuration(robot, rng), rng.uniform(-2.0, 2.0, robot.nv)
    fd = _along_qd(robot, q, v)
    assert rel_err(2.0 * dyn.coriolis_matrix(robot, q, v), fd) > 0.1


# ------------------------------------------- the fast recursion against this --
@pytest.mark.parametrize("kind", KINDS)
@settings(max_examples=EXAMPLES)
@given(data=st.data())
def test_inverse_dynamics_derivatives_equal_the_lecture_route(kind: str, data) -> None:  # noqa: ANN001
    """``mtr_dyn.inverse_dynamics_derivatives`` (spatial recursion) against
    ``∂D/∂q q̈ + ∂(C q̇)/∂q + ∂g/∂q`` and ``∂(C q̇)/∂q̇`` of this module: two exact
    algorithms, so the tolerance is the round-off of two different summations."""
    robot, q, v = data.draw(_cases(**KINDS[kind]))
    a = data.draw(states(robot)).a
    dD = dyn.mass_matrix_derivatives(robot, q)
    route_q = np.einsum("kij,j->ik", dD, a) + coriolis_force_derivatives(robot, q, v)
    route_q += mtr_dyn.gravity_derivatives(robot, q)
    fast_q, fast_v = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, a)
    _, fast_c, _ = mtr_dyn.inverse_dynamics_derivative_terms(robot, q, v, a)
    g = float(np.linalg.norm(robot.gravity))
    scale = _scale_D(robot) * (g + float(np.abs(a).max()) + float(v @ v) + 1.0)
    tol = algorithm_rtol(len(robot.bodies))
    err_q = rel_err(fast_q, route_q, scale)
    err_c = rel_err(fast_c, coriolis_force_derivatives(robot, q, v), _scale_c(robot, v))
    err_v = rel_err(fast_v, coriolis_force_velocity_derivatives(robot, q, v), scale)
    record(f"inverse_dynamics_derivatives dq {kind} vs lecture route", err_q, tol)
    record(f"inverse_dynamics_derivative_terms dCv {kind} vs lecture route", err_c, tol)
    record(f"inverse_dynamics_derivatives dqd {kind} vs lecture route", err_v, tol)
    assert err_q <= tol and err_c <= tol and err_v <= tol


# ------------------------------------------------------------ batch, size --
@settings(max_examples=5)
@given(_cases(**KINDS["ball joints"]), st.integers(1, 3))
def test_a_batch_equals_the_stack_of_single_states(case: tuple, B: int) -> None:
    robot, _, _ = case
    rng = np.random.default_rng(B)
    qb = random_configuration(robot, rng, size=B)
    vb = rng.uniform(-2.0, 2.0, (B, robot.nv))
    for f, args in (
        (mass_matrix_second_derivatives, lambda b: (qb[b],)),
        (coriolis_force_derivatives, lambda b: (qb[b], vb[b])),
        (coriolis_force_velocity_derivatives, lambda b: (qb[b], vb[b])),
    ):
        stacked = np.stack([f(robot, *args(b)) for b in range(B)])
        batch = f(robot, *(qb, vb)[: len(args(0))])
        assert batch.shape == stacked.shape
        np.testing.assert_array_equal(batch, stacked)


def test_refuses_a_result_that_would_not_fit() -> None:
    """∂²D of a batch whose B nv⁴ float64 exceed the limit; the q-derivative of C q̇
    only when one state's nv⁴ work array does (it is chunked per state)."""
    robot = ball_tree(0, kinds=("ball",) * 10)  # nv = 30: 6.5 MB per state
    B = MAX_RESULT_BYTES // (8 * robot.nv**4) + 1
    message = rf"{B} state\(s\) × nv⁴ = {B} × 30⁴ float64 is [0-9,]+ bytes"
    with pytest.raises(StateError, match=message):
        mass_matrix_second_derivatives(robot, neutral(robot, B))
    big = ball_tree(0, kinds=("ball",) * 43)  # nv = 129: 2.2 GB for one state
    assert 8 * big.nv**4 > MAX_RESULT_BYTES
    for f, args in (
        (mass_matrix_second_derivatives, (neutral(big),)),
        (coriolis_force_derivatives, (neutral(big), np.zeros(big.nv))),
    ):
        with pytest.raises(StateError, match=r"1 state\(s\) × nv⁴ = 1 × 129⁴"):
            f(big, *args)


# ---------------------------------------------------------------- Pinocchio --
# Pinocchio's computeRNEADerivatives at q̈ = 0 is ∂(C q̇ + g)/∂(q, q̇) (tangent space,
# its v order; free flyer: base-frame linear then angular, as ours), so the Coriolis
# parts are ``dtau_dq − computeGeneralizedGravityDerivatives`` and ``dtau_dv``, mapped
# by ours_from_pin_matrix. Two exact algorithms (O(1) numbers, ≤ 40 bodies): round-off
# ~1e-13 relative to the Coriolis scale; a wrong term is O(1).
PIN_RTOL = 1e-10
PIN_ROBOTS = ("panda", "ur5", "solo12", "talos")


@pytest.mark.engines
@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_coriolis_derivatives_agree_with_pinocchio(name: str) -> None:
    import pinocchio as pin
    from helpers.pinocchio_robots import robot_and_pinocchio

    from mtr_dyn.engines import conventions as cv

    robot, p = robot_and_pinocchio(name)
    rng = np.random.default_rng(14)
    worst_q = worst_v = 0.0
    for _ in range(2):
        q = random_configuration(robot, rng)
        v = rng.uniform(-2.0, 2.0, robot.nv)
        qp, vp, zero = p._q(q), p._v(v), np.zeros(robot.nv)
        dq, dv, _ = pin.computeRNEADerivatives(p.model, p.data, qp, vp, zero)
        dq, dv = np.array(dq), np.array(dv)
        dg = np.array(pin.computeGeneralizedGravityDerivatives(p.model, p.data, qp))
        pin_q = cv.ours_from_pin_matrix(dq - dg, p.layout)
        pin_v = cv.ours_from_pin_matrix(dv, p.layout)
        scale = _scale_c(robot, v)
        worst_q = max(worst_q, rel_err(coriolis_force_derivatives(robot, q, v), pin_q, scale))
        worst_v = max(
            worst_v, rel_err(coriolis_force_velocity_derivatives(robot, q, v), pin_v, scale)
        )
    record(f"d(Cqd)/dq vs Pinocchio {name}", worst_q, PIN_RTOL)
    record(f"d(Cqd)/dqd vs Pinocchio {name}", worst_v, PIN_RTOL)
    assert worst_q <= PIN_RTOL and worst_v <= PIN_RTOL
