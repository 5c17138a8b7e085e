"""Where MuJoCo and Pinocchio read the same MJCF file differently, body by body.

MuJoCo's compiler is the reference for what an MJCF file means. Pinocchio's parser
(pin 4.1.0) computes its own inertias from the geoms, reads its own gravity and keeps
its own set of bodies; each difference is listed here with the body (or option) and both
values, so that a disagreement of M, b or g is a named finding rather than a number.

:func:`pinocchio_with_mujoco_physics` gives Pinocchio MuJoCo's inertias, gravity and
armature; if the two then agree, the listed differences explain the whole disagreement.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.mujoco.adapter import MujocoRobot
from mtr_dyn.engines.pinocchio.adapter import PinocchioRobot

#: Relative change of a mass, com or inertia reported as a difference (float64 parsing
#: and summation of the same numbers agree to ~1e-15; a parser difference is far above).
DIFF_RTOL = 1e-9
#: Distance (m) and angle (rad) above which a joint is said to be placed differently:
#: both engines compose the same float64 poses from the file (~1e-15 m at metre
#: scale); a dropped body pose is the body's ``pos``, millimetres and more.
PLACEMENT_TOL = 1e-9
#: MuJoCo joint types of the 1-dof joints (mjJNT_SLIDE = 2, mjJNT_HINGE = 3).
_SLIDE, _HINGE = 2, 3


@dataclass(frozen=True)
class ModelDifference:
    """One thing the two engines read differently.

    Attributes:
        kind: ``"gravity"``, ``"mass"``, ``"com"``, ``"inertia"``, ``"armature"`` or
            ``"missing body"`` (a MuJoCo body with no Pinocchio frame).
        where: the bodies (joined by ``+`` when Pinocchio merges them into one joint),
            joint or ``"<option>"``.
        mujoco, pinocchio: both values (kg, m, kg m², m/s²).
    """

    kind: str
    where: str
    mujoco: np.ndarray | float | str
    pinocchio: np.ndarray | float | str
    #: What the joint is ("joint 'j'", for a joint placement) and why the two differ,
    #: where that is known ("" otherwise).
    what: str = ""
    why: str = ""

    def describe(self) -> str:
        """One line: what, where, both values, and why where known."""
        def fmt(x) -> str:
            return x if isinstance(x, str) else np.array2string(np.asarray(x), precision=6)

        of = f"{self.what} of body {self.where!r}" if self.what else self.where
        return (f"{self.kind} of {of}: MuJoCo {fmt(self.mujoco)}, "
                f"Pinocchio {fmt(self.pinocchio)}" + (f" ({self.why})" if self.why else ""))


def mujoco_gravity(m: MujocoRobot) -> np.ndarray:
    """The gravity MuJoCo applies: ``<option gravity>``, zero if ``<flag gravity="disable">``."""
    mujoco = require("mujoco")
    if int(m.model.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_GRAVITY):
        return np.zeros(3)
    return np.array(m.model.opt.gravity)


def _mujoco_inertia(pin, model, b: int):
    """MuJoCo body ``b``'s spatial inertia in its body frame, as a ``pin.Inertia``."""
    w, x, y, z = model.body_iquat[b]
    R = pin.Quaternion(w, x, y, z).toRotationMatrix()
    I_com = R @ np.diag(model.body_inertia[b]) @ R.T
    return pin.Inertia(float(model.body_mass[b]), np.array(model.body_ipos[b]), I_com)


def pinocchio_frame_of_body(m: MujocoRobot, p: PinocchioRobot, b: int) -> int | None:
    """Pinocchio BODY frame id of MuJoCo body ``b``: by name, or for an unnamed body (which
    Pinocchio names ``<parent>Bis``) the first BODY frame of the joint that moves it."""
    pin = require("pinocchio")
    name = m.model.body(b).name
    if name and p.model.existFrame(name, pin.FrameType.BODY):
        return int(p.model.getFrameId(name, pin.FrameType.BODY))
    if name or m.model.body_jntnum[b] == 0:
        return None
    first = m.model.joint(int(m.model.body_jntadr[b])).name
    jname = first if m.model.body_jntnum[b] == 1 else f"Composite_{first}"
    if not p.model.existJointName(jname):
        return None
    jid = p.model.getJointId(jname)
    return next((i for i, f in enumerate(p.model.frames)
                 if f.parentJoint == jid and f.type == pin.FrameType.BODY), None)


