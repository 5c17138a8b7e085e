"""Laws of rigid-body dynamics on random trees with ball joints mixed in.

The random URDF trees of tests/helpers/strategies.py (fixed and floating bases) with some
joints turned into ball joints (:func:`strategies.ball_robots`). Every derivative
is taken along the group increment, ``q ⊕ δ`` = :func:`mtr_dyn.model.configuration.integrate`
(``quat ⊗ exp(δ_ω)`` for a ball: δ in the child frame, as v), never in the
quaternion's four components. Tolerances: tests/helpers/tolerances.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.record import record
from helpers.strategies import S_MAX, ball_robots, states
from helpers.tolerances import (
    ENERGY_DRIFT_RTOL,
    ENERGY_DT,
    ENERGY_T,
    FD_RTOL,
    FD_STEP,
    algorithm_rtol,
    pd_rtol,
    rel_err,
    sum_rtol,
)
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.kinematics.forward import forward_kinematics
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.model.configuration import integrate, random_configuration
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import log_map, matrix_from_axis_angle, matrix_from_quaternion

MIN_MASS, MAX_MASS = 1e-3, 1e3


@st.composite
def cases(draw: st.DrawFn, floating_base: bool | None = None) -> tuple:
    """(robot, q, v, a): a random tree with ball joints and a state."""
    robot = draw(ball_robots(8, floating_base, MIN_MASS, MAX_MASS))
    q, v, a = draw(states(robot))
    return robot, q, v, a


class Scale:
    """Sizes of the summed terms (as in tests/dynamics/test_properties.py)."""

    def __init__(self, robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> None:
        kin = forward_kinematics(robot, q)
        pts = np.concatenate([kin.com[0], kin.o[0], kin.p[0]]) - kin.p[0, 0]
        self.L = float(np.max(np.linalg.norm(pts, axis=1))) + math.sqrt(S_MAX)
        self.M = robot.mass
        self.W = float(np.linalg.norm(v)) * (1.0 + 1.0 / self.L)
        self.A = float(np.linalg.norm(a)) * (1.0 + 1.0 / self.L)
        self.g = float(np.linalg.norm(robot.gravity))

    @property
    def inertia(self) -> float:
        return self.M * self.L**2

    @property
    def force(self) -> float:
        return self.M * self.L * self.g + self.inertia * (self.A + self.W**2)


def along(f, robot: Robot, q: np.ndarray, u: np.ndarray, h: float = FD_STEP) -> np.ndarray:  # noqa: ANN001
    """Central difference of f along the group increment: ``(f(q ⊕ hu) − f(q ⊕ −hu)) / 2h``."""
    return (
        np.asarray(f(integrate(robot, q, h * u))) - np.asarray(f(integrate(robot, q, -h * u)))
    ) / (2.0 * h)


# ----------------------------------------------------------- the increment --
@given(cases())
def test_integrate_turns_each_ball_in_its_child_frame(case: tuple) -> None:
    robot, q, v, _ = case
    out = integrate(robot, q, v)
    for j, joint in enumerate(robot.joints):
        s, t = robot.q_index(j), robot.v_index(j)
        if joint.is_ball:
            w = v[t : t + 3]
            n = float(np.linalg.norm(w))
            step = matrix_from_axis_angle(w / n, n) if n else np.eye(3)
            expected = matrix_from_quaternion(q[s : s + 4]) @ step
            assert np.abs(matrix_from_quaternion(out[s : s + 4]) - expected).max() < 1e-14
            assert abs(np.linalg.norm(out[s : s + 4]) - 1.0) < 1e-15
        else:
            assert out[s] == q[s] + v[t]


# -------------------------------------------------------------------- laws --
@given(cases())
def test_mass_matrix_symmetric_positive_definite(case: tuple) -> None:
    robot, q, _, _ = case
    D = dyn.mass_matrix(robot, q)
    assert rel_err(D.T, D) <= sum_rtol(len(robot.bodies))
    s = 1.0 / np.sqrt(np.diag(D))
    lam = np.linalg.eigvalsh(D * s[:, None] * s[None, :])
    record("ball: D positive definite margin", pd_rtol(robot.nv) * lam[-1] / lam[0], 1.0)
    assert lam[0] > pd_rtol(robot.nv) * lam[-1]


@given(cases())
def test_Ddot_minus_2C_is_skew_and_Ddot_is_the_rate_along_the_motion(case: tuple) -> None:
    robot, q, v, a = case
    Ddot = dyn.mass_matrix_rate(robot, q, v)
    C = dyn.coriolis_matrix(robot, q, v)
    N = Ddot - 2.0 * C
    sc = Scale(robot, q, v, a)
    floor = max(float(np.linalg.norm(Ddot) + 2.0 * np.linalg.norm(C)), sc.inertia * sc.W)
    err = rel_err(N + N.T, np.zeros_like(N), floor)
    record("ball: Ddot - 2C skew residual", err, sum_rtol(len(robot.bodies)))
    assert err <= sum_rtol(len(robot.bodies))
    # Ḋ along the true motion: q(t) = q ⊕ t v (constant ω in the child frame is exactly
    # the quaternion rate ½ quat ⊗ (ω, 0)).
    # Along the unit direction u = v/|v| (Ḋ is linear in v): the step FD_STEP is then a
    # length in q-space, and a tiny drawn v (hypothesis found 1e-69) cannot hide under
    # the differences' round-off.
    nv = float(np.linalg.norm(v))
    assume(nv > 1e-3)
    u = v / nv
    fd = along(lambda qq: dyn.mass_matrix(robot, qq), robot, q, u)
    su = Scale(robot, q, u, a)
    err = rel_err(dyn.mass_matrix_rate(robot, q, u), fd, su.inertia * su.W)
    record("ball: Ddot vs central difference of D", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_mass_matrix_derivatives_are_tangent_space_derivatives(case: tuple) -> None:
    """``∂D/∂q_k`` along each direction of v, ball dofs included (the within-ball rule)."""
    robot, q, v, a = case
    dD = dyn.mass_matrix_derivatives(robot, q)
    eye = np.eye(robot.nv)
    fd = np.array(
        [along(lambda qq: dyn.mass_matrix(robot, qq), robot, q, eye[k]) for k in range(robot.nv)]
    )
    sc = Scale(robot, q, eye[0], a)
    err = rel_err(dD, fd, sc.inertia)
    record("ball: dD/dq vs central differences", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_gravity_vector_is_the_gradient_of_the_potential(case: tuple) -> None:
    robot, q, v, a = case
    eye = np.eye(robot.nv)
    P = lambda qq: dyn.potential_energy(robot, qq)  # noqa: E731
    fd = np.array([along(P, robot, q, eye[k]) for k in range(robot.nv)])
    sc = Scale(robot, q, v, a)
    err = rel_err(dyn.gravity_vector(robot, q), fd, sc.M * sc.g * sc.L)
    record("ball: g vs central difference of P", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_euler_lagrange_and_inverse_dynamics_equal_newton_euler(case: tuple) -> None:
    robot, q, v, a = case
    tau_ne = newton_euler(robot, q, v, a)
    D, C, g = (
        dyn.mass_matrix(robot, q),
        dyn.coriolis_matrix(robot, q, v),
        dyn.gravity_vector(robot, q),
    )
    sc = Scale(robot, q, v, a)
    tol = algorithm_rtol(len(robot.bodies))
    for name, tau in (
        ("D a + C v + g", D @ a + C @ v + g),
        ("inverse_dynamics", dyn.inverse_dynamics(robot, q, v, a)),
        ("bias + D a", dyn.bias_forces(robot, q, v) + D @ a),
        ("coriolis_forces + g + D a", dyn.coriolis_forces(robot, q, v) + g + D @ a),
    ):
        err = rel_err(tau, tau_ne, sc.force)
        record(f"ball: {name} vs Newton-Euler", err, tol)
        assert err <= tol, name


@given(cases())
def test_forward_dynamics_inverts_inverse_dynamics(case: tuple) -> None:
    robot, q, v, a = case
    tau = dyn.inverse_dynamics(robot, q, v, a)
    a_fd = dyn.forward_dynamics(robot, q, v, tau)
    sc = Scale(robot, q, v, a)
    floor = sc.force + float(np.linalg.norm(dyn.mass_matrix(robot, q)) * np.linalg.norm(a_fd))
    assert rel_err(dyn.inverse_dynamics(robot, q, v, a_fd), tau, floor) <= algorithm_rtol(
        len(robot.bodies)
    )


@given(cases())
def test_kinetic_energy_is_the_sum_over_bodies(case: tuple) -> None:
    """½ vᵀ D v against ½ Σ (m |ċ|² + ωᵀ 𝓘 ω) with ċ and ω from central differences of
    forward kinematics along the motion (no Jacobian involved)."""
    robot, q, v, a = case
    # A unit direction (K is quadratic in v): with a tiny drawn v (hypothesis found
    # 7.8e-69) the differences would vanish under round-off.
    nv = float(np.linalg.norm(v))
    assume(nv > 1e-3)
    v = v / nv
    h = FD_STEP
    kp = forward_kinematics(robot, integrate(robot, q, h * v))
    km = forward_kinematics(robot, integrate(robot, q, -h * v))
    kin = forward_kinematics(robot, q)
    K = 0.0
    for b, body in enumerate(robot.bodies):
        vc = (kp.com[0, b] - km.com[0, b]) / (2 * h)
        w = log_map(kp.R[0, b] @ km.R[0, b].T) / (2 * h)  # world-frame ω
        R = kin.R[0, b]
        K += 0.5 * body.mass * vc @ vc + 0.5 * w @ (R @ body.inertia @ R.T) @ w
    sc = Scale(robot, q, v, a)
    err = rel_err(dyn.kinetic_energy(robot, q, v), K, sc.inertia * sc.W**2)
    record("ball: kinetic energy vs body sum (FD velocities)", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_jacobians_are_derivatives_of_forward_kinematics(case: tuple) -> None:
    robot, q, _, a = case
    J = link_jacobians(robot, q)  # (nb, 6, nv) at every body origin
    eye = np.eye(robot.nv)
    kin = forward_kinematics(robot, q)
    fd = np.empty_like(J)
    for k in range(robot.nv):
        kp = forward_kinematics(robot, integrate(robot, q, FD_STEP * eye[k]))
        km = forward_kinematics(robot, integrate(robot, q, -FD_STEP * eye[k]))
        fd[:, :3, k] = (kp.p[0] - km.p[0]) / (2 * FD_STEP)
        fd[:, 3:, k] = log_map(kp.R[0] @ np.swapaxes(km.R[0], 1, 2)) / (2 * FD_STEP)
    del kin
    err = rel_err(J, fd, Scale(robot, q, eye[0], a).L)
    record("ball: Jacobians vs central differences", err, FD_RTOL)
    assert err <= FD_RTOL


# ----------------------------------------------------------------- batches --
BATCHED = {
    "mass_matrix": lambda r, q, v, a: dyn.mass_matrix(r, q),
    "mass_matrix_derivatives": lambda r, q, v, a: dyn.mass_matrix_derivatives(r, q),
    "christoffel": lambda r, q, v, a: dyn.christoffel(r, q),
    "coriolis_matrix": lambda r, q, v, a: dyn.coriolis_matrix(r, q, v),
    "mass_matrix_rate": lambda r, q, v, a: dyn.mass_matrix_rate(r, q, v),
    "coriolis_forces": lambda r, q, v, a: dyn.coriolis_forces(r, q, v),
    "gravity_vector": lambda r, q, v, a: dyn.gravity_vector(r, q),
    "bias_forces": lambda r, q, v, a: dyn.bias_forces(r, q, v),
    "inverse_dynamics": lambda r, q, v, a: dyn.inverse_dynamics(r, q, v, a),
    "forward_dynamics": lambda r, q, v, a: dyn.forward_dynamics(r, q, v, a),
    "kinetic_energy": lambda r, q, v, a: dyn.kinetic_energy(r, q, v),
    "potential_energy": lambda r, q, v, a: dyn.potential_energy(r, q),
    "newton_euler": lambda r, q, v, a: newton_euler(r, q, v, a),
    "link_jacobians": lambda r, q, v, a: link_jacobians(r, q),
    "integrate": lambda r, q, v, a: integrate(r, q, v),
}


@pytest.mark.parametrize("floating", [False, True])
@pytest.mark.parametrize("name", sorted(BATCHED))
def test_batch_is_the_stack_of_single_states_and_empty_batches_work(
    name: str, floating: bool
) -> None:
    from helpers.ball_robots import ball_tree

    robot = ball_tree(5, floating_base=floating)
    rng = np.random.default_rng(2)
    B = 4
    q = random_configuration(robot, rng, B)
    v, a = rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))
    fn = BATCHED[name]
    batch = fn(robot, q, v, a)
    singles = np.stack([fn(robot, q[i], v[i], a[i]) for i in range(B)])
    np.testing.assert_allclose(batch, singles, rtol=1e-12, atol=1e-12)
    empty = fn(robot, q[:0], v[:0], a[:0])
    assert empty.shape == (0,) + singles.shape[1:]


@given(cases(), st.sampled_from([True, False, None]))
@settings(max_examples=20)
def test_ball_robots_take_the_numpy_path_whatever_numba_says(
    case: tuple, numba: bool | None
) -> None:
    """The kernels handle 1-dof joints only: ``numba=True`` on a ball robot falls back
    to numpy (documented in mtr_dyn.dynamics.fast.dispatch) and agrees with the tensor formulas."""
    robot, q, v, a = case
    qb, vb, ab = q[None], v[None], a[None]
    if numba and not fastpath.numba_available():
        pytest.skip("numba is not installed")
    D = fastpath.mass_matrix_chunk(robot, qb, numba=numba)[0]
    tau = fastpath.bias_chunk(robot, qb, vb, ab, numba=numba)[0]
    sc = Scale(robot, q, v, a)
    tol = algorithm_rtol(len(robot.bodies))
    assert rel_err(
        D,
        dyn.mass_matrix_from_columns(
            robot, dyn.body_columns(robot, forward_kinematics(robot, q)), 1
        )[0],
    ) <= sum_rtol(len(robot.bodies))
    tensor = D @ a + dyn.coriolis_matrix(robot, q, v) @ v + dyn.gravity_vector(robot, q)
    assert rel_err(tau, tensor, sc.force) <= tol
    assert fastpath.chunk_size(robot) == fastpath.NUMPY_CHUNK


# ------------------------------------------------------ energy conservation --
def _quat_rate(quat: np.ndarray, w_child: np.ndarray) -> np.ndarray:
    """``½ quat ⊗ (ω, 0)`` for ``Ṙ = R [ω]×`` (ω in the child frame), (x, y, z, w) order."""
    u, s = quat[:3], quat[3]
    return 0.5 * np.concatenate([s * w_child + np.cross(u, w_child), [-u @ w_child]])


def _quaternion_starts(robot: Robot) -> list[tuple[int, int]]:
    """(q index, v index of ω) of every quaternion: the base's, then each ball's."""
    out = [(3, 3)] if robot.floating_base else []
    return out + [
        (robot.q_index(j), robot.v_index(j)) for j, jt in enumerate(robot.joints) if jt.is_ball
    ]


def _normalised(robot: Robot, q: np.ndarray) -> np.ndarray:
    q = q.copy()
    for s, _ in _quaternion_starts(robot):
        q[s : s + 4] /= np.linalg.norm(q[s : s + 4])
    return q


def _state_rate(robot: Robot, x: np.ndarray) -> np.ndarray:
    """d/dt (q, v) with τ = 0: q̇ written out per joint (not by integrate), v̇ by forward dynamics."""
    q, v = _normalised(robot, x[: robot.nq]), x[robot.nq :]
    qdot = np.empty(robot.nq)
    if robot.floating_base:
        qdot[0:3] = matrix_from_quaternion(q[3:7]) @ v[0:3]
    for j, joint in enumerate(robot.joints):
        if not joint.is_ball:
            qdot[robot.q_index(j)] = v[robot.v_index(j)]
    for s, t in _quaternion_starts(robot):
        qdot[s : s + 4] = _quat_rate(q[s : s + 4], v[t : t + 3])
    vdot = dyn.forward_dynamics(robot, q, v, np.zeros(robot.nv))
    return np.concatenate([qdot, vdot])


@settings(max_examples=25, deadline=None)
@given(cases())
def test_energy_is_conserved_without_gravity_and_torque(case: tuple) -> None:
    """RK4 of the quaternion ODE in its embedding (renormalised after each step) with
    the ball's Hamel term inside forward dynamics: K stays K(0) (tolerance as in
    tests/dynamics/test_properties.py)."""
    robot, q, v, _ = case
    robot = robot.replace(gravity=[0.0, 0.0, 0.0], armature=None)
    x = np.concatenate([q, v])
    E0 = float(dyn.kinetic_energy(robot, q, v))
    drift = 0.0
    h = ENERGY_DT
    for _ in range(round(ENERGY_T / ENERGY_DT)):
        k1 = _state_rate(robot, x)
        k2 = _state_rate(robot, x + 0.5 * h * k1)
        k3 = _state_rate(robot, x + 0.5 * h * k2)
        k4 = _state_rate(robot, x + h * k3)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        x[: robot.nq] = _normalised(robot, x[: robot.nq])
        E = float(dyn.kinetic_energy(robot, x[: robot.nq], x[robot.nq :]))
        drift = max(drift, abs(E - E0))
    err = drift / max(E0, np.finfo(float).tiny)
    record("ball: energy drift (RK4, 0.1 s, dt 1e-3)", err, ENERGY_DRIFT_RTOL)
    assert err <= ENERGY_DRIFT_RTOL
