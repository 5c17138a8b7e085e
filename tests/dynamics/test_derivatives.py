"""``inverse_dynamics_derivatives`` and ``forward_dynamics_derivatives`` (issue 14).

References, each independent of the rigid-motion recursion under test:

* centred finite differences of our own ``inverse_dynamics`` and ``forward_dynamics``
  (the Euler-Lagrange kernels of :mod:`mtr_dyn.dynamics.fast.dispatch`) along the group increment
  ``integrate(q, ±h e_k)``, on random trees: fixed base, floating base, ball joints;
* the split ``∂D/∂q · q̈`` against ``mass_matrix_derivatives`` (column rules),
  ``∂g/∂q`` against ``gravity_derivatives``, ``∂(C q̇)/∂q̇ = 2C`` on a fixed base
  against ``coriolis_matrix`` (Christoffel symbols), ``∂q̈/∂τ · D = I``;
* Pinocchio's ``computeRNEADerivatives`` and ``computeABADerivatives`` on
  example-robot-data robots and on ball trees rebuilt in Pinocchio. Measured layout:
  each output ``[i, k] = ∂y_i/∂x_k`` in Pinocchio's v order and tangent space
  (free flyer: base-frame linear then angular, as ours): ours after
  ``ours_from_pin_matrix``, no transpose. ``computeABADerivatives``' third output is
  D⁻¹, whole and symmetric (measured with pin 4.1; older releases filled only the
  upper triangle, so the test checks the symmetry);
* a batch equals the stack of its single states.

The largest error of each property test is recorded (tests/helpers/record.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree
from helpers.pinocchio_robots import ROBOTS, robot_and_pinocchio
from helpers.record import record
from helpers.strategies import ball_robots, robots, states
from helpers.tolerances import rel_err
from hypothesis import given
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.model.configuration import integrate, random_configuration
from mtr_dyn.model.robot import Robot

MIN_MASS, MAX_MASS = 1e-3, 1e3

# Step of the centred differences (rad, m, rad/s): truncation ~ h² ∂³τ ~ 1e-12 of
# the torque scale, round-off ~ eps |τ| / h ~ 2e-10 of it; both well below FD_RTOL.
FD_H = 1e-6
# Centred differences vs the exact derivatives, norm-wise relative to
# max(‖FD‖, the torque scale): the two error terms above with margin for trees of 8
# bodies and 6 decades of mass (the light bodies' terms sit below the heavy ones'
# round-off, norm-wise, so the error does not grow with the mass ratio).
FD_RTOL = 1e-6
# Forward dynamics goes through D⁻¹, whose round-off grows with cond(D): with 6
# decades of mass cond(D) reaches ~1e8 on the drawn trees, so finite differences of
# q̈ carry up to eps · cond(D) / h ~ 1e-2 of |q̈|. They are compared as D · ∂q̈, which
# undoes that amplification and leaves the FD_RTOL of the torques.
# ∂q̈/∂τ · D = I: a Cholesky solve is backward stable, the residual is ~cond(D) · eps
# ≤ 2e-8 at the drawn cond(D) ≤ 1e8; 1e-6 leaves a 50x margin.
INVERSE_RTOL = 1e-6
# Two exact algorithms in float64 on the same sums (masses ≤ 1e3 kg, ≤ 40 bodies):
# round-off ~1e-14 relative; a wrong term is O(1).
EXACT_RTOL = 1e-10
# Forward-dynamics derivatives of two exact engines both go through D⁻¹: their
# difference is ~cond(D) · eps relative; the example-robot-data robots have
# cond(D) ≤ 1e5 at the sampled states (talos' feet), so 1e-9 keeps a 40x margin.
EXACT_FD_RTOL = 1e-9


def _scale(robot: Robot, v: np.ndarray, a: np.ndarray) -> float:
    """``M (|g| + |q̈| + |q̇|²)`` with L = 1 m: the size of a joint torque (N m)."""
    mass = sum(b.mass for b in robot.bodies)
    return mass * (
        float(np.linalg.norm(robot.gravity))
        + float(np.abs(a).max(initial=0.0))
        + float(np.abs(v).max(initial=0.0)) ** 2
        + 1.0
    )


def _central(f, robot: Robot, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns ``(f(q ⊕ h e_k, v) − f(q ⊕ −h e_k, v)) / 2h`` and the same in v (tests only)."""
    eye = np.eye(robot.nv) * FD_H
    dq = [f(integrate(robot, q, e), v) - f(integrate(robot, q, -e), v) for e in eye]
    dv = [f(q, v + e) - f(q, v - e) for e in eye]
    return np.array(dq).T / (2 * FD_H), np.array(dv).T / (2 * FD_H)


