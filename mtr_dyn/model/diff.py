"""Model against model, element by element: what differs between two Robots, and by how much.

The question a conversion (URDF → MJCF, a CAD export, a new version of a description
package) raises is "which element changed, and how much?". :func:`model_differences`
answers it on the parsed models, so that formatting, comments, visuals and the
spelling of a number never show:

* joints are matched by name (:func:`match_joints`, ``joint_map`` for renames), bodies
  by the joint that moves them (the root with the root);
* a joint's origin is compared in its parent body's frame: translation in m, rotation
  as the angle of ``R_aᵀ R_b`` in rad; its axis as the angle between the two axes
  in the parent body frame (rad: the direction the motion takes, whatever frame the
  file wrote it in); its limits, damping, friction and armature in their own units;
* a body's mass in kg, its centre of mass in m (body frame) and its inertia about the
  centre of mass relative to A's (``‖I_b − I_a‖₂ / ‖I_a‖₂``); a fixed base's are not
  compared (a body that never moves enters no equation of motion);
* the model's floating base and gravity.

What differs by less than float round-off (the floors below) is not a difference:
the same text read twice gives the same bits, and a value read through another
route (a rotation from rpy or from a quaternion) differs by a few ulp.

:func:`state_maps` turns a state of A into the same state of B (and B's results into
A's dof order) once every joint is matched, so the dynamics can be compared too
(:mod:`mtr_dyn.validation.model_compare`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtr_dyn.errors import ModelError
from mtr_dyn.model.robot import Joint, Robot
from mtr_dyn.model.rotations import quaternion_from_matrix

#: Lengths (m) below this are round-off: a pose composed through rpy or a quaternion
#: on a robot of a few metres carries ~1e-15 m; no file states a millimetre to 1e-9.
LENGTH_FLOOR = 1e-12
#: Angles (rad) below this are round-off of the rotation's route (rpy, quaternion,
#: axis-angle), ~1e-15 rad; above it a file states another rotation.
ANGLE_FLOOR = 1e-12
#: Relative differences (mass, inertia, limits, damping, armature) below this are
#: round-off of a unit conversion or a principal-axes rebuild, ~1e-15 relative.
RELATIVE_FLOOR = 1e-12

ELEMENTS: tuple[str, ...] = ("model", "joint", "body")


@dataclass(frozen=True)
class Difference:
    """One element that differs between model A and model B.

    ``amount`` is the size of the difference in ``unit`` (None: a difference of kind,
    not of size: a joint present in one model only, another joint kind, another
    parent); ``a`` and ``b`` are the two values as JSON data; ``name_b`` is B's name
    of the element when it was mapped to another name.
    """

    element: str
    name: str
    field: str
    a: Any
    b: Any
    amount: float | None
    unit: str
    name_b: str | None = None

    def to_json(self) -> dict[str, Any]:
        """``{element, name, field, a, b, amount, unit}`` (+ ``name_b`` when mapped);
        an infinite amount (a bound on one side only) as "inf": JSON has no inf."""
        out = {
            "element": self.element,
            "name": self.name,
            "field": self.field,
            "a": self.a,
            "b": self.b,
            "amount": None if self.amount is None else _json_number(self.amount),
            "unit": self.unit,
        }
        if self.name_b is not None:
            out["name_b"] = self.name_b
        return out

    def text(self) -> str:
        """One line: ``joint 'j2' origin_translation differs by 5.000e-03 m (A …, B …)``
        (names as ``repr``, so no control character of a file reaches the terminal)."""
        mapped = f" (B: {self.name_b!r})" if self.name_b is not None else ""
        what = f"{self.element} {self.name!r}{mapped}" if self.element != "model" else "model"
        by = "differs" if self.amount is None else f"differs by {self.amount:.3e} {self.unit}"
        return f"{what} {self.field} {by} (A {_short(self.a)}, B {_short(self.b)})"


def _short(value: Any) -> str:
    """A value for one line of text: numbers to 10 significant digits (enough to show
    the difference a 6-digit export makes)."""
    if isinstance(value, float):
        return f"{value:.10g}"
    if isinstance(value, list):
        return "[" + ", ".join(_short(v) for v in value) + "]"
    return repr(value)


def _json_number(x: float) -> float | str:
    return ("inf" if x > 0 else "-inf") if math.isinf(x) else float(x) + 0.0


def _json_array(a: Any) -> Any:
    arr = np.asarray(a, dtype=float)
    return _json_number(float(arr)) if arr.ndim == 0 else [_json_array(r) for r in arr]


# ------------------------------------------------------------------ matching --
@dataclass(frozen=True)
class JointMatch:
    """Which joint of B each joint of A is: ``pairs`` (index in A, index in B), and the
    names found in one model only."""

    pairs: tuple[tuple[int, int], ...]
    only_a: tuple[str, ...]
    only_b: tuple[str, ...]

    @property
    def complete(self) -> bool:
        """True when every joint of each model has its partner."""
        return not self.only_a and not self.only_b


def match_joints(a: Robot, b: Robot, joint_map: Mapping[str, str] | None = None) -> JointMatch:
    """Match the joints of A and B by name; ``joint_map`` ``{name in A: name in B}``
    renames.

    Raises:
        ModelError: a name of ``joint_map`` that is not a joint of its model, or two
            joints of A mapped onto one joint of B.
    """
    mapping = dict(joint_map or {})
    names_a, names_b = list(a.joint_names), list(b.joint_names)
    for key, value in mapping.items():
        if key not in names_a:
            raise ModelError(f"--map {key}={value}: A has no joint {key!r}", element=key)
        if value not in names_b:
            raise ModelError(f"--map {key}={value}: B has no joint {value!r}", element=value)
    index_b = {n: i for i, n in enumerate(names_b)}
    pairs, seen, only_a = [], {}, []
    for i, name in enumerate(names_a):
        target = mapping.get(name, name)
        if target not in index_b:
            only_a.append(name)
            continue
        if target in seen:
            raise ModelError(
                f"joints {seen[target]!r} and {name!r} of A are both matched to joint "
                f"{target!r} of B", element=target)
        seen[target] = name
        pairs.append((i, index_b[target]))
    only_b = tuple(n for n in names_b if n not in seen)
    return JointMatch(tuple(pairs), tuple(only_a), only_b)


def state_maps(a: Robot, b: Robot, match: JointMatch) -> tuple[np.ndarray, np.ndarray]:
    """``(q_index, v_index)``: ``q_b[q_index] = q_a`` and ``v_b[v_index] = v_a`` give B
    the state of A; B's matrix in A's dof order is ``M_b[..., v_index[:, None],
    v_index[None, :]]``, B's vector ``x_b[..., v_index]``.

    Raises:
        ModelError: joints unmatched (naming them), another base, or a matched pair
            of another size (a ball joint against a hinge).
    """
    if not match.complete:
        raise ModelError(
            "the joints do not match: "
            + "; ".join(
                f"only in {side}: {', '.join(repr(n) for n in names)}"
                for side, names in (("A", match.only_a), ("B", match.only_b)) if names)
            + " (name them with a map, A's name=B's name)")
    if a.floating_base != b.floating_base:
        raise ModelError(
            f"A {'has' if a.floating_base else 'has no'} floating base and B "
            f"{'has' if b.floating_base else 'has not'}: their states differ in kind")
    q_index = np.full(a.nq, -1, dtype=np.intp)
    v_index = np.full(a.nv, -1, dtype=np.intp)
    q_index[: a.base_nq] = np.arange(a.base_nq)
    v_index[: a.base_nv] = np.arange(a.base_nv)
    for ia, ib in match.pairs:
        ja, jb = a.joints[ia], b.joints[ib]
        if (ja.nq, ja.nv) != (jb.nq, jb.nv):
            raise ModelError(
                f"joint {ja.name!r} is a {ja.kind} joint in A ({ja.nv} dof) and "
                f"{jb.name!r} a {jb.kind} joint in B ({jb.nv} dof)", element=ja.name)
        qa, qb, va, vb = a.q_index(ia), b.q_index(ib), a.v_index(ia), b.v_index(ib)
        q_index[qa: qa + ja.nq] = np.arange(qb, qb + jb.nq)
        v_index[va: va + ja.nv] = np.arange(vb, vb + jb.nv)
    return q_index, v_index


# ------------------------------------------------------------------ differences --
def _rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """The angle (rad) of the rotation ``R_aᵀ R_b``, accurate near 0 (from the sine
    of its skew part and the cosine of its trace)."""
    R = Ra.T @ Rb
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = 0.5 * (np.trace(R) - 1.0)
    return float(math.atan2(s, c))


def _vector_angle(x: np.ndarray, y: np.ndarray) -> float:
    """The angle (rad) between two vectors, accurate near 0 and near π."""
    return float(math.atan2(np.linalg.norm(np.cross(x, y)), float(np.dot(x, y))))


def _units(joint: Joint) -> dict[str, str]:
    """The units of a joint's fields: rotation or translation."""
    if joint.kind == "prismatic":
        return {"lower": "m", "upper": "m", "velocity": "m/s", "effort": "N",
                "damping": "N s/m", "friction": "N", "armature": "kg"}
    return {"lower": "rad", "upper": "rad", "velocity": "rad/s", "effort": "N m",
            "damping": "N m s/rad", "friction": "N m", "armature": "kg m^2"}


