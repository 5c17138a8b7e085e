"""Convention maps between mtr_dyn, Pinocchio and MuJoCo, and the engines cross-checked.

Each map has a test that passes when it is applied right and fails when applied the
wrong way round (the reversed map gives a Pinocchio~MuJoCo disagreement of at least
``REVERSED_MIN``). Versions measured: pin 4.1.0, mujoco 4.0.1, example-robot-data 5.0.0.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers.adapter_calls import QUANTITIES
from helpers.adapter_calls import rel as _rel

from mtr_dyn.engines import EngineRefused
from mtr_dyn.engines import conventions as cv

pytestmark = pytest.mark.engines

#: Two float64 engines on the same model agree to ~1e-15; 1e-10 leaves room for
#: conditioning (aba solves with M) while any modelling difference shows far above it.
CROSS_RTOL = 1e-10
#: A convention applied the wrong way round must disagree by at least this (relative).
REVERSED_MIN = 1e-3

#: (robot, what it exercises, a link for Jacobians)
ROBOTS = {
    "ur5": "wrist_3_link",  # fixed base, root link named `world`
    "solo12": "FL_FOOT",  # free flyer
    "double_pendulum_continuous": "link2",  # continuous joints
    "talos_arm": "arm_left_7_link",  # armature from the SRDF
    "a1": "FL_foot",  # joint order differs between the engines
    "panda": "panda_hand",  # mimic finger joint
}


def _record(name):
    from mtr_dyn.io.registry import robot_record

    return robot_record(name)


@functools.cache
def _engines(name: str):
    """(pinocchio robot, mujoco robot) for a robot, MuJoCo in Pinocchio's joint order."""
    from mtr_dyn.engines.mujoco.adapter import load_mujoco
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    r = _record(name)
    p = load_pinocchio(r.urdf_path, floating_base=r.free_flyer, srdf_path=r.srdf_path)
    m = load_mujoco(r.urdf_path, floating_base=r.free_flyer, srdf_path=r.srdf_path,
                    joint_names=p.joint_names)
    return p, m


def _state(n_q: int, n_v: int, floating: bool, seed: int):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.5, 1.5, n_q)
    if floating:
        q[3:7] = rng.normal(size=4)
        q[3:7] /= np.linalg.norm(q[3:7])
    return q, rng.normal(size=n_v), rng.normal(size=n_v), rng.normal(size=n_v)






# --------------------------------------------------------------------------------------
# Cross-check through the adapters
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("quantity", sorted(QUANTITIES))
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_pinocchio_and_mujoco_agree(name, quantity):
    p, m = _engines(name)
    f = QUANTITIES[quantity]
    for seed in range(3):
        q, v, a, tau = _state(p.nq, p.nv, p.floating_base, seed)
        ref = f(p, q, v, a, tau, ROBOTS[name])
        assert np.linalg.norm(ref) > 0, "a zero reference would test nothing"
        assert _rel(f(m, q, v, a, tau, ROBOTS[name]), ref) < CROSS_RTOL


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_identities_within_each_engine(name):
    """rnea = M a + b, aba inverts rnea, KE = ½ vᵀ M v, coriolis = b − g: no reference."""
    for e in _engines(name):
        q, v, a, _ = _state(e.nq, e.nv, e.floating_base, 7)
        M, b = e.mass_matrix(q), e.bias_forces(q, v)
        np.testing.assert_allclose(M, M.T, rtol=0, atol=1e-12 * np.abs(M).max())
        assert _rel(e.inverse_dynamics(q, v, a), M @ a + b) < CROSS_RTOL
        assert _rel(e.forward_dynamics(q, v, M @ a + b), a) < CROSS_RTOL
        assert _rel(e.kinetic_energy(q, v), 0.5 * v @ M @ v) < CROSS_RTOL
        assert _rel(e.coriolis(q, v) + e.gravity(q), b) < CROSS_RTOL