@st.composite
def _cases(draw: st.DrawFn, floating_base: bool | None, ball: bool = False) -> tuple:
    if ball:
        robot = draw(ball_robots(8, floating_base, MIN_MASS, MAX_MASS))
    else:
        robot, _ = draw(robots(8, floating_base, MIN_MASS, MAX_MASS))
    return (robot, *draw(states(robot)))


KINDS = {
    "fixed base": dict(floating_base=False),
    "floating base": dict(floating_base=True),
    "ball joints": dict(floating_base=None, ball=True),
}


# ------------------------------------------------------- finite differences --
@pytest.mark.parametrize("kind", KINDS)
@given(data=st.data())
def test_inverse_dynamics_derivatives_match_central_differences(kind: str, data) -> None:
    robot, q, v, a = data.draw(_cases(**KINDS[kind]))
    dq, dv = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, a)
    fq, fv = _central(lambda qq, vv: dyn.inverse_dynamics(robot, qq, vv, a), robot, q, v)
    s = _scale(robot, v, a)
    err = max(rel_err(dq, fq, s), rel_err(dv, fv, s))
    record(f"dtau/dq, dtau/dv {kind} vs central differences of tau", err, FD_RTOL)
    assert err <= FD_RTOL


@pytest.mark.parametrize("kind", KINDS)
@given(data=st.data())
def test_forward_dynamics_derivatives_match_central_differences(kind: str, data) -> None:
    """Compared as ``D ∂q̈`` (see INVERSE_RTOL's comment on cond(D))."""
    robot, q, v, a = data.draw(_cases(**KINDS[kind]))
    tau = dyn.inverse_dynamics(robot, q, v, a)
    dq, dv, dtau = mtr_dyn.forward_dynamics_derivatives(robot, q, v, tau)
    fq, fv = _central(lambda qq, vv: dyn.forward_dynamics(robot, qq, vv, tau), robot, q, v)
    D = dyn.mass_matrix(robot, q)
    s = _scale(robot, v, a)
    err = max(rel_err(D @ dq, D @ fq, s), rel_err(D @ dv, D @ fv, s))
    record(f"dqdd/dq, dqdd/dv {kind} vs central differences of qdd (times D)", err, FD_RTOL)
    assert err <= FD_RTOL
    eye = np.eye(robot.nv)
    err_inv = rel_err(dtau @ D, eye)
    record(f"dqdd/dtau . D = I {kind}", err_inv, INVERSE_RTOL)
    assert err_inv <= INVERSE_RTOL


# ---------------------------------------------------------- the three terms --
@pytest.mark.parametrize("kind", KINDS)
@given(data=st.data())
def test_the_terms_are_the_column_rule_derivatives(kind: str, data) -> None:
    """``∂D/∂q · q̈`` from ``mass_matrix_derivatives``, ``∂g/∂q`` from the recursion at
    q̇ = q̈ = 0 equal to ``gravity_derivatives``, and the three terms sum to ∂τ/∂q."""
    robot, q, v, a = data.draw(_cases(**KINDS[kind]))
    s = _scale(robot, v, a)
    dD_a, dCv, dg = mtr_dyn.inverse_dynamics_derivative_terms(robot, q, v, a)
    by_columns = np.einsum("kij,j->ik", mtr_dyn.mass_matrix_derivatives(robot, q), a)
    zero = np.zeros(robot.nv)
    recursion_g = mtr_dyn.inverse_dynamics_derivatives(robot, q, zero, zero)[0]
    total = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, a)[0]
    err = max(
        rel_err(dD_a, by_columns, s),
        rel_err(recursion_g, mtr_dyn.gravity_derivatives(robot, q), s),
        rel_err(dD_a + dCv + dg, total, s),
    )
    record(f"dtau/dq terms {kind} vs column rules", err, EXACT_RTOL)
    assert err <= EXACT_RTOL