def _scalar_difference(x: float, y: float) -> float | None:
    """|x - y| when it is beyond the relative floor (inf when one side is infinite),
    else None (the same value)."""
    if x == y:
        return None
    if math.isinf(x) or math.isinf(y):
        return math.inf
    d = abs(x - y)
    return d if d > RELATIVE_FLOOR * max(1.0, abs(x), abs(y)) else None


def _joint_differences(
    a: Robot, b: Robot, ia: int, ib: int, body_pair: Mapping[int, int]
) -> list[Difference]:
    ja, jb = a.joints[ia], b.joints[ib]
    name_b = jb.name if jb.name != ja.name else None

    def diff(field: str, va: Any, vb: Any, amount: float | None, unit: str) -> Difference:
        return Difference("joint", ja.name, field, va, vb, amount, unit, name_b)

    out = []
    if ja.kind != jb.kind:
        out.append(diff("kind", ja.kind, jb.kind, None, ""))
    if body_pair.get(ja.parent) != jb.parent:
        out.append(diff("parent", a.bodies[ja.parent].name, b.bodies[jb.parent].name, None, ""))
    Pa, Pb = ja.placement, jb.placement
    moved = float(np.linalg.norm(Pa[:3, 3] - Pb[:3, 3]))
    if moved > LENGTH_FLOOR:
        out.append(diff("origin_translation", _json_array(Pa[:3, 3]), _json_array(Pb[:3, 3]),
                        moved, "m"))
    turned = _rotation_angle(Pa[:3, :3], Pb[:3, :3])
    if turned > ANGLE_FLOOR:
        out.append(diff("origin_rotation", _json_array(quaternion_from_matrix(Pa[:3, :3])),
                        _json_array(quaternion_from_matrix(Pb[:3, :3])), turned, "rad"))
    if not (ja.is_ball or jb.is_ball):
        axis_a, axis_b = Pa[:3, :3] @ ja.axis, Pb[:3, :3] @ jb.axis
        tilt = _vector_angle(axis_a, axis_b)
        if tilt > ANGLE_FLOOR:
            out.append(diff("axis", _json_array(axis_a), _json_array(axis_b), tilt, "rad"))
    units = _units(ja)
    for field in ("lower", "upper", "velocity", "effort", "damping", "friction"):
        x, y = float(getattr(ja, field)), float(getattr(jb, field))
        amount = _scalar_difference(x, y)
        if amount is not None:
            out.append(diff(field, _json_number(x), _json_number(y), amount, units[field]))
    arm_a = _armature(a)[a.v_index(ia): a.v_index(ia) + ja.nv]
    arm_b = _armature(b)[b.v_index(ib): b.v_index(ib) + jb.nv]
    if arm_a.shape == arm_b.shape:
        d = float(np.max(np.abs(arm_a - arm_b), initial=0.0))
        if d > RELATIVE_FLOOR * max(1.0, float(np.max(np.abs(arm_a), initial=0.0))):
            out.append(diff("armature", _json_array(arm_a), _json_array(arm_b), d,
                            units["armature"]))
    ma, mb = ja.mimic, jb.mimic
    if (ma is None) != (mb is None) or (ma is not None and mb is not None and (
            ma.joint != mb.joint or ma.multiplier != mb.multiplier or ma.offset != mb.offset)):
        def mimic(m: Any) -> Any:
            return None if m is None else {"joint": m.joint, "multiplier": m.multiplier,
                                           "offset": m.offset}
        out.append(diff("mimic", mimic(ma), mimic(mb), None, ""))
    return out


