"""Laws of rigid-body dynamics on random robots, with no reference library.

Random URDF trees of 1-8 bodies (revolute, continuous, prismatic and fixed joints;
fixed and floating bases; masses log-uniform in 1e-3..1e3 kg, so up to six
decades within one robot), states within the joint limits. One law per test:

* D symmetric positive definite;
* Ḋ − 2C skew-symmetric; Ḋ equals a central difference of D along q̇ (once);
* g = ∂P/∂q by central differences (along the quasi-velocity directions for a
  floating base);
* Euler-Lagrange τ (``D q̈ + C q̇ + g`` from the matrices, and ``inverse_dynamics``)
  equals recursive Newton-Euler τ;
* forward dynamics inverts inverse dynamics;
* ½ q̇ᵀ D q̇ = ½ Σ (m v_cᵀ v_c + ωᵀ 𝓘 ω) from the bodies' point Jacobians;
* energy conservation under an RK4 integration (τ = 0, no gravity);
* floating base: D independent of the base pose; the Boltzmann-Hamel term is
  needed (Christoffel symbols alone miss Newton-Euler).

Errors are relative and norm-wise with a floor set by the problem's scale (see
tests/helpers/tolerances.py). The largest error of each test is recorded in
tests/artifacts/property_errors.json.

Floating-base steps follow the velocity layout of mtr_dyn.model.robot,
``v = (Rᵀ ṗ, ω_body)``: moving along v for a time t means
``p ← p + t R v_lin`` and ``R ← R exp(t [ω]×)``.
"""

from __future__ import annotations

import math

import numpy as np
from helpers.record import record
from helpers.scale import Scale
from helpers.strategies import robots, states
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
from hypothesis import assume, example, given
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.kinematics.forward import forward_kinematics
from mtr_dyn.kinematics.jacobian import point_jacobian_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import (
    matrix_from_axis_angle,
    matrix_from_quaternion,
    quaternion_from_matrix,
)

MIN_MASS, MAX_MASS = 1e-3, 1e3


@st.composite
def cases(
    draw: st.DrawFn, floating_base: bool | None = None
) -> tuple[Robot, np.ndarray, np.ndarray, np.ndarray]:
    """(robot, q, v, a): a random tree (1-8 bodies) and a state within its limits."""
    robot, _ = draw(robots(8, floating_base, MIN_MASS, MAX_MASS))
    q, v, a = draw(states(robot))
    return robot, q, v, a