@given(_cases(floating_base=False))
def test_velocity_derivative_is_twice_the_coriolis_matrix(case: tuple) -> None:
    """Fixed base, 1-dof joints: ``∂(C q̇)/∂q̇ = 2C`` (Christoffel symbols symmetric)."""
    robot, q, v, _ = case
    dv = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, np.zeros(robot.nv))[1]
    err = rel_err(dv, 2 * dyn.coriolis_matrix(robot, q, v), _scale(robot, v, 0 * v))
    record("dtau/dv = 2C fixed base", err, EXACT_RTOL)
    assert err <= EXACT_RTOL


def test_velocity_derivative_is_not_2c_on_a_floating_base() -> None:
    """The Boltzmann-Hamel term is not quadratic through symmetric symbols: on a
    floating base ``∂(C q̇)/∂q̇`` differs from 2C (guards against returning 2C)."""
    robot = ball_tree(0, kinds=("revolute", "revolute"), floating_base=True)
    rng = np.random.default_rng(3)
    q, v = random_configuration(robot, rng), rng.normal(size=robot.nv)
    dv = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, np.zeros(robot.nv))[1]
    assert rel_err(dv, 2 * dyn.coriolis_matrix(robot, q, v)) > 1e-3


# ---------------------------------------------------------------- Pinocchio --


def _pinocchio_errors(pin, robot, model, data, to_ours, q_pin, q, v, a) -> tuple[float, float]:
    tau = dyn.inverse_dynamics(robot, q, v, a)
    rnea = pin.computeRNEADerivatives(model, data, q_pin, v_pin := to_ours.v(v), to_ours.v(a))
    ours_id = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, a)
    err_id = max(rel_err(o, to_ours.m(np.array(r))) for o, r in zip(ours_id, rnea[:2], strict=True))
    aba = pin.computeABADerivatives(model, data, q_pin, v_pin, to_ours.v(tau))
    Minv = np.array(aba[2])  # measured: the whole matrix (pin 4.1), not one triangle
    assert rel_err(Minv, Minv.T) <= EXACT_RTOL
    ours_fd = mtr_dyn.forward_dynamics_derivatives(robot, q, v, tau)
    refs = (np.array(aba[0]), np.array(aba[1]), Minv)
    err_fd = max(rel_err(o, to_ours.m(r)) for o, r in zip(ours_fd, refs, strict=True))
    return err_id, err_fd


class _Maps:
    """Our v and matrices from/to Pinocchio's layout (identity for rebuilt trees)."""

    def __init__(self, layout=None) -> None:
        from mtr_dyn.engines import conventions as cv

        self.layout, self.cv = layout, cv

    def v(self, x: np.ndarray) -> np.ndarray:
        return x if self.layout is None else self.cv.pin_from_ours_vector(x, self.layout)

    def m(self, A: np.ndarray) -> np.ndarray:
        return A if self.layout is None else self.cv.ours_from_pin_matrix(A, self.layout)


@pytest.mark.parametrize("name", ROBOTS)
def test_robots_agree_with_pinocchio(name: str) -> None:
    pin = pytest.importorskip("pinocchio")
    robot, p = robot_and_pinocchio(name)
    rng = np.random.default_rng(14)
    worst_id = worst_fd = 0.0
    for _ in range(3):
        q = random_configuration(robot, rng)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        e_id, e_fd = _pinocchio_errors(
            pin, robot, p.model, p.data, _Maps(p.layout), p._q(q), q, v, a
        )
        worst_id, worst_fd = max(worst_id, e_id), max(worst_fd, e_fd)
    record(f"dtau vs Pinocchio computeRNEADerivatives {name}", worst_id, EXACT_RTOL)
    record(f"dqdd vs Pinocchio computeABADerivatives {name}", worst_fd, EXACT_FD_RTOL)
    assert worst_id <= EXACT_RTOL
    assert worst_fd <= EXACT_FD_RTOL


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize(
    "kinds",
    [
        ("ball",),
        ("ball", "revolute", "ball", "prismatic"),
        ("revolute", "ball", "ball", "prismatic"),
    ],
)
def test_ball_trees_agree_with_pinocchio(kinds: tuple, floating: bool) -> None:
    """Our tree rebuilt in Pinocchio (same q and v layout: no map needed)."""
    pin = pytest.importorskip("pinocchio")
    from helpers.pinocchio_models import pinocchio_model

    worst_id = worst_fd = 0.0
    for seed in range(3):
        robot = ball_tree(seed, kinds=kinds, floating_base=floating)
        model, _ = pinocchio_model(robot)
        rng = np.random.default_rng(seed)
        q = random_configuration(robot, rng)
        v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        e_id, e_fd = _pinocchio_errors(pin, robot, model, model.createData(), _Maps(), q, q, v, a)
        worst_id, worst_fd = max(worst_id, e_id), max(worst_fd, e_fd)
    record("dtau, dqdd ball trees vs Pinocchio", max(worst_id, worst_fd), EXACT_FD_RTOL)
    assert worst_id <= EXACT_RTOL
    assert worst_fd <= EXACT_FD_RTOL