# --------------------------------------------------------------------------------------
# Each convention: right way passes, wrong way round disagrees
# --------------------------------------------------------------------------------------
def test_joint_order_is_mapped_by_name():
    """a1: Pinocchio sorts siblings by name, MuJoCo keeps URDF order; positions differ."""
    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    p, m = _engines("a1")
    r = _record("a1")
    m_own = load_mujoco(r.urdf_path, floating_base=True, srdf_path=r.srdf_path)
    assert m_own.joint_names != p.joint_names
    assert sorted(m_own.joint_names) == sorted(p.joint_names)
    q, *_ = _state(p.nq, p.nv, True, 0)
    assert _rel(m.mass_matrix(q), p.mass_matrix(q)) < CROSS_RTOL
    # Wrong: MuJoCo's positions read as if they were Pinocchio's order.
    assert _rel(m_own.mass_matrix(q), p.mass_matrix(q)) > REVERSED_MIN


def test_index_by_name_reports_missing_joint():
    assert list(cv.index_by_name(["b", "a"], ["a", "b", "c"])) == [1, 0]
    with pytest.raises(cv.ConventionError, match="'z'"):
        cv.index_by_name(["z"], ["a"])


def test_continuous_joint_cos_sin():
    """Pinocchio stores (cos θ, sin θ) for continuous joints; swapping them is wrong."""
    p, m = _engines("double_pendulum_continuous")
    assert all(p.layout.continuous) and p.model.nq == 2 * p.nv
    theta = np.array([0.3, -2.0, 3.1])
    for t in theta:
        assert cv.angle_from_cos_sin(cv.cos_sin_from_angle(t)) == pytest.approx(t, abs=1e-15)
    q, v, *_ = _state(p.nq, p.nv, False, 0)
    import pinocchio as pin

    def pin_bias(q_pin):
        return np.array(pin.nonLinearEffects(p.model, p.data, q_pin, v))

    right = cv.pin_q_from_ours(q, p.layout)
    wrong = right.copy()
    wrong[0::2], wrong[1::2] = right[1::2], right[0::2]  # (sin, cos): angle π/2 − θ
    b_mj = m.bias_forces(q, v)
    assert _rel(b_mj, pin_bias(right)) < CROSS_RTOL
    assert _rel(b_mj, pin_bias(wrong)) > REVERSED_MIN


def test_free_flyer_quaternion_order():
    """Ours/Pinocchio (x, y, z, w), MuJoCo (w, x, y, z); handing xyzw to MuJoCo is wrong."""
    import mujoco

    p, m = _engines("solo12")
    q, *_ = _state(p.nq, p.nv, True, 3)
    quat = q[3:7]
    assert np.allclose(cv.quat_xyzw_from_wxyz(cv.quat_wxyz_from_xyzw(quat)), quat)
    R = cv.matrix_from_quat_xyzw(quat)
    assert np.allclose(cv.quat_xyzw_from_matrix(R) * np.sign(quat[3]), quat, atol=1e-14)
    g_pin = p.gravity(q)

    def mj_gravity(qpos):
        mujoco.mj_resetData(m.model, m.data)
        m.data.qpos[:] = qpos
        mujoco.mj_forward(m.model, m.data)
        return cv.ours_force_from_mj(np.array(m.data.qfrc_bias), cv.mj_velocity_map(q, m.layout))

    right = cv.mj_qpos_from_ours(q, m.layout)
    wrong = right.copy()
    wrong[3:7] = quat  # xyzw unreordered
    assert _rel(mj_gravity(right), g_pin) < CROSS_RTOL
    assert _rel(mj_gravity(wrong), g_pin) > REVERSED_MIN
    np.testing.assert_allclose(cv.ours_q_from_mj_qpos(right, m.layout), q, rtol=0, atol=1e-15)


def _mj_raw(m, q, v_ours):
    """MuJoCo's own M, qfrc_bias and body Jacobian at our (q, v) mapped with the right S."""
    import mujoco

    S = cv.mj_velocity_map(q, m.layout)
    mujoco.mj_resetData(m.model, m.data)
    m.data.qpos[:] = cv.mj_qpos_from_ours(q, m.layout)
    m.data.qvel[:] = cv.mj_qvel_from_ours(v_ours, S)
    mujoco.mj_forward(m.model, m.data)
    M = np.zeros((m.model.nv, m.model.nv))
    mujoco.mj_fullM(m.model, m.data, M)
    jacp, jacr = np.zeros((3, m.model.nv)), np.zeros((3, m.model.nv))
    mujoco.mj_jacBody(m.model, m.data, jacp, jacr, m.body_id(ROBOTS["solo12"]))
    return S, M, np.array(m.data.qfrc_bias), np.vstack([jacp, jacr])