def mujoco_inertias_per_joint(m: MujocoRobot, p: PinocchioRobot) -> tuple[dict, list[str]]:
    """MuJoCo's body inertias summed per Pinocchio joint, in that joint's frame.

    Returns ``({jid: (inertia, [body names])}, [MuJoCo bodies without a Pinocchio frame])``.
    A body is placed by its Pinocchio BODY frame (same name), so the sum is what Pinocchio
    would hold had it read MuJoCo's inertias.
    """
    pin = require("pinocchio")
    per_joint: dict[int, tuple] = {}
    missing = []
    for b in range(1, m.model.nbody):
        fid = pinocchio_frame_of_body(m, p, b)
        if fid is None:
            missing.append(m.model.body(b).name or f"<body {b}>")
            continue
        f = p.model.frames[fid]
        name = f.name
        Y = f.placement.act(_mujoco_inertia(pin, m.model, b))
        Y0, names = per_joint.get(f.parentJoint, (pin.Inertia.Zero(), []))
        per_joint[f.parentJoint] = (Y0 + Y, [*names, name])
    return per_joint, missing


def _differs(a, b, scale: float = 0.0) -> bool:
    """``max |a − b| > DIFF_RTOL · max(|a|, |b|, scale)``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size == 0:
        return False
    ref = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))), scale, 1e-300)
    return bool(np.max(np.abs(a - b)) > DIFF_RTOL * ref)


def _gyration_radius(Y) -> float:
    """``sqrt(tr I / m)`` (m): the length a com offset is judged against."""
    return float(np.sqrt(max(np.trace(Y.inertia), 0.0) / Y.mass)) if Y.mass > 0 else 0.0


def model_differences(m: MujocoRobot, p: PinocchioRobot) -> list[ModelDifference]:
    """Every gravity, body inertia, armature and body-set difference of the two models."""
    out = []
    g_mj, g_pin = mujoco_gravity(m), np.array(p.model.gravity.linear)
    if _differs(g_pin, g_mj):
        out.append(ModelDifference("gravity", "<option>", g_mj, g_pin))
    per_joint, missing = mujoco_inertias_per_joint(m, p)
    out += [ModelDifference("missing body", name, "present", "absent") for name in missing]
    for jid, (Y, names) in sorted(per_joint.items()):
        if jid == 0:
            continue  # bodies welded to the world move nothing
        Yp, where = p.model.inertias[jid], "+".join(names)
        length = max(_gyration_radius(Y), _gyration_radius(Yp))
        for kind, a, b, scale in (("mass", Y.mass, Yp.mass, 0.0),
                                  ("com", Y.lever, Yp.lever, length),
                                  ("inertia", Y.inertia, Yp.inertia, 0.0)):
            if _differs(b, a, scale):
                out.append(ModelDifference(kind, where, np.array(a), np.array(b)))
    arm_mj, arm_pin = _armature_by_joint(m), _armature_by_joint(p)
    for name in p.joint_names:
        if name in arm_mj and _differs(arm_pin[name], arm_mj[name]):
            out.append(ModelDifference("armature", name, arm_mj[name], arm_pin[name]))
    return out + placement_differences(m, p)


def _vec(x) -> str:
    return np.array2string(np.asarray(x, float), precision=4, suppress_small=True)


def _axis_lines(p: PinocchioRobot, q_ours: np.ndarray) -> dict[str, tuple[np.ndarray, ...]]:
    """Per 1-dof Pinocchio joint: (a point of its axis line (m), its unit axis), in the
    world at ``q_ours``; from the joint's column of the world-frame Jacobian, the motion
    (v, ω) seen at the world origin: a rotation about a line through p gives ω = a and
    v = p × a, so the line's foot point is a × v; a translation gives v = a."""
    pin = require("pinocchio")
    model = p.model
    data = model.createData()
    pin.computeJointJacobians(model, data, p._q(q_ours))
    J = np.asarray(data.J).reshape(6, model.nv)  # a 1-dof model's comes back 1-d
    out = {}
    for jid in range(1, model.njoints):
        joint = model.joints[jid]
        if joint.nv != 1:
            continue
        v, w = J[:3, joint.idx_v], J[3:, joint.idx_v]
        if np.linalg.norm(w) > 0:
            a = w / np.linalg.norm(w)
            out[model.names[jid]] = (np.cross(a, v) / np.linalg.norm(w), a, "hinge")
        else:
            out[model.names[jid]] = (np.array(data.oMi[jid].translation), v / np.linalg.norm(v),
                                     "slide")
    return out