# -------------------------------------------------------------------- batch --
@given(_cases(floating_base=None, ball=True), st.integers(1, 4))
def test_a_batch_equals_the_stack_of_single_states(case: tuple, B: int) -> None:
    robot = case[0]
    rng = np.random.default_rng(B)
    qb = random_configuration(robot, rng, size=B)
    vb, ab = rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))
    tb = dyn.inverse_dynamics(robot, qb, vb, ab)
    for fn, x in (
        (mtr_dyn.inverse_dynamics_derivatives, ab),
        (mtr_dyn.forward_dynamics_derivatives, tb),
        (mtr_dyn.inverse_dynamics_derivative_terms, ab),
    ):
        batch = fn(robot, qb, vb, x)
        stacked = [fn(robot, qb[i], vb[i], x[i]) for i in range(B)]
        for j, part in enumerate(batch):
            assert part.shape == (B, robot.nv, robot.nv)
            np.testing.assert_array_equal(part, np.stack([s[j] for s in stacked]))


def test_bad_input_names_the_argument() -> None:
    robot = ball_tree(0, kinds=("revolute", "revolute"), floating_base=False)
    with pytest.raises(mtr_dyn.StateError, match="qdd"):
        mtr_dyn.inverse_dynamics_derivatives(robot, np.zeros(2), np.zeros(2), np.zeros(3))
    with pytest.raises(mtr_dyn.StateError, match="tau"):
        mtr_dyn.forward_dynamics_derivatives(robot, np.zeros(2), np.zeros(2), [np.nan, 0.0])


# ------------------------------------------------------------- compiled loop --
# The compiled loop and the numpy path sum the same terms in another order: their
# difference is round-off, ~nb · 10 eps of the torque scale.
PATHS_RTOL = 1e-12


@given(_cases(floating_base=None))
def test_the_compiled_loop_equals_the_numpy_path(case: tuple) -> None:
    pytest.importorskip("numba")
    from mtr_dyn.dynamics.rnea_derivatives import inverse_dynamics_derivatives_batch

    robot, q, v, a = case
    args = (robot, q[None], v[None], a[None])
    compiled = inverse_dynamics_derivatives_batch(*args, numba=True)
    reference = inverse_dynamics_derivatives_batch(*args, numba=False)
    s = _scale(robot, v, a)
    err = max(rel_err(x, y, s) for x, y in zip(compiled, reference, strict=True))
    record("dtau compiled loop vs numpy path", err, PATHS_RTOL)
    assert err <= PATHS_RTOL


@given(_cases(floating_base=None, ball=True))
def test_velocity_derivative_with_the_hamel_terms(case: tuple) -> None:
    """``∂(C q̇)/∂q̇ = 2C + H(p) − K`` (derivation in mtr_dyn.dynamics.derivatives' docstring)."""
    from mtr_dyn.model.rotations import skew

    robot, q, v, _ = case
    dv = mtr_dyn.inverse_dynamics_derivatives(robot, q, v, np.zeros(robot.nv))[1]
    D = dyn.mass_matrix(robot, q)
    H = dyn.hamel(robot, D[None], v[None])[0]
    K = np.zeros_like(D)
    if robot.floating_base:
        w, vl = v[3:6], v[0:3]
        ad_star = np.zeros((6, 6))
        ad_star[:3, :3] = ad_star[3:, 3:] = -skew(w)
        ad_star[3:, :3] = -skew(vl)
        K[:6] = ad_star @ D[:6]
    for j, joint in enumerate(robot.joints):
        if joint.is_ball:
            s = robot.v_index(j)
            K[s : s + 3] = -skew(v[s : s + 3]) @ D[s : s + 3]
    expected = 2 * dyn.coriolis_matrix(robot, q, v) + H - K
    err = rel_err(dv, expected, _scale(robot, v, 0 * v))
    record("dtau/dv = 2C + H - K (floating base, balls)", err, EXACT_RTOL)
    assert err <= EXACT_RTOL
