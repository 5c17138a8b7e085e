"""Where MuJoCo and Drake read the same MJCF file differently, body by body.

MuJoCo's compiler is the reference for what an MJCF file means. Drake's MuJoCo parser
(drake 1.51.1) computes its own inertias from the geoms, reads its own gravity, keeps
armature only as the rotor inertia of an actuator, and builds a body with several joints
as a chain of its own bodies. Each difference is listed with the body, both values and
the amount, so that a vote that names Drake as the odd engine has a named cause:

* ``mass``, ``com``, ``inertia`` of a moving body (MuJoCo's compiled ``body_mass``,
  ``body_ipos``, ``body_inertia``/``body_iquat`` vs Drake's ``body_inertias()``, both in
  the body frame); ``missing body``: a moving MuJoCo body Drake does not have;
* ``gravity``: MuJoCo's effective gravity (zero under ``<flag gravity="disable"/>``) vs
  the plant's gravity field;
* ``armature`` per joint: MuJoCo's ``dof_armature`` vs the reflected rotor inertia
  (``rotor_inertia · gear_ratio²``) of Drake's actuator on that joint, 0 without one;
* ``joint placement``: the joint's axis line in the world at q = 0 (for a hinge, the
  distance of Drake's anchor from MuJoCo's axis, and the angle between the axes; for a
  slide, the angle); ``body placement``: the body frame's world pose at q = 0.

:func:`drake_with_mujoco_physics` gives Drake MuJoCo's inertias, gravity and armature;
where the two then agree, the listed differences explain the whole disagreement.
"""

from __future__ import annotations

import xml.etree.ElementTree as StdET
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.pinocchio.mjcf_differences import DIFF_RTOL, mujoco_gravity

if TYPE_CHECKING:
    from collections.abc import Sequence
    from pathlib import Path

    from mtr_dyn.engines.drake.adapter import DrakeRobot
    from mtr_dyn.engines.mujoco.adapter import MujocoRobot

#: Distance (m) and angle (rad) above which a joint or body is said to be placed
#: differently: both engines compose the same float64 poses from the file (round-off
#: ~1e-15 m at metre scale); the parser differences found are 1e-3 m and above.
PLACEMENT_TOL = 1e-9


@dataclass(frozen=True)
class DrakeModelDifference:
    """One thing MuJoCo and Drake read differently from an MJCF file.

    Attributes:
        kind: ``"gravity"``, ``"mass"``, ``"com"``, ``"inertia"``, ``"armature"``,
            ``"missing body"``, ``"joint placement"`` or ``"body placement"``.
        where: the body, joint (``joint 'j' of body 'b'``) or ``"<option>"``.
        body: the MuJoCo body it concerns (None for gravity).
        mujoco, drake: both values (kg, m, kg m², m/s², or words).
        amount: the size of the difference (largest absolute difference; for a
            placement: metres, or radians for an axis angle).
        why: the parser behaviour that explains it, where recognised ('' otherwise).
        amount_text: the amount in words where one number does not say it (placements).
    """

    kind: str
    where: str
    body: str | None
    mujoco: Any
    drake: Any
    amount: float
    why: str = ""
    amount_text: str = ""

    def describe(self) -> str:
        """One line: what, where, both values, the amount and the cause."""
        def fmt(x) -> str:
            if isinstance(x, str):
                return x
            return " ".join(np.array2string(np.asarray(x), precision=6).split())

        size = self.amount_text or f"differs by {self.amount:.3g}"
        why = f" ({self.why})" if self.why else ""
        return (f"{self.kind} of {self.where}: MuJoCo {fmt(self.mujoco)}, Drake "
                f"{fmt(self.drake)}, {size}{why}")