def _armature(robot: Robot) -> np.ndarray:
    return np.zeros(robot.nv) if robot.armature is None else np.asarray(robot.armature)


def _body_differences(a: Robot, b: Robot, ka: int, kb: int) -> list[Difference]:
    ba, bb = a.bodies[ka], b.bodies[kb]
    name_b = bb.name if bb.name != ba.name else None
    out = []
    dm = _scalar_difference(ba.mass, bb.mass)
    if dm is not None:
        out.append(Difference("body", ba.name, "mass", ba.mass, bb.mass, dm, "kg", name_b))
    dc = float(np.linalg.norm(ba.com - bb.com))
    if dc > LENGTH_FLOOR:
        out.append(Difference("body", ba.name, "com", _json_array(ba.com), _json_array(bb.com),
                              dc, "m", name_b))
    size = float(np.linalg.norm(ba.inertia, 2))
    dI = float(np.linalg.norm(ba.inertia - bb.inertia, 2))
    if dI > 0 and (size == 0 or dI > RELATIVE_FLOOR * size):
        rel = math.inf if size == 0 else dI / size
        out.append(Difference("body", ba.name, "inertia", _json_array(ba.inertia),
                              _json_array(bb.inertia), rel, "relative", name_b))
    return out


def model_differences(
    a: Robot, b: Robot, *, joint_map: Mapping[str, str] | None = None
) -> list[Difference]:
    """Every element of A and B that differs beyond round-off, in model order: the
    model's own (floating base, gravity), then each joint of A (and those only in B),
    then the bodies (each matched by the joint that moves it, the root with the root).

    Raises:
        ModelError: a bad ``joint_map`` (see :func:`match_joints`).
    """
    match = match_joints(a, b, joint_map)
    out: list[Difference] = []
    if a.floating_base != b.floating_base:
        out.append(Difference("model", "", "floating_base", a.floating_base, b.floating_base,
                              None, ""))
    dg = float(np.linalg.norm(a.gravity - b.gravity))
    if dg > RELATIVE_FLOOR * max(1.0, float(np.linalg.norm(a.gravity))):
        out.append(Difference("model", "", "gravity", _json_array(a.gravity),
                              _json_array(b.gravity), dg, "m/s^2"))
    body_pair = {0: 0} | {a.joints[ia].child: b.joints[ib].child for ia, ib in match.pairs}
    pair_of = dict(match.pairs)
    for ia, joint in enumerate(a.joints):
        if ia in pair_of:
            out += _joint_differences(a, b, ia, pair_of[ia], body_pair)
        else:
            out.append(Difference("joint", joint.name, "present", True, False, None, ""))
    out += [Difference("joint", n, "present", False, True, None, "") for n in match.only_b]
    for ka, kb in sorted(body_pair.items()):
        if ka == 0 and not (a.floating_base or b.floating_base):
            continue  # a fixed base never moves: its inertia enters no equation of motion
        out += _body_differences(a, b, ka, kb)
    return out


