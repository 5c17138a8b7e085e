"""A :class:`~mtr_dyn.model.robot.Robot` as plain JSON data, exactly, and its dynamics hash.

The canonical form holds everything the dynamics and the kinematics read: the bodies
(mass in kg, centre of mass in m and inertia about it in kg m², both in the body
frame), the joints (kind, parent and child body, placement in the parent body frame,
axis in the joint frame, limits, damping, friction, mimic), the armature per dof, the
frames (the links merged onto bodies, whose Jacobians are compared), gravity and the
floating base. It leaves out what does not change D, C, g, τ, q̈ or J: the robot's
name, the file it came from, the findings of its reader, and the mass, centre of mass
and inertia of a fixed base (written as zeros: a body that never moves takes no force
into any equation of motion; MuJoCo's export drops them, for one).

Floats are kept exactly (Python writes a float64 as the shortest text that reads back
to the same bits); infinities, which JSON has not, are the strings ``"inf"`` and
``"-inf"``; ``-0.0`` is written as ``0.0`` (the same number to every formula, and a
file may spell a zero ``-0``). An absent armature is a list of zeros: the same
dynamics.

:func:`dynamics_sha256` hashes that form: two files give the same hash exactly when
our readers build the same model from them, whatever their formatting, comments,
visual or collision elements; an ``<include>``d file or a mesh that gives a body its
inertia is covered because the parsed model is what is hashed.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtr_dyn.errors import ModelError
from mtr_dyn.model.robot import Body, Frame, Joint, Mimic, Robot

#: The version of the canonical form; a change of its keys changes every hash, so it
#: is part of what is hashed.
CANONICAL_VERSION = 1


def _number(x: float) -> float | str:
    """A float as exact JSON: inf as a string, -0.0 as 0.0."""
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x + 0.0  # -0.0 + 0.0 == +0.0


def _numbers(a: Any) -> Any:
    """An array as nested lists of exact JSON numbers."""
    arr = np.asarray(a, dtype=float)
    if arr.ndim == 0:
        return _number(float(arr))
    return [_numbers(row) for row in arr]


def canonical_model(robot: Robot) -> dict[str, Any]:
    """The model as exact JSON data (see the module docstring for what it holds)."""
    armature = np.zeros(robot.nv) if robot.armature is None else robot.armature
    return {
        "version": CANONICAL_VERSION,
        "floating_base": bool(robot.floating_base),
        "gravity": _numbers(robot.gravity),
        "bodies": [
            {
                "name": b.name,
                "mass": _number(b.mass) if moves else 0.0,
                "com": _numbers(b.com if moves else np.zeros(3)),
                "inertia": _numbers(b.inertia if moves else np.zeros((3, 3))),
                "links": list(b.links),
            }
            for k, b in enumerate(robot.bodies)
            for moves in (k > 0 or robot.floating_base,)
        ],
        "joints": [
            {
                "name": j.name,
                "kind": j.kind,
                "parent": j.parent,
                "child": j.child,
                "placement": _numbers(j.placement),
                "axis": _numbers(j.axis),
                "lower": _number(j.lower),
                "upper": _number(j.upper),
                "velocity": _number(j.velocity),
                "effort": _number(j.effort),
                "damping": _number(j.damping),
                "friction": _number(j.friction),
                "mimic": None if j.mimic is None else {
                    "joint": j.mimic.joint,
                    "multiplier": _number(j.mimic.multiplier),
                    "offset": _number(j.mimic.offset),
                },
            }
            for j in robot.joints
        ],
        "armature": _numbers(armature),
        "frames": [
            {"name": f.name, "body": f.body, "placement": _numbers(f.placement)}
            for f in robot.frames
        ],
    }


def canonical_text(robot: Robot) -> str:
    """The canonical form as one compact JSON text with sorted keys (what is hashed)."""
    return json.dumps(
        canonical_model(robot), sort_keys=True, separators=(",", ":"), allow_nan=False
    )


def dynamics_sha256(robot: Robot) -> str:
    """The sha256 (hex) of :func:`canonical_text`: equal exactly when the models are."""
    return hashlib.sha256(canonical_text(robot).encode("utf-8")).hexdigest()


# ------------------------------------------------------------------ reading back --
def _float(value: Any, key: str, file: str) -> float:
    if value in ("inf", "-inf"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError(f"{key} is {value!r}, expected a number", file=file, element=key,
                         value=value)
    return float(value)


def _array(value: Any, key: str, file: str, shape: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"{key} is not an array of numbers", file=file, element=key) from None
    if arr.shape != shape or not np.all(np.isfinite(arr)):
        raise ModelError(f"{key} has shape {arr.shape} or a non-finite entry, expected "
                         f"finite numbers of shape {shape}", file=file, element=key)
    return arr


def _field(item: Mapping[str, Any], name: str, key: str, file: str) -> Any:
    if not isinstance(item, Mapping) or name not in item:
        raise ModelError(f"{key}.{name} is missing", file=file, element=f"{key}.{name}")
    return item[name]


def _body(item: Mapping[str, Any], key: str, file: str) -> Body:
    name = _field(item, "name", key, file)
    return Body(
        str(name),
        _float(_field(item, "mass", key, file), f"{key}.mass", file),
        _array(_field(item, "com", key, file), f"{key}.com", file, (3,)),
        _array(_field(item, "inertia", key, file), f"{key}.inertia", file, (3, 3)),
        tuple(str(x) for x in item.get("links", ())),
    )


def _joint(item: Mapping[str, Any], key: str, file: str) -> Joint:
    def num(name: str) -> float:
        return _float(_field(item, name, key, file), f"{key}.{name}", file)

    mimic = item.get("mimic")
    if mimic is not None:
        mimic = Mimic(
            str(_field(mimic, "joint", f"{key}.mimic", file)),
            _float(_field(mimic, "multiplier", f"{key}.mimic", file), f"{key}.mimic", file),
            _float(_field(mimic, "offset", f"{key}.mimic", file), f"{key}.mimic", file),
        )
    parent, child = (_field(item, k, key, file) for k in ("parent", "child"))
    if not all(isinstance(i, int) and not isinstance(i, bool) for i in (parent, child)):
        raise ModelError(f"{key}: parent and child must be body indices", file=file,
                         element=key)
    return Joint(
        str(_field(item, "name", key, file)),
        _field(item, "kind", key, file),
        parent,
        child,
        _array(_field(item, "placement", key, file), f"{key}.placement", file, (4, 4)),
        _array(_field(item, "axis", key, file), f"{key}.axis", file, (3,)),
        num("lower"), num("upper"), num("velocity"), num("effort"),
        num("damping"), num("friction"), mimic,
    )


def robot_from_canonical(doc: Mapping[str, Any], *, name: str = "", file: str = "") -> Robot:
    """The Robot a canonical form describes (the inverse of :func:`canonical_model`).

    Raises:
        ModelError: naming ``file`` and the key (``joints[3].axis``) of bad data.
    """
    if not isinstance(doc, Mapping):
        raise ModelError("the model is not an object", file=file, element="model")
    version = doc.get("version")
    if version != CANONICAL_VERSION:
        raise ModelError(f"model.version is {version!r}, expected {CANONICAL_VERSION}",
                         file=file, element="model.version", value=version)
    lists = {}
    for k in ("bodies", "joints", "frames"):
        value = _field(doc, k, "model", file)
        if not isinstance(value, list):
            raise ModelError(f"model.{k} is not a list", file=file, element=f"model.{k}")
        lists[k] = value
    bodies = tuple(_body(b, f"model.bodies[{i}]", file) for i, b in enumerate(lists["bodies"]))
    joints = tuple(_joint(j, f"model.joints[{i}]", file) for i, j in enumerate(lists["joints"]))
    frames = []
    for i, f in enumerate(lists["frames"]):
        key = f"model.frames[{i}]"
        body = _field(f, "body", key, file)
        if not isinstance(body, int) or isinstance(body, bool) or not 0 <= body < len(bodies):
            raise ModelError(f"{key}.body is {body!r}, expected a body index", file=file,
                             element=f"{key}.body")
        frames.append(Frame(str(_field(f, "name", key, file)), body,
                            _array(_field(f, "placement", key, file), f"{key}.placement",
                                   file, (4, 4))))
    robot = Robot(
        name,
        bodies,
        joints,
        floating_base=bool(_field(doc, "floating_base", "model", file)),
        frames=tuple(frames),
        gravity=_array(_field(doc, "gravity", "model", file), "model.gravity", file, (3,)),
        source=file,
    )
    armature = _field(doc, "armature", "model", file)
    armature = _array(armature, "model.armature", file, (robot.nv,))
    return robot.replace(armature=armature)


__all__ = [
    "CANONICAL_VERSION",
    "canonical_model",
    "canonical_text",
    "dynamics_sha256",
    "robot_from_canonical",
]