# ------------------------------------------------------- moving along v ------
def retract(robot: Robot, q: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
    """The configuration reached from q moving with the (constant) velocity v for time t."""
    out = np.array(q, dtype=float)
    off = 0
    if robot.floating_base:
        R = matrix_from_quaternion(out[3:7])
        out[0:3] = out[0:3] + t * (R @ v[0:3])
        w = np.asarray(v[3:6], dtype=float)
        nw = float(np.linalg.norm(w))
        dR = np.eye(3) if nw == 0.0 else matrix_from_axis_angle(w / nw, nw * t)
        out[3:7] = quaternion_from_matrix(R @ dR)
        off = 7
    out[off:] = out[off:] + t * np.asarray(v[robot.base_nv :], dtype=float)
    return out


def central_difference(f, robot: Robot, q: np.ndarray, v: np.ndarray, h: float) -> np.ndarray:  # noqa: ANN001
    """``(f(q ⊕ h v) − f(q ⊖ h v)) / 2h``, the derivative of f along v."""
    return (np.asarray(f(retract(robot, q, v, h))) - np.asarray(f(retract(robot, q, v, -h)))) / (
        2.0 * h
    )


# -------------------------------------------------------------------- laws --
@given(cases())
def test_mass_matrix_symmetric_positive_definite(case: tuple) -> None:
    robot, q, _, _ = case
    D = dyn.mass_matrix(robot, q)
    err = rel_err(D.T, D)
    record("D symmetric", err, sum_rtol(len(robot.bodies)))
    assert err <= sum_rtol(len(robot.bodies))
    # Positive definiteness on the Jacobi-scaled matrix (same signature as D), whose
    # round-off does not depend on the mass ratio; see _tolerances.PD_RTOL_PER_DOF2.
    s = 1.0 / np.sqrt(np.diag(D))
    lam = np.linalg.eigvalsh(D * s[:, None] * s[None, :])
    # Recorded as the margin pd_rtol λmax / λmin, which must stay below 1.
    margin = pd_rtol(robot.nv) * lam[-1] / lam[0] if lam[0] > 0 else math.inf
    record("D positive definite margin", margin, 1.0)
    assert lam[0] > pd_rtol(robot.nv) * lam[-1]
    np.linalg.cholesky(D)  # and the factorisation forward_dynamics relies on succeeds


@given(cases())
def test_Ddot_minus_2C_is_skew_symmetric(case: tuple) -> None:
    robot, q, v, a = case
    Ddot = dyn.mass_matrix_rate(robot, q, v)
    C = dyn.coriolis_matrix(robot, q, v)
    N = Ddot - 2.0 * C
    sc = Scale(robot, q, v, a)
    floor = max(float(np.linalg.norm(Ddot) + 2.0 * np.linalg.norm(C)), sc.inertia * sc.W)
    err = rel_err(N + N.T, np.zeros_like(N), floor)
    record("Ddot - 2C skew residual", err, sum_rtol(len(robot.bodies)))
    assert err <= sum_rtol(len(robot.bodies))


@given(cases())
def test_mass_matrix_rate_is_the_derivative_along_the_velocity(case: tuple) -> None:
    robot, q, v, a = case
    nv = float(np.linalg.norm(v))
    assume(nv > 1e-3)
    u = v / nv  # unit direction: the step FD_STEP is then a length in q-space
    fd = central_difference(lambda qq: dyn.mass_matrix(robot, qq), robot, q, u, FD_STEP)
    sc = Scale(robot, q, u, a)
    err = rel_err(dyn.mass_matrix_rate(robot, q, u), fd, sc.inertia * sc.W)
    record("Ddot vs central difference of D", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_gravity_vector_is_the_gradient_of_the_potential(case: tuple) -> None:
    robot, q, v, a = case
    eye = np.eye(robot.nv)
    P = lambda qq: dyn.potential_energy(robot, qq)  # noqa: E731
    fd = np.array([central_difference(P, robot, q, eye[k], FD_STEP) for k in range(robot.nv)])
    sc = Scale(robot, q, v, a)
    err = rel_err(dyn.gravity_vector(robot, q), fd, sc.M * sc.g * sc.L)
    record("g vs central difference of P", err, FD_RTOL)
    assert err <= FD_RTOL


@given(cases())
def test_euler_lagrange_equals_newton_euler(case: tuple) -> None:
    """The lecture's ``D q̈ + C q̇ + g`` from the public D, C (Christoffel + Hamel) and g."""
    robot, q, v, a = case
    tau_el = dyn.mass_matrix(robot, q) @ a + dyn.coriolis_matrix(robot, q, v) @ v
    tau_el = tau_el + dyn.gravity_vector(robot, q)
    err = rel_err(tau_el, newton_euler(robot, q, v, a), Scale(robot, q, v, a).force)
    tol = algorithm_rtol(len(robot.bodies))
    record("Euler-Lagrange vs Newton-Euler", err, tol)
    assert err <= tol


@given(cases())
def test_inverse_dynamics_equals_newton_euler(case: tuple) -> None:
    """``inverse_dynamics`` (evaluated without the n³ tensor) against Newton-Euler.

    The numpy recursion: the compiled ``newton_euler`` is the kernel that
    ``inverse_dynamics`` itself runs, so only the numpy one is an independent check."""
    robot, q, v, a = case
    tau_ne = newton_euler(robot, q, v, a, numba=False)
    err = rel_err(dyn.inverse_dynamics(robot, q, v, a), tau_ne, Scale(robot, q, v, a).force)
    tol = algorithm_rtol(len(robot.bodies))
    record("inverse_dynamics vs Newton-Euler", err, tol)
    assert err <= tol


@given(cases())
def test_forward_dynamics_inverts_inverse_dynamics(case: tuple) -> None:
    """Backward error: ``τ(q̈_fd)`` reproduces τ. (q̈ itself is only as accurate as
    κ(D) allows, up to ~1e12 with six decades of masses, so it is not compared.)"""
    robot, q, v, a = case
    tau = dyn.inverse_dynamics(robot, q, v, a)
    a_fd = dyn.forward_dynamics(robot, q, v, tau)
    sc = Scale(robot, q, v, a)
    floor = sc.force + float(np.linalg.norm(dyn.mass_matrix(robot, q)) * np.linalg.norm(a_fd))
    err = rel_err(dyn.inverse_dynamics(robot, q, v, a_fd), tau, floor)
    tol = algorithm_rtol(len(robot.bodies))
    record("forward dynamics residual", err, tol)
    assert err <= tol


@given(cases())
def test_kinetic_energy_is_the_sum_over_bodies(case: tuple) -> None:
    robot, q, v, _ = case
    assert not np.any(robot.armature)  # rotor energy is in D only; random URDFs have none
    kin = forward_kinematics(robot, q)
    K = 0.0
    for b, body in enumerate(robot.bodies):
        J = point_jacobian_batch(robot, kin, b, kin.com[:, b])[0]
        vc, w = J[:3] @ v, J[3:] @ v
        R = kin.R[0, b]
        K += 0.5 * body.mass * vc @ vc + 0.5 * w @ (R @ body.inertia @ R.T) @ w
    # A sum of nonnegative terms: no cancellation, no floor needed.
    err = rel_err(dyn.kinetic_energy(robot, q, v), K)
    record("kinetic energy vs body sum", err, sum_rtol(len(robot.bodies)))
    assert err <= sum_rtol(len(robot.bodies))


def _quat_rate(quat: np.ndarray, w_body: np.ndarray) -> np.ndarray:
    """``½ quat ⊗ (ω, 0)`` for ``Ṙ = R [ω]×`` (ω in the body frame), (x, y, z, w) order."""
    u, s = quat[:3], quat[3]
    return 0.5 * np.concatenate([s * w_body + np.cross(u, w_body), [-u @ w_body]])


def _normalised(robot: Robot, q: np.ndarray) -> np.ndarray:
    if robot.floating_base:
        q = q.copy()
        q[3:7] /= np.linalg.norm(q[3:7])
    return q


def _state_rate(robot: Robot, x: np.ndarray) -> np.ndarray:
    """d/dt (q, v) with τ = 0 (q̇ from the quasi-velocity, v̇ from forward dynamics)."""
    q, v = _normalised(robot, x[: robot.nq]), x[robot.nq :]
    qdot = np.empty(robot.nq)
    off = 0
    if robot.floating_base:
        qdot[0:3] = matrix_from_quaternion(q[3:7]) @ v[0:3]
        qdot[3:7] = _quat_rate(q[3:7], v[3:6])
        off = 7
    qdot[off:] = v[robot.base_nv :]
    vdot = dyn.forward_dynamics(robot, q, v, np.zeros(robot.nv))
    return np.concatenate([qdot, vdot])


@given(cases())
def test_energy_is_conserved_without_gravity_and_torque(case: tuple) -> None:
    robot, q, v, _ = case
    robot = robot.replace(gravity=[0.0, 0.0, 0.0])
    x = np.concatenate([q, v])
    E0 = float(dyn.kinetic_energy(robot, q, v))
    drift = 0.0
    for _ in range(round(ENERGY_T / ENERGY_DT)):
        h = ENERGY_DT
        k1 = _state_rate(robot, x)
        k2 = _state_rate(robot, x + 0.5 * h * k1)
        k3 = _state_rate(robot, x + 0.5 * h * k2)
        k4 = _state_rate(robot, x + h * k3)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
        x[: robot.nq] = _normalised(robot, x[: robot.nq])
        E = float(dyn.kinetic_energy(robot, x[: robot.nq], x[robot.nq :]))
        drift = max(drift, abs(E - E0))
    err = drift / max(E0, np.finfo(float).tiny)
    record("energy drift (RK4, 0.1 s, dt 1e-3)", err, ENERGY_DRIFT_RTOL)
    assert err <= ENERGY_DRIFT_RTOL


@given(cases(floating_base=True), st.data())
def test_mass_matrix_does_not_depend_on_the_base_pose(case: tuple, data: st.DataObject) -> None:
    robot, q, _, _ = case
    other = data.draw(states(robot)).q
    moved = np.concatenate([other[:7], q[7:]])
    err = rel_err(dyn.mass_matrix(robot, moved), dyn.mass_matrix(robot, q))
    record("D independent of the base pose", err, sum_rtol(len(robot.bodies)))
    assert err <= sum_rtol(len(robot.bodies))


# ------------------------------------------------ the Boltzmann-Hamel term --
def christoffel_only_bias(robot: Robot, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``Σ_ij c_ijk v_i v_j + g``: the bias without the Hamel term (wrong for a free base)."""
    c = dyn.christoffel(robot, q)
    return np.einsum("ijk,i,j->k", c, v, v) + dyn.gravity_vector(robot, q)


FREE_BOX = """<?xml version="1.0"?>
<robot name="free_box">
  <link name="box">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/>
    </inertial>
  </link>
</robot>
"""


def test_hamel_term_is_needed_for_a_free_body() -> None:
    """One free rigid body, com at the base origin, no gravity, q̈ = 0.

    Newton-Euler in the body frame: ``f = m (v̇ + ω × v)``, ``n = 𝓘 ω̇ + ω × 𝓘 ω``.
    D is constant in the quasi-velocities, so every Christoffel symbol is 0 and
    the Christoffel-only bias is 0: it misses both gyroscopic terms.
    """
    robot = robot_from_urdf_text(FREE_BOX, floating_base=True, gravity=(0.0, 0.0, 0.0))
    quat = np.array([0.3, -0.2, 0.5, 0.7])
    q = np.concatenate([[0.4, -1.0, 2.0], quat / np.linalg.norm(quat)])
    v = np.array([1.0, -0.5, 0.3, 0.2, 0.7, -1.1])
    m, I = 2.0, np.diag([0.1, 0.2, 0.25])
    vl, w = v[:3], v[3:]
    euler = np.concatenate([m * np.cross(w, vl), np.cross(w, I @ w)])
    scale = m * np.linalg.norm(w) * np.linalg.norm(vl) + np.linalg.norm(I) * np.linalg.norm(w) ** 2
    assert rel_err(newton_euler(robot, q, v, np.zeros(6)), euler, scale) <= sum_rtol(1)
    assert rel_err(dyn.bias_forces(robot, q, v), euler, scale) <= sum_rtol(1)
    assert np.all(christoffel_only_bias(robot, q, v) == 0.0)
    assert rel_err(christoffel_only_bias(robot, q, v), euler) > 0.5


FREE_BALL = FREE_BOX.replace('ixx="0.1"', 'ixx="0.0625"').replace('iyy="0.2"', 'iyy="0.0625"')
FREE_BALL = FREE_BALL.replace('izz="0.25"', 'izz="0.0625"').replace('value="2.0"', 'value="1.0"')


def _free_ball_spinning() -> tuple:
    # Found by hypothesis: a ball spinning about its com has momentum but ω × p = 0,
    # so the Hamel term vanishes there (the test must not expect it to matter).
    robot = robot_from_urdf_text(FREE_BALL, floating_base=True)
    return robot, np.array([0.0, 0, 0, 0, 1, 0, 0]), np.array([0.0, 0, 0, 0, 0, 1]), np.zeros(6)


@example(case=_free_ball_spinning())
@given(cases(floating_base=True))
def test_hamel_term_is_needed_on_random_floating_robots(case: tuple) -> None:
    """Christoffel symbols alone miss Newton-Euler by the gyroscopic term of the base.

    The base rows of τ are the rate of the whole robot's momentum ``h = (D v)_base``
    (expressed in the turning, moving base frame) plus the terms that frame's motion
    adds, ``(ω × h_lin, v_lin × h_lin + ω × h_ang)`` (Euler's equations for the
    momentum of the system). The Christoffel symbols of D carry none of them: D does
    not depend on the base pose.
    """
    robot, q, v, _ = case
    sc = Scale(robot, q, v, np.zeros(robot.nv))
    tol = algorithm_rtol(len(robot.bodies))
    ne = newton_euler(robot, q, v, np.zeros(robot.nv))
    assert rel_err(dyn.bias_forces(robot, q, v), ne, sc.force) <= tol
    h = (dyn.mass_matrix(robot, q) @ v)[:6]
    vl, w = v[:3], v[3:6]
    frame_terms = np.concatenate([np.cross(w, h[:3]), np.cross(vl, h[:3]) + np.cross(w, h[3:])])
    missing = ne - christoffel_only_bias(robot, q, v)
    expected = np.concatenate([frame_terms, np.zeros(robot.n_joints)])
    assert rel_err(missing, expected, sc.force) <= tol
    # Wherever those terms are not negligible, the Christoffel-only bias is wrong.
    assume(np.linalg.norm(frame_terms) > 1e-3 * sc.force)
    assert rel_err(christoffel_only_bias(robot, q, v), ne) > 1e-4
