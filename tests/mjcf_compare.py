"""Helpers of the MJCF reader tests: our model of a file next to MuJoCo's compile of it."""

from __future__ import annotations

import numpy as np

import mtr_dyn
from mtr_dyn.io.mjcf import load_mjcf
from mtr_dyn.rotations import matrix_from_quaternion


def mj_model(path):
    import mujoco

    return mujoco.MjModel.from_xml_path(str(path))


def _mj_name(m, kind, i):
    import mujoco

    return mujoco.mj_id2name(m, kind, i)


def body_frame_name(m, i):
    import mujoco

    return _mj_name(m, mujoco.mjtObj.mjOBJ_BODY, i) or f"body{i}"


def joint_name(m, i):
    import mujoco

    return _mj_name(m, mujoco.mjtObj.mjOBJ_JOINT, i) or f"joint{i}"


def quat_wxyz_to_R(q):
    return matrix_from_quaternion(np.array([q[1], q[2], q[3], q[0]]))


def ours_q_from_qpos(robot, m, qpos):
    """Our q from MuJoCo's qpos (by joint name; free base w-first -> w-last)."""
    import mujoco

    q = []
    if robot.floating_base:
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE][0]
        a = m.jnt_qposadr[free]
        q += list(qpos[a:a + 3]) + list(qpos[a + 4:a + 7]) + [qpos[a + 3]]
    names = [joint_name(m, j) for j in range(m.njnt)]
    for joint in robot.joints:
        j = names.index(joint.name)
        a = m.jnt_qposadr[j]
        if joint.kind == "ball":
            q += [qpos[a + 1], qpos[a + 2], qpos[a + 3], qpos[a]]
        else:
            q.append(qpos[a])
    return np.array(q)


def velocity_map(robot, m, d):
    """``S`` with ``v_ours = S qvel`` (free base linear velocity to the base frame)."""
    import mujoco

    S = np.zeros((robot.nv, m.nv))
    row = 0
    if robot.floating_base:
        free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE][0]
        a = m.jnt_dofadr[free]
        root = m.jnt_bodyid[free]
        R = d.xmat[root].reshape(3, 3)
        S[0:3, a:a + 3] = R.T
        S[3:6, a + 3:a + 6] = np.eye(3)
        row = 6
    names = [joint_name(m, j) for j in range(m.njnt)]
    for joint in robot.joints:
        j = names.index(joint.name)
        n = 3 if joint.kind == "ball" else 1
        a = m.jnt_dofadr[j]
        S[row:row + n, a:a + n] = np.eye(n)
        row += n
    return S


def compare(path, rng, samples=3):
    """Largest differences between our model of ``path`` and MuJoCo's: a dict of
    name -> error (frames at random qpos, mass matrix, total mass)."""
    import mujoco

    robot = load_mjcf(path)
    m = mj_model(path)
    d = mujoco.MjData(m)
    errs = {"frame": 0.0, "M": 0.0, "mass": 0.0}
    kept = [i for i in range(m.nbody) if body_frame_name(m, i) in robot.link_names]
    errs["mass"] = abs(robot.mass - float(np.sum(m.body_mass[kept])))
    for k in range(samples):
        qpos = m.qpos0.copy()
        if k:
            mujoco.mj_resetData(m, d)
            qpos = qpos + rng.normal(size=m.nq)
            for j in range(m.njnt):
                t, a = int(m.jnt_type[j]), int(m.jnt_qposadr[j])
                s = {int(mujoco.mjtJoint.mjJNT_FREE): a + 3, int(mujoco.mjtJoint.mjJNT_BALL): a}
                if t in s:
                    qpos[s[t]:s[t] + 4] /= np.linalg.norm(qpos[s[t]:s[t] + 4])
        d.qpos[:] = qpos
        mujoco.mj_forward(m, d)
        q = ours_q_from_qpos(robot, m, qpos)
        for i in range(1, m.nbody):
            name = body_frame_name(m, i)
            if name not in robot.link_names:
                continue
            T = mtr_dyn.link_pose(robot, q, name)
            e = max(np.max(np.abs(T[:3, 3] - d.xpos[i])),
                    np.max(np.abs(T[:3, :3] - d.xmat[i].reshape(3, 3))))
            errs["frame"] = max(errs["frame"], e)
        M_mj = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M_mj)
        S = velocity_map(robot, m, d)
        M_ours = mtr_dyn.mass_matrix(robot, q)
        M_from_mj = S @ M_mj @ S.T
        scale = max(1.0, float(np.max(np.abs(M_from_mj))))
        errs["M"] = max(errs["M"], float(np.max(np.abs(M_ours - M_from_mj))) / scale)
    return errs