def _root_pose_why(m: MujocoRobot, b: int, p_pin, a_pin) -> str:
    """Whether Pinocchio's axis is MuJoCo's with the pose of a jointless root body (a
    child of the world without joints and with its own pos/quat) left out."""
    model = m.model
    root = b
    while int(model.body_parentid[root]) != 0:
        root = int(model.body_parentid[root])
    if int(model.body_jntnum[root]) != 0:
        return ""
    R = np.array(m.data.xmat[root]).reshape(3, 3)
    t = np.array(m.data.xpos[root])
    if np.linalg.norm(t) < PLACEMENT_TOL and np.allclose(R, np.eye(3), atol=PLACEMENT_TOL):
        return ""
    j = int(model.body_jntadr[b])
    anchor, axis = R.T @ (m.data.xanchor[j] - t), R.T @ m.data.xaxis[j]
    d = anchor - p_pin
    if (np.linalg.norm(d - (d @ a_pin) * a_pin) < 1e3 * PLACEMENT_TOL
            and np.linalg.norm(axis - a_pin) < 1e3 * PLACEMENT_TOL):
        name = model.body(root).name or f"<body {root}>"
        return (f"Pinocchio's MJCF parser dropped the pos/quat of the jointless root body "
                f"{name!r}: its joints are placed as if that body were at the world origin")
    return ""


def placement_differences(m: MujocoRobot, p: PinocchioRobot) -> list[ModelDifference]:
    """Every 1-dof joint's axis line in the world at q = 0 (ours: angles 0, a free base
    at the origin), MuJoCo's ``xanchor``/``xaxis`` against Pinocchio's (the joint of the
    same name; a body with several joints is one composite joint there, not compared)."""
    q0 = np.zeros(p.nq)
    if p.floating_base:
        q0[6] = 1.0  # (qx, qy, qz, qw) = identity; a forest's balls are not compared
    if any(nq == 4 for nq in p.layout.joint_nq):
        return []
    lines = _axis_lines(p, q0)
    q_mj = np.zeros(m.nq)
    if m.floating_base:
        q_mj[6] = 1.0
    m._forward(q_mj)
    model, data = m.model, m.data
    out = []
    for j in range(model.njnt):
        kind, name = int(model.jnt_type[j]), model.joint(j).name
        if kind not in (_SLIDE, _HINGE) or name not in lines:
            continue
        b = int(model.jnt_bodyid[j])
        p_pin, a_pin, _ = lines[name]
        anchor, axis = np.array(data.xanchor[j]), np.array(data.xaxis[j])
        d = p_pin - anchor
        dist = float(np.linalg.norm(d - (d @ axis) * axis)) if kind == _HINGE else 0.0
        angle = float(np.arctan2(np.linalg.norm(np.cross(axis, a_pin)), float(axis @ a_pin)))
        if dist > PLACEMENT_TOL or angle > PLACEMENT_TOL:
            body = model.body(b).name or f"<body {b}>"
            out.append(ModelDifference(
                "joint placement", body, f"anchor {_vec(anchor)} m, axis {_vec(axis)}",
                f"axis through {_vec(p_pin)} m, axis {_vec(a_pin)}; axis line {dist:.3g} m "
                f"from MuJoCo's, axes {angle:.3g} rad apart",
                what=f"joint {name!r}", why=_root_pose_why(m, b, p_pin, a_pin)))
    return out


def _armature_by_joint(e) -> dict[str, np.ndarray]:
    """Armature per joint of ``e.joint_names`` (kg m² or kg; 3 entries for a ball)."""
    arm = np.array(e.model.dof_armature if hasattr(e.model, "dof_armature")
                   else e.model.armature)[e.layout.v_index]
    out, k = {}, (6 if e.floating_base else 0)
    for name, nv in zip(e.joint_names, e.layout.joint_nv, strict=True):
        out[name], k = arm[k:k + nv], k + nv
    return out


def pinocchio_with_mujoco_physics(
    m: MujocoRobot, p: PinocchioRobot, *, allow_missing: bool = False
) -> PinocchioRobot:
    """A copy of ``p`` whose inertias, gravity and armature are MuJoCo's (same kinematics).

    ``m`` must be in ``p``'s joint order for the joints ``p`` has. MuJoCo bodies without a
    Pinocchio frame are refused unless ``allow_missing`` (then left out: valid when they
    sit in other subtrees of the world, which do not couple with ``p``'s joints).
    """
    pin = require("pinocchio")
    model = p.model.copy()
    per_joint, missing = mujoco_inertias_per_joint(m, p)
    if missing and not allow_missing:
        raise ValueError(f"bodies {missing} have no Pinocchio frame")
    for jid in range(1, model.njoints):
        model.inertias[jid] = per_joint.get(jid, (pin.Inertia.Zero(), []))[0]
    model.gravity = pin.Motion(mujoco_gravity(m), np.zeros(3))
    arm = np.array(model.armature)
    arm[p.layout.v_index] = np.array(m.model.dof_armature)[m.layout.v_index[:p.nv]]
    model.armature = arm
    return replace(p, model=model, data=model.createData())


__all__ = ["DIFF_RTOL", "ModelDifference", "model_differences", "mujoco_gravity",
           "mujoco_inertias_per_joint", "pinocchio_with_mujoco_physics"]