def test_free_flyer_velocity_map():
    """v_ours = S qvel, S = blkdiag(Rᵀ, I, P); using R instead of Rᵀ breaks M and J."""
    p, m = _engines("solo12")
    q, v, *_ = _state(p.nq, p.nv, True, 4)
    S, M_mj, _, J_mj = _mj_raw(m, q, v)
    R = cv.matrix_from_quat_xyzw(q[3:7])
    np.testing.assert_allclose(S @ S.T, np.eye(p.nv), rtol=0, atol=1e-14)
    S_wrong = S.copy()
    S_wrong[0:3, 0:3] = R  # world linear velocity read as if it were R ṗ
    M_pin, J_pin = p.mass_matrix(q), p.jacobian(q, ROBOTS["solo12"])
    assert _rel(cv.ours_matrix_from_mj(M_mj, S), M_pin) < CROSS_RTOL
    assert _rel(cv.ours_matrix_from_mj(M_mj, S_wrong), M_pin) > REVERSED_MIN
    assert _rel(cv.ours_jacobian_from_mj(J_mj, S), J_pin) < CROSS_RTOL
    assert _rel(cv.ours_jacobian_from_mj(J_mj, S_wrong), J_pin) > REVERSED_MIN
    # Wrong: no base rotation at all (MuJoCo qvel taken as our v).
    S_none = S.copy()
    S_none[0:3, 0:3] = np.eye(3)
    assert _rel(cv.ours_matrix_from_mj(M_mj, S_none), M_pin) > REVERSED_MIN


def test_bias_needs_velocity_product_term():
    """b_ours = S b_mj − M a0 with a0 = [v_lin × ω, 0…]; dropping or negating a0 is wrong."""
    p, m = _engines("solo12")
    q, v, *_ = _state(p.nq, p.nv, True, 5)
    S, M_mj, b_mj, _ = _mj_raw(m, q, v)
    M = cv.ours_matrix_from_mj(M_mj, S)
    a0 = cv.velocity_product_term(v, True)
    np.testing.assert_array_equal(a0[3:], 0.0)
    b_pin = p.bias_forces(q, v)
    assert _rel(cv.ours_bias_from_mj(b_mj, S, M, a0), b_pin) < CROSS_RTOL
    assert _rel(cv.ours_bias_from_mj(b_mj, S, M, 0 * a0), b_pin) > REVERSED_MIN
    assert _rel(cv.ours_bias_from_mj(b_mj, S, M, -a0), b_pin) > REVERSED_MIN
    # Equivalent statement of the conventions note: b_mj = Sᵀ rnea_ours(q, v, a0).
    assert _rel(S.T @ p.inverse_dynamics(q, v, a0), b_mj) < CROSS_RTOL


def test_root_joint_placement():
    """Built from the URDF directly the root placement is the identity; a rotated one must
    be undone in q, and ignoring it is wrong."""
    import pinocchio as pin

    p, _ = _engines("solo12")
    assert p.model.jointPlacements[1].isIdentity()
    q, *_ = _state(p.nq, p.nv, True, 6)
    g_ref = p.gravity(q)
    model = p.model.copy()
    placement = pin.SE3(pin.rpy.rpyToMatrix(0.4, -0.3, 1.1), np.array([0.1, -0.2, 0.3]))
    model.jointPlacements[1] = placement
    data = model.createData()
    R0, p0 = np.array(placement.rotation), np.array(placement.translation)
    right = cv.pin_q_from_ours(q, p.layout, R0, p0)
    wrong = cv.pin_q_from_ours(q, p.layout)

    def grav(q_pin):
        return cv.ours_from_pin_vector(pin.computeGeneralizedGravity(model, data, q_pin),
                                       p.layout)

    assert _rel(grav(right), g_ref) < CROSS_RTOL
    assert _rel(grav(wrong), g_ref) > REVERSED_MIN


