"""The kernels' shared helpers (mtr_dyn.compiled.kernels.common) against mtr_dyn.model.rotations.

* The joint-pose step: a revolute joint turns its child by the rotation about its axis
  by q (Rodrigues, :func:`matrix_from_axis_angle`) after the placement, ``Rc = Rp P_R
  Rot(a, q)`` with the offset ``P_p``; a prismatic joint keeps ``Rc = Rp P_R`` and shifts
  the offset by ``q P_R a``.
* Forward kinematics is those steps composed from the root, as 4 x 4 transforms built
  here; world inertias are ``R I Rᵀ``; the base rotation is the quaternion's matrix.

Inputs are called as the kernels call them: the views of ``packed(robot)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, random_tree, states
from helpers.tolerances import EPS, rel_err

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import common  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.model.rotations import (  # noqa: E402
    matrix_from_axis_angle,
    matrix_from_quaternion,
    matrix_from_rpy,
)

#: One pose step: two 3 x 3 products of O(1) entries (|sin|, |1 − cos| ≤ 2): a few eps;
#: 16 eps norm-wise leaves a margin.
STEP_RTOL = 16 * EPS


#: Composed poses: each joint adds a step's error to its parent's, so the error grows
#: with the depth (≤ the number of bodies); 16 eps per body. Lengths are relative to
#: 1 m plus the farthest point (distances ≤ a few m here).
def chain_rtol(n_bodies: int) -> float:
    return 16 * EPS * n_bodies


def _rotation(rng: np.random.Generator) -> np.ndarray:
    return matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))


@pytest.mark.parametrize("seed", range(4))
def test_joint_pose_is_the_rotation_about_the_axis_after_the_placement(seed: int) -> None:
    robot = random_tree(seed, prismatic=0.5)
    pk = packed(robot)
    rng = np.random.default_rng(seed)
    kinds = set()
    for j, joint in enumerate(robot.joints):
        qj = float(rng.uniform(-np.pi, np.pi))
        Rp = _rotation(rng)
        Rc = np.empty((3, 3))
        rev = bool(pk.jrev[j])
        t = np.array(common.joint_pose(qj, rev, pk.jC[j], pk.jp[j], pk.jPa[j], Rp, Rc))
        PR, Pp, axis = joint.placement[:3, :3], joint.placement[:3, 3], joint.axis
        if joint.is_revolute:
            expected_R, expected_t = Rp @ PR @ matrix_from_axis_angle(axis, qj), Pp
        else:
            expected_R, expected_t = Rp @ PR, Pp + qj * (PR @ axis)
        kinds.add(joint.kind)
        assert rel_err(Rc, expected_R) <= STEP_RTOL, joint.kind
        assert rel_err(t, expected_t, 1.0) <= STEP_RTOL, joint.kind
        # A rotation: orthonormal, det 1.
        assert rel_err(Rc @ Rc.T, np.eye(3)) <= STEP_RTOL
    assert kinds == {"revolute", "prismatic"}  # both branches of the step ran


def test_joint_pose_at_zero_is_the_placement_and_a_full_turn_returns() -> None:
    robot = random_tree(1, prismatic=0.0)
    pk = packed(robot)
    Rc = np.empty((3, 3))
    for j, joint in enumerate(robot.joints):
        t = common.joint_pose(0.0, True, pk.jC[j], pk.jp[j], pk.jPa[j], np.eye(3), Rc)
        assert np.array_equal(Rc, joint.placement[:3, :3])  # sin 0 = 1 − cos 0 = 0 exactly
        assert np.array_equal(np.array(t), joint.placement[:3, 3])
        common.joint_pose(2 * np.pi, True, pk.jC[j], pk.jp[j], pk.jPa[j], np.eye(3), Rc)
        assert rel_err(Rc, joint.placement[:3, :3]) <= STEP_RTOL


def _transforms(robot, q):  # noqa: ANN001, ANN202
    """World 4 x 4 pose of every body, composed here: T_c = T_p P M(q_j)."""
    T = [np.eye(4)]
    if robot.floating_base:
        T[0][:3, :3] = matrix_from_quaternion(q[3:7])
        T[0][:3, 3] = q[0:3]
    qoff = robot.base_nq
    for j, joint in enumerate(robot.joints):
        M = np.eye(4)
        if joint.is_revolute:
            M[:3, :3] = matrix_from_axis_angle(joint.axis, q[qoff + j])
        else:
            M[:3, 3] = q[qoff + j] * joint.axis
        T.append(T[joint.parent] @ joint.placement @ M)
    return T


@pytest.mark.parametrize("name", CASES)
def test_forward_composes_the_joint_poses(name: str) -> None:
    robot = case(name)
    pk = packed(robot)
    q = states(robot, 1, 11)[0][0]
    nb, nv = len(robot.bodies), robot.nv
    R, p, com = np.empty((nb, 3, 3)), np.empty((nb, 3)), np.empty((nb, 3))
    z, o = np.empty((nv, 3)), np.empty((nv, 3))
    common.forward(q, pk.floating, pk.jpar, pk.jrev, pk.jC, pk.jp, pk.jPa, pk.jaxis, pk.com,
                   R, p, com, z, o)  # fmt: skip
    T = _transforms(robot, q)
    scale = 1.0 + max(float(np.linalg.norm(t[:3, 3])) for t in T)
    tol = chain_rtol(nb)
    off = robot.base_nv
    for b, body in enumerate(robot.bodies):
        assert rel_err(R[b], T[b][:3, :3]) <= tol
        assert rel_err(p[b], T[b][:3, 3], scale) <= tol
        assert rel_err(com[b], T[b][:3, :3] @ body.com + T[b][:3, 3], scale) <= tol
    for j, joint in enumerate(robot.joints):
        Tc = T[joint.child]
        zj = Tc[:3, :3] @ joint.axis
        # A revolute axis passes through the child origin; a prismatic one's origin is
        # taken back to q = 0 (p_c − z q).
        oj = Tc[:3, 3] if joint.is_revolute else Tc[:3, 3] - zj * q[robot.base_nq + j]
        assert rel_err(z[off + j], zj) <= tol
        assert rel_err(o[off + j], oj, scale) <= tol
    if robot.floating_base:  # base columns: R e_a through the base origin
        for a in range(3):
            assert rel_err(z[a], T[0][:3, a]) <= tol
            assert rel_err(z[a + 3], T[0][:3, a]) <= tol
            assert rel_err(o[a], q[0:3], scale) <= tol


def test_base_rotation_is_the_quaternion_matrix() -> None:
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = rng.normal(size=4)
        q = np.concatenate([rng.normal(size=3), x / np.linalg.norm(x)])
        R = np.empty((1, 3, 3))
        common.base_rotation(q, R)
        assert rel_err(R[0], matrix_from_quaternion(q[3:7])) <= STEP_RTOL


def test_world_inertia_is_R_I_Rt() -> None:
    robot = random_tree(2)
    pk = packed(robot)
    rng = np.random.default_rng(2)
    R = np.stack([_rotation(rng) for _ in robot.bodies])
    out = np.empty((3, 3))
    for b, body in enumerate(robot.bodies):
        common.world_inertia(R, b, pk.inertia, out)
        expected = R[b] @ body.inertia @ R[b].T
        assert rel_err(out, expected) <= STEP_RTOL
        assert np.array_equal(out, out.T) or rel_err(out, out.T) <= STEP_RTOL