def _differs(a, b, scale: float = 0.0) -> bool:
    """``max |a − b| > DIFF_RTOL · max(|a|, |b|, scale)``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ref = max(float(np.max(np.abs(a))), float(np.max(np.abs(b))), scale, 1e-300)
    return bool(np.max(np.abs(a - b)) > DIFF_RTOL * ref)


def _amount(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))))


def _neutral(engine) -> np.ndarray:
    """Our q = 0: joint angles 0, a free base at the origin and ball joints (a forest's
    free bodies among them) with the identity rotation (quaternions ``(qx, qy, qz, qw)
    = (0, 0, 0, 1)``)."""
    q = np.zeros(engine.nq)
    k = cv.FREE_FLYER_NQ if engine.floating_base else 0
    if engine.floating_base:
        q[6] = 1.0
    for nq in engine.layout.joint_nq:
        if nq == cv.BALL_NQ:
            q[k + 3] = 1.0
        k += nq
    return q


def _settotalmass(path: str) -> str | None:
    """``<compiler settotalmass>`` of the file (the top file only), or None."""
    try:
        root = StdET.parse(path).getroot()
    except (OSError, StdET.ParseError):
        return None
    found = [c.get("settotalmass") for c in root.iter("compiler") if c.get("settotalmass")]
    return found[-1] if found else None


def _moving_bodies(model) -> list[int]:
    """MuJoCo bodies that move (not welded to the world)."""
    return [b for b in range(1, model.nbody) if int(model.body_weldid[b]) != 0]


def _mujoco_body(model, b: int) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, com and inertia about the com of MuJoCo body ``b``, in its body frame."""
    w, x, y, z = model.body_iquat[b]
    R = cv.matrix_from_quat_xyzw(np.array([x, y, z, w]))
    I_com = R @ np.diag(model.body_inertia[b]) @ R.T
    return float(model.body_mass[b]), np.array(model.body_ipos[b]), I_com


def drake_body_name(model: Any, b: int) -> str:
    """Drake's name of MuJoCo body ``b``: its name, or ``body<b>`` for an unnamed body
    (what Drake's parser calls it, measured on gymnasium's ant)."""
    return model.body(b).name or f"body{b}"


def inertia_differences(mj: MujocoRobot, dr: DrakeRobot) -> list[DrakeModelDifference]:
    """Mass, com and inertia of every moving MuJoCo body against Drake's body of that name."""
    model = mj.model
    drake = {bi.link_name: bi for bi in dr.body_inertias()}
    total = _settotalmass(mj.urdf_path)
    out = []
    for b in _moving_bodies(model):
        name = drake_body_name(model, b)
        if name not in drake:
            out.append(DrakeModelDifference("missing body", f"body {name!r}", name,
                                            "present", "absent", float(model.body_mass[b])))
            continue
        m, c, I_ = _mujoco_body(model, b)
        bi = drake[name]
        length = float(np.sqrt(max(np.trace(I_), 0.0) / m)) if m > 0 else 0.0
        why = (f"Drake's parser ignores <compiler settotalmass=\"{total}\">, which rescales "
               "MuJoCo's masses and inertias" if total is not None else "")
        for kind, a, d, scale in (("mass", m, bi.mass, 0.0),
                                  ("com", c, bi.com_body, length),
                                  ("inertia", I_, bi.inertia_com_body, 0.0)):
            if _differs(a, d, scale):
                out.append(DrakeModelDifference(kind, f"body {name!r}", name, np.array(a),
                                                np.array(d), _amount(a, d),
                                                why if kind != "com" else ""))
    return out


def gravity_difference(mj: MujocoRobot, dr: DrakeRobot) -> list[DrakeModelDifference]:
    """MuJoCo's effective gravity against the plant's (empty when they agree)."""
    mujoco = require("mujoco")
    g_mj = mujoco_gravity(mj)
    g_d = np.array(dr.plant.gravity_field().gravity_vector())
    if not _differs(g_mj, g_d):
        return []
    disabled = int(mj.model.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_GRAVITY)
    why = ("Drake's parser ignores <option><flag gravity=\"disable\"/>, so its plant keeps "
           "<option gravity>" if disabled else "")
    return [DrakeModelDifference("gravity", "<option>", None, g_mj, g_d,
                                 _amount(g_mj, g_d), why)]


def drake_actuators(plant: Any) -> dict[str, Any]:
    """Per joint: the actuator whose reflected inertia Drake's M holds, the last one on it
    (measured: a second actuator on a joint replaces the first's, it does not add)."""
    out = {}
    for a in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(a)
        out[act.joint().name()] = act
    return out