def model_scale(robot: Robot) -> tuple[float, float]:
    """``(L, M)``: the robot's reach L (m), the longest sum of joint offsets and com
    offset from the root to a body's centre of mass (at least 1 mm), and its mass M
    (kg, at least 1 g): the scales against which a length or a mass difference is
    judged."""
    reach = [0.0] * len(robot.bodies)
    for joint in robot.joints:
        reach[joint.child] = reach[joint.parent] + float(np.linalg.norm(joint.placement[:3, 3]))
    far = max((r + float(np.linalg.norm(b.com)) for r, b in zip(reach, robot.bodies,
                                                                 strict=True)), default=0.0)
    return max(far, 1e-3), max(float(sum(b.mass for b in robot.bodies)), 1e-3)


def significant(difference: Difference, rtol: float, length: float, mass: float) -> bool:
    """Whether a difference matters at relative tolerance ``rtol``: a length against
    ``rtol·length`` (m), a mass against ``rtol·mass`` (kg), an angle against ``rtol``
    (rad), a relative one against ``rtol``, another unit against ``rtol·max(1, |a|,
    |b|)``; a difference of kind (no amount) always does."""
    d = difference.amount
    if d is None:
        return True
    if difference.unit == "m":
        return d > rtol * length
    if difference.unit == "kg":
        return d > rtol * mass
    if difference.unit in ("rad", "relative") and difference.field not in ("lower", "upper"):
        return d > rtol
    values = [abs(float(x)) for x in np.ravel([difference.a, difference.b])
              if not isinstance(x, str)]
    return d > rtol * max([1.0, *values])


__all__ = [
    "ANGLE_FLOOR",
    "ELEMENTS",
    "LENGTH_FLOOR",
    "RELATIVE_FLOOR",
    "Difference",
    "JointMatch",
    "match_joints",
    "model_differences",
    "model_scale",
    "significant",
    "state_maps",
]
