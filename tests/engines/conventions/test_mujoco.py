"""engines/conventions/mujoco.py: the maps between our layout and MuJoCo's on a
hand-built layout (floating base, joints stored in another order, one ball joint).

Expected values come from the definitions: qvel stores ṗ_world where we store
``Rᵀ ṗ_world``, joints found by name; power ``τᵀ v`` and kinetic energy ``½ vᵀ M v`` are
the same in both coordinates; ``a_ours = d/dt v_ours`` along a trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.engines.conventions.joints import matrix_from_quat_xyzw
from mtr_dyn.engines.conventions.mujoco import (
    MujocoLayout,
    mj_force_from_ours,
    mj_qacc_from_ours,
    mj_qpos_from_ours,
    mj_qvel_from_ours,
    mj_velocity_map,
    ours_acc_from_mj,
    ours_bias_from_mj,
    ours_force_from_mj,
    ours_jacobian_from_mj,
    ours_matrix_from_mj,
    ours_q_from_mj_qpos,
    velocity_product_term,
)

RNG = np.random.default_rng(7)

# Ours: free flyer, then a (1 dof), b (ball), c (1 dof): nq 7 + 1 + 4 + 1, nv 6 + 1 + 3 + 1.
# MuJoCo keeps them in another order: free (qpos 0..6, qvel 0..5), c, b, a.
LAY = MujocoLayout(
    floating=True, joint_names=("a", "b", "c"), free_qposadr=0, free_dofadr=0,
    qposadr=(12, 8, 7), dofadr=(10, 7, 6), nq=13, nv=11, ball=(False, True, False),
)
FIXED = MujocoLayout(
    floating=False, joint_names=("a", "b"), free_qposadr=-1, free_dofadr=-1,
    qposadr=(1, 0), dofadr=(1, 0), nq=2, nv=2,
)


def _q() -> np.ndarray:
    quat = RNG.normal(size=4)
    ball = RNG.normal(size=4)
    return np.r_[RNG.normal(size=3), quat / np.linalg.norm(quat), RNG.normal(),
                 ball / np.linalg.norm(ball), RNG.normal()]


def test_qpos_puts_w_first_and_joints_by_address() -> None:
    q = _q()
    qpos = mj_qpos_from_ours(q, LAY)
    assert qpos[:3].tolist() == q[:3].tolist()
    assert qpos[3:7].tolist() == [q[6], q[3], q[4], q[5]]
    assert qpos[12] == q[7] and qpos[7] == q[12]
    # The ball joint as (w, x, y, z), renormalised.
    np.testing.assert_allclose(qpos[8:12], [q[11], q[8], q[9], q[10]], rtol=1e-15)


def test_qpos_round_trip_is_identity_on_unit_quaternions() -> None:
    for _ in range(10):
        q = _q()
        np.testing.assert_allclose(ours_q_from_mj_qpos(mj_qpos_from_ours(q, LAY), LAY), q,
                                   atol=1e-15)
    qf = RNG.normal(size=2)
    assert ours_q_from_mj_qpos(mj_qpos_from_ours(qf, FIXED), FIXED).tolist() == qf.tolist()


def test_velocity_map_is_orthogonal_and_rotates_the_base_velocity() -> None:
    q = _q()
    S = mj_velocity_map(q, LAY)
    np.testing.assert_allclose(S @ S.T, np.eye(LAY.nv), atol=1e-14)
    R = matrix_from_quat_xyzw(q[3:7])
    qvel = RNG.normal(size=LAY.nv)
    v = mj_qvel_from_ours(S @ qvel, S)
    np.testing.assert_allclose(v, qvel, atol=1e-14)
    v_ours = S @ qvel
    np.testing.assert_allclose(v_ours[:3], R.T @ qvel[:3], atol=1e-14)  # v_lin = Rᵀ ṗ
    np.testing.assert_allclose(v_ours[3:6], qvel[3:6])  # ω_base on both sides
    assert v_ours[6] == qvel[10] and v_ours[10] == qvel[6]  # a and c by name
    np.testing.assert_allclose(v_ours[7:10], qvel[7:10])  # the ball's ω


def test_power_and_kinetic_energy_are_the_same_in_both_coordinates() -> None:
    q = _q()
    S = mj_velocity_map(q, LAY)
    v = RNG.normal(size=LAY.nv)
    tau = RNG.normal(size=LAY.nv)
    A = RNG.normal(size=(LAY.nv, LAY.nv))
    M_ours = A @ A.T
    qvel = mj_qvel_from_ours(v, S)
    tau_mj = mj_force_from_ours(tau, S)
    assert tau_mj @ qvel == pytest.approx(tau @ v)
    np.testing.assert_allclose(ours_force_from_mj(tau_mj, S), tau, atol=1e-14)
    M_mj = S.T @ M_ours @ S
    np.testing.assert_allclose(ours_matrix_from_mj(M_mj, S), M_ours, atol=1e-12)
    assert qvel @ M_mj @ qvel == pytest.approx(v @ M_ours @ v)
    # A Jacobian gives the same twist from either velocity.
    J_mj = RNG.normal(size=(6, LAY.nv))
    np.testing.assert_allclose(ours_jacobian_from_mj(J_mj, S) @ v, J_mj @ qvel, atol=1e-12)


def _quat_after(quat: np.ndarray, omega: np.ndarray, t: float) -> np.ndarray:
    """quat ⊗ exp(ω t) (ω in the base frame), (x, y, z, w)."""
    ang = np.linalg.norm(omega) * t
    axis = omega / np.linalg.norm(omega)
    d = np.r_[np.sin(ang / 2) * axis, np.cos(ang / 2)]
    av, aw, bv, bw = quat[:3], quat[3], d[:3], d[3]
    return np.r_[aw * bv + bw * av + np.cross(av, bv), aw * bw - av @ bv]


def test_acceleration_is_the_time_derivative_of_our_velocity() -> None:
    # A trajectory in MuJoCo's coordinates with constant qacc; v_ours(t) = S(q(t)) qvel(t).
    q0 = _q()
    qvel0 = RNG.normal(size=LAY.nv)
    qacc = RNG.normal(size=LAY.nv)

    def v_ours(t: float) -> np.ndarray:
        # The base turns at ω(0) (first order is all a derivative at 0 sees; only the
        # rotation enters S).
        q = q0.copy()
        q[3:7] = _quat_after(q0[3:7], qvel0[3:6], t)
        return mj_velocity_map(q, LAY) @ (qvel0 + t * qacc)

    h = 1e-5
    dv = (v_ours(h) - v_ours(-h)) / (2 * h)
    S = mj_velocity_map(q0, LAY)
    v0 = S @ qvel0
    a0 = velocity_product_term(v0, True)
    np.testing.assert_allclose(ours_acc_from_mj(qacc, S, a0), dv, atol=1e-8)
    np.testing.assert_allclose(mj_qacc_from_ours(dv, S, a0), qacc, atol=1e-8)
    assert not velocity_product_term(v0, False).any()


def test_bias_maps_back_from_mujocos_qfrc_bias() -> None:
    # Our dynamics τ = M a + b; MuJoCo's τ_mj = M_mj qacc + b_mj with the same motion.
    q = _q()
    S = mj_velocity_map(q, LAY)
    v = RNG.normal(size=LAY.nv)
    a0 = velocity_product_term(v, True)
    A = RNG.normal(size=(LAY.nv, LAY.nv))
    M = A @ A.T + np.eye(LAY.nv)
    b = RNG.normal(size=LAY.nv)
    qacc = RNG.normal(size=LAY.nv)
    a = ours_acc_from_mj(qacc, S, a0)
    tau_mj = mj_force_from_ours(M @ a + b, S)
    b_mj = tau_mj - (S.T @ M @ S) @ qacc
    np.testing.assert_allclose(ours_bias_from_mj(b_mj, S, M, a0), b, atol=1e-10)