def drake_armature(dr: DrakeRobot) -> dict[str, float]:
    """Per actuated Drake joint: the reflected rotor inertia ``rotor_inertia · gear²`` its
    M holds (kg m² or kg)."""
    return {name: float(act.default_reflected_inertia())
            for name, act in drake_actuators(dr.plant).items()}


def armature_differences(mj: MujocoRobot, dr: DrakeRobot) -> list[DrakeModelDifference]:
    """MuJoCo's ``dof_armature`` of every 1-dof or ball joint against Drake's reflected
    inertia (a ball joint: its largest dof armature, against 0)."""
    model, arm_d = mj.model, drake_armature(dr)
    set_on = _joints_with_armature_attribute(mj.urdf_path)
    mj_actuators = mujoco_joint_actuators(mj)
    out = []
    for j in range(model.njnt):
        kind = int(model.jnt_type[j])
        if kind not in (*_ONE_DOF, _BALL) or not dr.plant.HasJointNamed(model.joint(j).name):
            continue
        name, body = model.joint(j).name, model.body(int(model.jnt_bodyid[j])).name
        dofs = model.dof_armature[model.jnt_dofadr[j]:model.jnt_dofadr[j] + (
            3 if kind == _BALL else 1)]
        a_mj, a_d = float(np.max(dofs)), arm_d.get(name, 0.0)
        if _differs(a_mj, a_d):
            why = (_BALL_ARMATURE_WHY if kind == _BALL
                   else _armature_why(name, name in arm_d, set_on, mj_actuators.get(name, [])))
            out.append(DrakeModelDifference("armature", f"joint {name!r} of body {body!r}",
                                            body, a_mj, a_d, abs(a_mj - a_d), why))
    return out


def _joints_with_armature_attribute(path: str) -> set[str] | None:
    """Names of the joints whose own element sets ``armature`` (top file), or None."""
    try:
        root = StdET.parse(path).getroot()
    except (OSError, StdET.ParseError):
        return None
    return {j.get("name", "") for j in root.iter("joint") if j.get("armature") is not None}


#: MuJoCo's transmission types that drive one joint (mjTRN_JOINT, mjTRN_JOINTINPARENT).
_JOINT_TRANSMISSIONS = (0, 1)


def mujoco_joint_actuators(mj: MujocoRobot) -> dict[str, list[str]]:
    """Per joint name: MuJoCo's actuators that drive it, each as its element in the file
    (``<general name='a'>``; the tag read from the top file's ``<actuator>``, ``actuator``
    where the file does not say, e.g. an included one), from the compiled model."""
    model = mj.model
    tags: dict[str, str] = {}
    try:
        root = StdET.parse(mj.urdf_path).getroot()
        for block in root.iter("actuator"):
            for el in block:
                if isinstance(el.tag, str) and el.get("name"):
                    tags[el.get("name", "")] = el.tag
    except (OSError, StdET.ParseError):
        pass
    out: dict[str, list[str]] = {}
    for i in range(int(model.nu)):
        if int(model.actuator_trntype[i]) not in _JOINT_TRANSMISSIONS:
            continue
        joint = model.joint(int(model.actuator_trnid[i, 0])).name
        name = model.actuator(i).name
        shown = f"<{tags.get(name, 'actuator')} name={name!r}>" if name else f"actuator #{i}"
        out.setdefault(joint, []).append(shown)
    return out


def _armature_why(
    name: str, actuated: bool, set_on: set[str] | None, mj_actuators: Sequence[str] = ()
) -> str:
    if not actuated and mj_actuators:
        general = any(a.startswith("<general ") for a in mj_actuators)
        return (
            "Drake keeps armature only as the rotor inertia of an actuator, and Drake's model "
            f"has none on this joint: MuJoCo's {', '.join(mj_actuators)} on it "
            + ("was" if len(mj_actuators) == 1 else "were")
            + " ignored by Drake's parser"
            + (" (it does not read <general>)" if general else "")
        )
    if not actuated:
        return ("Drake keeps armature only as the rotor inertia of an actuator, and no "
                "actuator drives this joint, in MuJoCo's model or Drake's")
    if set_on is not None and name not in set_on:
        return ("the joint inherits its armature from a <default> class; Drake's actuator "
                "on it has none (measured: Drake's parser does not pass a default's "
                "armature down through two nested classes)")
    return ""