def test_armature_from_srdf():
    """armature = rotorInertia · gearRatio² (Talos: 1e-5 · 100² = 0.1); both engines add it
    to M's diagonal; leaving it out of MuJoCo disagrees."""
    import pinocchio as pin

    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    r = _record("talos_arm")
    p, m = _engines("talos_arm")
    ref = pin.buildModelFromUrdf(str(r.urdf_path))
    pin.loadRotorParameters(ref, str(r.srdf_path), False)
    arm_pin = np.multiply(ref.rotorInertia, np.square(ref.rotorGearRatio))
    np.testing.assert_allclose(p.model.armature, arm_pin, rtol=1e-15, atol=0)
    assert cv.armature_from_rotor(1e-5, 100.0) == pytest.approx(0.1, rel=1e-15)
    assert p.armature.max() > 0
    q, *_ = _state(p.nq, p.nv, False, 0)
    bare = load_mujoco(r.urdf_path, floating_base=False, joint_names=p.joint_names)
    assert _rel(m.mass_matrix(q), p.mass_matrix(q)) < CROSS_RTOL
    assert _rel(bare.mass_matrix(q), p.mass_matrix(q)) > REVERSED_MIN
    np.testing.assert_allclose(m.mass_matrix(q) - bare.mass_matrix(q),
                               np.diag(p.armature), rtol=0, atol=1e-12)


def test_pinocchio_kinetic_energy_includes_armature():
    """Measured (pin 4.1.0): computeKineticEnergy = ½ vᵀ crba v, armature included."""
    p, _ = _engines("talos_arm")
    q, v, *_ = _state(p.nq, p.nv, False, 1)
    ke_rotors = 0.5 * np.sum(p.armature * v**2)
    assert ke_rotors > REVERSED_MIN * p.kinetic_energy(q, v)
    assert _rel(p.kinetic_energy(q, v), 0.5 * v @ p.mass_matrix(q) @ v) < CROSS_RTOL


def test_root_link_named_world_is_mujoco_world_body():
    """ur5's root link is `world`: MuJoCo's body 0, whose Jacobian is zero."""
    p, m = _engines("ur5")
    assert m.body_id("world") == 0
    q, *_ = _state(p.nq, p.nv, False, 0)
    np.testing.assert_array_equal(m.jacobian(q, "world"), 0.0)
    np.testing.assert_allclose(p.jacobian(q, "world"), 0.0, rtol=0, atol=0)


def test_mujoco_refusal_carries_its_message():
    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    r = _record("finger_edu")
    with pytest.raises(EngineRefused, match="positive eigenvalues") as info:
        load_mujoco(r.urdf_path, floating_base=r.free_flyer)
    assert info.value.engine == "mujoco" and "finger_lower_link" in info.value.engine_message


def test_fix_inertias_writes_urdf_values_back():
    """finger_edu: MuJoCo refuses one inertia; with fix_inertias the raw URDF values are
    restored, the change is recorded, and the engines agree again."""
    from mtr_dyn.engines.mujoco.adapter import load_mujoco, principal_inertia
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    r = _record("finger_edu")
    p = load_pinocchio(r.urdf_path, floating_base=r.free_flyer, srdf_path=r.srdf_path)
    m = load_mujoco(r.urdf_path, floating_base=r.free_flyer, srdf_path=r.srdf_path,
                    joint_names=p.joint_names, fix_inertias=True)
    assert "finger_lower_link" in m.importer_changes
    q, v, *_ = _state(p.nq, p.nv, False, 2)
    assert _rel(m.mass_matrix(q), p.mass_matrix(q)) < CROSS_RTOL
    assert _rel(m.bias_forces(q, v), p.bias_forces(q, v)) < CROSS_RTOL
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 3))
    I_body = A @ A.T
    diag, quat = principal_inertia(I_body)
    R = cv.matrix_from_quat_xyzw(cv.quat_xyzw_from_wxyz(quat))
    np.testing.assert_allclose(R @ np.diag(diag) @ R.T, I_body, rtol=0, atol=1e-13)
