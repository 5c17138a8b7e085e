"""MJCF files in both engines: MuJoCo natively, Pinocchio through ``buildModelFromMJCF``.

Both loaders return the adapters of the URDF path (:class:`MujocoRobot`,
:class:`PinocchioRobot`) so every quantity is asked for in the same way, in our layout
(:mod:`mtr_dyn.engines.conventions`): one joint of ours per MuJoCo joint, by its name,
in MJCF order; a ``free`` joint on a body under the world is our floating base
(``q = [p, quat xyzw]``, ``v = [Rᵀṗ, ω_body]``); a ball joint is ``q = (x, y, z, w)``,
``v = ω`` in the child frame.

MuJoCo's model is used as the file says (its compiler computes inertias from geoms) with
the same switches as the URDF adapter: constraints, damping, springs and actuation
disabled, energy on. Pinocchio's parser reads inertias, armature and gravity on its own;
where it differs from MuJoCo that is a finding of the cross-check, never patched here.
Engine output while loading is captured (:mod:`mtr_dyn.engines.messages`) and kept on
the adapter, never printed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.base import EngineRefused
from mtr_dyn.engines.messages import captured_engine_messages, message_counts
from mtr_dyn.engines.mujoco.adapter import MujocoRobot, rigid_body_dynamics_only
from mtr_dyn.engines.pinocchio.adapter import PinocchioRobot

#: Pinocchio joint short names (prefixes) and the MuJoCo joint type each stands for.
_PIN_KIND_PREFIXES = (
    ("JointModelSpherical", "ball"),
    ("JointModelR", "hinge"),  # RX/RY/RZ, RevoluteUnaligned, RUB* (continuous)
    ("JointModelP", "slide"),  # PX/PY/PZ, PrismaticUnaligned
)


def _messages(msgs) -> tuple[str, ...]:
    """Captured engine messages as ``"channel: text (xN)"`` lines."""
    return tuple(f"{ch}: {text}" + (f" (x{n})" if n > 1 else "") for ch, text, n in
                 message_counts(msgs))


# ------------------------------------------------------------------------------------
# MuJoCo
# ------------------------------------------------------------------------------------
def mujoco_mjcf_joints(model) -> tuple[list[str], list[str], str | None]:
    """``(names, kinds, free)``: MuJoCo's non-free joints in model order with their kind
    (``hinge``/``slide``/``ball``), and the name of the one free joint (None if none).

    Raises:
        cv.ConventionError: several free joints (several floating bodies: our model has
            one floating base), or an unnamed joint (joints are matched by name).
    """
    mujoco = require("mujoco")
    kind_of = {
        mujoco.mjtJoint.mjJNT_HINGE: "hinge",
        mujoco.mjtJoint.mjJNT_SLIDE: "slide",
        mujoco.mjtJoint.mjJNT_BALL: "ball",
    }
    names, kinds, free = [], [], []
    for j in range(model.njnt):
        jt = mujoco.mjtJoint(int(model.jnt_type[j]))
        name = model.joint(j).name
        body = model.body(int(model.jnt_bodyid[j])).name
        if not name:
            raise cv.ConventionError(f"joint {j} of body {body!r} has no name")
        if jt == mujoco.mjtJoint.mjJNT_FREE:
            free.append((name, body))
        else:
            names.append(name)
            kinds.append(kind_of[jt])
    if len(free) > 1:
        listed = ", ".join(f"{n!r} (body {b!r})" for n, b in free)
        raise cv.ConventionError(
            f"{len(free)} free joints {listed}: our model has one floating base"
        )
    return names, kinds, (free[0][0] if free else None)


def _mujoco_layout(
    model, joint_names: Sequence[str] | None, conventions: Any = None
) -> cv.MujocoLayout:
    names, kinds, free = mujoco_mjcf_joints(model)
    if joint_names is None:
        joint_names = names
    idx = (conventions or cv).index_by_name(joint_names, names)
    if len(idx) != len(names):
        extra = sorted(set(names) - set(joint_names))
        raise cv.ConventionError(f"joint_names leave out MuJoCo's joints {extra}")
    free_q = free_d = -1
    if free is not None:
        jid = model.joint(free).id
        free_q, free_d = int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])
    jids = [model.joint(names[i]).id for i in idx]
    return cv.MujocoLayout(
        floating=free is not None,
        joint_names=tuple(joint_names),
        free_qposadr=free_q,
        free_dofadr=free_d,
        qposadr=tuple(int(model.jnt_qposadr[j]) for j in jids),
        dofadr=tuple(int(model.jnt_dofadr[j]) for j in jids),
        nq=model.nq,
        nv=model.nv,
        ball=tuple(kinds[i] == "ball" for i in idx),
    )


def load_mujoco_mjcf(
    path: str | Path, *, joint_names: Sequence[str] | None = None, conventions: Any = None
) -> MujocoRobot:
    """Compile an MJCF file with MuJoCo (``MjModel.from_xml_path``) behind our layout.

    Args:
        path: the MJCF file (its includes, meshes and textures as MuJoCo finds them).
        joint_names: our joint order (MuJoCo joint names, the free joint excluded);
            default MuJoCo's model order.
        conventions: the maps of the layout (an object with ``index_by_name``); None:
            :mod:`mtr_dyn.engines.conventions.common`'s (fault injection hands in others).

    Returns:
        A :class:`MujocoRobot`; ``engine_messages`` holds what MuJoCo said while loading.

    Raises:
        EngineRefused: MuJoCo does not compile the file (its message), or the joints do
            not fit our layout (several free joints, unnamed joints, a wrong name list).
    """
    mujoco = require("mujoco")
    path = str(path)
    with captured_engine_messages() as msgs:
        try:
            model = mujoco.MjModel.from_xml_path(path)
        except ValueError as exc:
            raise EngineRefused("mujoco", path, str(exc)) from exc
    try:
        layout = _mujoco_layout(model, joint_names, conventions)
    except cv.ConventionError as exc:
        raise EngineRefused("mujoco", path, str(exc)) from exc
    rigid_body_dynamics_only(model)  # the same switches as the URDF adapter
    return MujocoRobot(
        path, layout.floating, layout.joint_names, model, mujoco.MjData(model), layout,
        engine_messages=_messages(msgs),
    )


# ------------------------------------------------------------------------------------
# Pinocchio
# ------------------------------------------------------------------------------------
def _pin_kind(shortname: str) -> str:
    for prefix, kind in _PIN_KIND_PREFIXES:
        if shortname.startswith(prefix):
            return kind
    raise cv.ConventionError(f"Pinocchio joint type {shortname} has no MJCF counterpart")


def _body_joint_names(path: str) -> dict[str, list[str]]:
    """MJCF joint names per body, in file order (the parts of Pinocchio's composites).

    Read with MuJoCo's parser (includes and defaults resolved, nothing compiled):
    Pinocchio names a composite only after its first part.
    """
    mujoco = require("mujoco")
    with captured_engine_messages():
        spec = mujoco.MjSpec.from_file(path)
    return {b.name: [j.name for j in b.joints] for b in spec.bodies}


def _pin_parts(model, jid: int, body_joints: dict[str, list[str]]) -> list[tuple[str, Any]]:
    """``(MJCF joint name, Pinocchio joint model)`` of each part of joint ``jid``."""
    j = model.joints[jid]
    if not j.shortname().startswith("JointModelComposite"):
        return [(model.names[jid], j)]
    body = next((f.name for f in model.frames if f.parentJoint == jid
                 and f.name in body_joints), None)
    parts = list(j.extract().joints)
    names = body_joints.get(body, [])
    if len(names) != len(parts):
        raise cv.ConventionError(
            f"composite {model.names[jid]!r} (body {body!r}) has {len(parts)} parts, "
            f"the MJCF body has joints {names}"
        )
    return list(zip(names, parts, strict=True))


def _pinocchio_layout(model, path: str, joint_names: Sequence[str] | None,
                      conventions: Any = None) -> cv.PinocchioLayout:
    body_joints = _body_joint_names(path)
    floating = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
    names, iq, iv, cont, ball = [], [], [], [], []
    for jid in range(2 if floating else 1, model.njoints):
        if model.joints[jid].shortname() == "JointModelFreeFlyer":
            raise cv.ConventionError(
                f"free flyer {model.names[jid]!r} is not the root: one floating base only"
            )
        q0, v0 = model.joints[jid].idx_q, model.joints[jid].idx_v
        for name, part in _pin_parts(model, jid, body_joints):
            kind = _pin_kind(part.shortname())
            names.append(name)
            iq.append(q0)
            iv.append(v0)
            cont.append(kind == "hinge" and part.nq == 2)
            ball.append(kind == "ball")
            q0, v0 = q0 + part.nq, v0 + part.nv
    if joint_names is None:
        joint_names = names
    idx = (conventions or cv).index_by_name(joint_names, names)  # names Pinocchio lacks: here
    if len(idx) != len(names):
        extra = sorted(set(names) - set(joint_names))
        raise cv.ConventionError(f"joint_names leave out Pinocchio's joints {extra}")
    return cv.PinocchioLayout(
        floating=floating,
        joint_names=tuple(joint_names),
        idx_q=tuple(iq[i] for i in idx),
        idx_v=tuple(iv[i] for i in idx),
        continuous=tuple(cont[i] for i in idx),
        nq=model.nq,
        nv=model.nv,
        ball=tuple(ball[i] for i in idx),
    )


def load_pinocchio_mjcf(
    path: str | Path, *, joint_names: Sequence[str] | None = None, conventions: Any = None
) -> PinocchioRobot:
    """Build a Pinocchio model with ``buildModelFromMJCF`` behind our layout.

    Pinocchio's composite joints (several joints in one body) are split into their parts,
    named after the MJCF joints of that body. Armature, inertias and gravity are what
    Pinocchio's parser makes of the file.

    Args:
        path: the MJCF file.
        joint_names: our joint order (MJCF joint names, the free joint excluded);
            default Pinocchio's depth-first order, parts in MJCF order.
        conventions: the maps of the layout (``index_by_name``, ``cos_sin_from_angle``);
            None: :mod:`mtr_dyn.engines.conventions.common`'s.

    Raises:
        EngineRefused: Pinocchio does not parse the file (its message), or its model
            does not fit our layout (e.g. a joint of ``joint_names`` it does not have).
    """
    pin = require("pinocchio")
    path = str(path)
    with captured_engine_messages() as msgs:
        try:
            model = pin.buildModelFromMJCF(path)
        except (RuntimeError, ValueError) as exc:
            raise EngineRefused("pinocchio", path, str(exc)) from exc
    try:
        layout = _pinocchio_layout(model, path, joint_names, conventions)
    except cv.ConventionError as exc:
        raise EngineRefused("pinocchio", path, str(exc)) from exc
    armature = np.array(model.armature)[layout.v_index[cv.FREE_FLYER_NV if layout.floating
                                                       else 0:]]
    armature.setflags(write=False)
    return PinocchioRobot(
        urdf_path=path,
        floating_base=layout.floating,
        joint_names=layout.joint_names,
        model=model,
        data=model.createData(),
        layout=layout,
        armature=armature,
        engine_messages=_messages(msgs),
        conventions=conventions,
    )


__all__ = ["load_mujoco_mjcf", "load_pinocchio_mjcf", "mujoco_mjcf_joints"]