#: MuJoCo joint types of the 1-dof joints (mjJNT_SLIDE = 2, mjJNT_HINGE = 3).
_SLIDE, _HINGE = 2, 3
#: MuJoCo's ball joint type (mjJNT_BALL = 1).
_BALL = 1
#: Why a ball joint's armature is not in Drake's M (measured, drake 1.51.1).
_BALL_ARMATURE_WHY = ("Drake keeps armature only as the rotor inertia of an actuator, and "
                      "its BallRpyJoint takes none")
_ONE_DOF = (_SLIDE, _HINGE)


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two unit vectors (rad), robust near 0."""
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), float(a @ b)))


def _line_distance(p: np.ndarray, anchor: np.ndarray, axis: np.ndarray) -> float:
    """Distance of point ``p`` from the line through ``anchor`` along unit ``axis`` (m)."""
    d = p - anchor
    return float(np.linalg.norm(d - (d @ axis) * axis))


def _drake_joint_axis(joint, R_WF: np.ndarray) -> np.ndarray:
    axis = joint.revolute_axis() if joint.type_name() == "revolute" else joint.translation_axis()
    return R_WF @ np.asarray(axis, float)


def placement_differences(mj: MujocoRobot, dr: DrakeRobot) -> list[DrakeModelDifference]:
    """Joint axis lines and body frames in the world at q = 0, MuJoCo against Drake."""
    mj._forward(_neutral(mj))
    dr._set(_neutral(dr))
    model, data, plant, ctx = mj.model, mj.data, dr.plant, dr.context
    out = []
    for j in range(model.njnt):
        name = model.joint(j).name
        if int(model.jnt_type[j]) not in _ONE_DOF or not plant.HasJointNamed(name):
            continue
        joint, b = plant.GetJointByName(name), int(model.jnt_bodyid[j])
        X = joint.frame_on_child().CalcPoseInWorld(ctx)
        p_d, a_d = np.array(X.translation()), _drake_joint_axis(joint, X.rotation().matrix())
        p_mj, a_mj = np.array(data.xanchor[j]), np.array(data.xaxis[j])
        dist = _line_distance(p_d, p_mj, a_mj) if model.jnt_type[j] == _HINGE else 0.0
        angle = _angle(a_mj, a_d)
        if dist > PLACEMENT_TOL or angle > PLACEMENT_TOL:
            body = drake_body_name(model, b)
            out.append(DrakeModelDifference(
                "joint placement", f"joint {name!r} of body {body!r}", body,
                f"anchor {_vec(p_mj)} m, axis {_vec(a_mj)}",
                f"anchor {_vec(p_d)} m, axis {_vec(a_d)}", max(dist, angle),
                _placement_why(model, data, j, p_d, a_d),
                f"axis line {dist:.3g} m from MuJoCo's, axes {angle:.3g} rad apart"))
    for b in _moving_bodies(model):
        name = drake_body_name(model, b)
        if not plant.HasBodyNamed(name):
            continue
        X = plant.EvalBodyPoseInWorld(ctx, plant.GetBodyByName(name))
        dp = float(np.linalg.norm(np.array(X.translation()) - data.xpos[b]))
        R_rel = np.array(data.xmat[b]).reshape(3, 3).T @ X.rotation().matrix()
        dth = _rotation_angle(R_rel)
        if dp > PLACEMENT_TOL or dth > PLACEMENT_TOL:
            out.append(DrakeModelDifference(
                "body placement", f"body {name!r}", name, f"origin {_vec(data.xpos[b])} m",
                f"origin {_vec(X.translation())} m, rotated {dth:.3g} rad", max(dp, dth)))
    return out


def _rotation_angle(R: np.ndarray) -> float:
    """Angle of rotation ``R`` (rad), from its skew part and trace (no arccos near 1)."""
    s = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return float(np.arctan2(np.linalg.norm(s) / 2, (np.trace(R) - 1) / 2))


def _vec(x) -> str:
    return np.array2string(np.asarray(x, float), precision=4, suppress_small=True)


def _placement_why(model, data, j: int, p_d, a_d) -> str:
    """Whether Drake put the joint at its ``pos``/``axis`` in the parent body's frame
    instead of its own body's (the several-joints case)."""
    b = int(model.jnt_bodyid[j])
    parent = int(model.body_parentid[b])
    R_P = np.array(data.xmat[parent]).reshape(3, 3)
    p_parent = data.xpos[parent] + R_P @ model.jnt_pos[j]
    a_parent = R_P @ model.jnt_axis[j]
    n = int(model.body_jntnum[b])
    if np.linalg.norm(p_d - p_parent) < PLACEMENT_TOL and _angle(a_parent, a_d) < PLACEMENT_TOL:
        return (f"the body has {n} joints and Drake's parser put this one at its pos and "
                "axis in the parent body's frame, not in the body's own frame")
    return f"the body has {n} joints" if n > 1 else ""


def drake_model_differences(mj: MujocoRobot, dr: DrakeRobot) -> list[DrakeModelDifference]:
    """Every gravity, body inertia, armature and placement difference of the two models."""
    return [*gravity_difference(mj, dr), *inertia_differences(mj, dr),
            *armature_differences(mj, dr), *placement_differences(mj, dr)]


def drake_with_mujoco_physics(
    mj: MujocoRobot,
    joint_names: Sequence[str] | None = None,
    drake_path: str | Path | None = None,
) -> DrakeRobot:
    """Drake's model of ``mj``'s file given MuJoCo's inertias, gravity and armature (the
    kinematics stay Drake's): where it agrees with MuJoCo, the listed differences other
    than placements explain the whole disagreement.

    MuJoCo's armature becomes the rotor inertia of the joint's actuator (or of an extra
    one, gear ratio 1, on a joint without one: the last actuator's counts); the
    inertias are written into the context as the adapter does for URDF. ``drake_path``:
    the file Drake reads instead of ``mj``'s (the same bodies and joints by name, e.g.
    with each joint in a body of its own).
    """
    from mtr_dyn.engines.drake import adapter as de
    from mtr_dyn.engines.drake import parsing as dp
    from mtr_dyn.engines.mujoco.mjcf import forest_chains

    tree = require("pydrake.multibody.tree")
    path, model = str(drake_path or mj.urdf_path), mj.model
    with dp.drake_mjcf_file(path) as (given, notes), dp.captured_drake_log(path, given) as log:
        parsed = de._parse_file(path, "xml", None, notes, given=given)
        actuators, extra = drake_actuators(parsed.plant), {}
        for j in range(model.njnt):
            name, arm = model.joint(j).name, float(model.dof_armature[model.jnt_dofadr[j]])
            if int(model.jnt_type[j]) not in _ONE_DOF:
                continue
            act = actuators.get(name)
            if act is not None and act.default_gear_ratio() != 0.0:
                # Drake's M holds this actuator's reflected inertia: set it, not add one
                act.set_default_rotor_inertia(arm / act.default_gear_ratio() ** 2)
            elif arm:
                extra[name] = arm
        dr = de.finish_plant(parsed, log, floating_base=None, joint_names=joint_names,
                             armature_by_name=extra, gravity=mujoco_gravity(mj),
                             forest=forest_chains(model))
    for b in _moving_bodies(model):
        name = drake_body_name(model, b)
        if not dr.plant.HasBodyNamed(name):
            continue
        m, c, I_com = _mujoco_body(model, b)
        if m <= 0.0:
            continue
        G = (I_com + m * (float(c @ c) * np.eye(3) - np.outer(c, c))) / m
        unit = tree.UnitInertia(G[0, 0], G[1, 1], G[2, 2], G[0, 1], G[0, 2], G[1, 2])
        dr.plant.GetBodyByName(name).SetSpatialInertiaInBodyFrame(
            dr.context, tree.SpatialInertia(m, c, unit, skip_validity_check=True))
    return dr


__all__ = ["PLACEMENT_TOL", "DrakeModelDifference", "armature_differences", "drake_actuators",
           "drake_armature",
           "drake_body_name", "drake_with_mujoco_physics",
           "drake_model_differences", "gravity_difference", "inertia_differences",
           "placement_differences"]
