"""Standard Denavit-Hartenberg tables to :class:`Robot`, and any Robot back to URDF text.

Standard DH (Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, §3.2;
the lecture's convention): frame i-1 to frame i is

    ``A_i = Rot_z(θ_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i)``

and joint i turns about (revolute, θ_i = q_i + offset) or slides along (prismatic,
d_i = q_i + d) the axis ``z_{i-1}``.

Mapping to the package layout (see :mod:`mtr_dyn.model.robot`): the joint frame of joint
i is DH frame i-1 with axis ``(0, 0, 1)``; the child body frame is that frame after
the joint motion (``Rot_z(q)`` or ``Trans_z(q)``). Since ``Rot_z`` and ``Trans_z``
commute, in both cases DH frame i sits on body i at the *fixed* placement

    ``F_i = Rot_z(θ_offset) Trans_z(d) Trans_x(a) Rot_x(α)``

and the next joint's placement is ``F_i``. Each DH frame i is kept as a named
:class:`Frame` ``link{i}`` (``link0`` is the base frame on body 0); bodies are named
``body{i}``. Link data given in DH frame i are moved to the body frame with
``com_B = F_i com_i`` and ``I_B = R_F I_i R_Fᵀ``.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import ModelError
from mtr_dyn.model.robot import DEFAULT_GRAVITY, Body, Frame, Joint, Robot

Array = NDArray[np.float64]

# Joint range used when a DH row gives no limits: a full turn for revolute joints;
# for prismatic joints ±1 m, the scale of the arms of the lecture.
DEFAULT_REVOLUTE_LIMITS = (-math.pi, math.pi)
DEFAULT_PRISMATIC_LIMITS = (-1.0, 1.0)
# URDF needs finite limit/effort/velocity numbers; infinite ones are written as this.
URDF_UNBOUNDED = 1e9


@dataclass(frozen=True)
class DHRow:
    """One row of a standard DH table (m, rad, kg, kg m²).

    Attributes:
        theta: θ offset (rad); for a revolute joint ``θ = q + theta``, for a prismatic
            joint θ is fixed.
        d: offset along ``z_{i-1}`` (m); for a prismatic joint ``d_i = q + d``.
        a: link length along ``x_i`` (m).
        alpha: link twist about ``x_i`` (rad).
        kind: ``'revolute'`` or ``'prismatic'``.
        mass: link mass (kg).
        com: centre of mass in DH frame i (m).
        inertia: inertia about the com, DH frame i axes (kg m²).
        limits: ``(lower, upper)`` of q; default ``DEFAULT_*_LIMITS``.
    """

    theta: float = 0.0
    d: float = 0.0
    a: float = 0.0
    alpha: float = 0.0
    kind: Literal["revolute", "prismatic"] = "revolute"
    mass: float = 0.0
    com: Sequence[float] = (0.0, 0.0, 0.0)
    inertia: Array = field(default_factory=lambda: np.zeros((3, 3)))
    limits: tuple[float, float] | None = None


def dh_transform(theta: object, d: object, a: object, alpha: object) -> Array:
    """``A = Rot_z(θ) Trans_z(d) Trans_x(a) Rot_x(α)``; arguments broadcast, (..., 4, 4).

    Spong, Hutchinson & Vidyasagar, Eq. (3.10).
    """
    args = (np.asarray(x, dtype=float) for x in (theta, d, a, alpha))
    th, d_, a_, al = np.broadcast_arrays(*args)
    ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
    A = np.zeros(th.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a_ * ct
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a_ * st
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d_
    A[..., 3, 3] = 1.0
    return A


def dh_forward(rows: Sequence[DHRow], q: object, base: Array | None = None) -> Array:
    """World poses of DH frames 0..n by the product ``T_0 A_1 ... A_i`` (independent check).

    ``q`` (n,) or (B, n); returns (n + 1, 4, 4) or (B, n + 1, 4, 4).
    """
    qa = np.asarray(q, dtype=float)
    single = qa.ndim == 1
    qb = qa.reshape(-1, len(rows))
    T0 = np.eye(4) if base is None else np.asarray(base, dtype=float)
    out = np.empty((qb.shape[0], len(rows) + 1, 4, 4))
    out[:, 0] = T0
    for i, row in enumerate(rows):
        if row.kind == "revolute":
            A = dh_transform(qb[:, i] + row.theta, row.d, row.a, row.alpha)
        else:
            A = dh_transform(row.theta, qb[:, i] + row.d, row.a, row.alpha)
        out[:, i + 1] = out[:, i] @ A
    return out[0] if single else out


def from_dh(
    rows: Sequence[DHRow],
    *,
    name: str = "dh_robot",
    base: Array | None = None,
    gravity: Sequence[float] = DEFAULT_GRAVITY,
    armature: Sequence[float] | None = None,
) -> Robot:
    """A fixed-base :class:`Robot` from a standard DH table (see the module docstring).

    Args:
        rows: one :class:`DHRow` per joint, joint 1 first.
        name: robot name.
        base: ``T_world_frame0`` (4, 4); default identity.
        gravity: world-frame gravity (m/s²).
        armature: per-joint armature (kg m² or kg).

    Raises:
        ModelError: for an empty table, an unknown kind, non-finite numbers, a negative
            mass or reversed limits (naming the row and value).
    """
    rows = _rows(rows, name)
    try:
        T0 = np.eye(4) if base is None else np.asarray(base, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(f"base={base!r} is not numeric", file=name, element="base",
                         value=base) from None
    if T0.shape != (4, 4) or not np.all(np.isfinite(T0)):
        raise ModelError(f"base must be a finite 4x4 transform, got shape {T0.shape}",
                         file=name, element="base", value=base)
    bodies = [Body("body0", 0.0, np.zeros(3), np.zeros((3, 3)), ("body0", "link0"))]
    frames = [Frame("body0", 0, np.eye(4)), Frame("link0", 0, T0)]
    joints: list[Joint] = []
    placement = T0
    for i, row in enumerate(rows, start=1):
        where = f"DH row {i}"
        if row.kind not in ("revolute", "prismatic"):
            raise ModelError(f"kind={row.kind!r}; expected 'revolute' or 'prismatic'",
                             file=name, element=where, value=row.kind)
        nums = _numbers(row, name, where)
        com = nums["com"]
        inertia = nums["inertia"]
        if com.shape != (3,) or inertia.shape != (3, 3):
            raise ModelError(f"com shape {com.shape} / inertia shape {inertia.shape}; "
                             "expected (3,) and (3, 3)", file=name, element=where,
                             value=(row.com, row.inertia))
        if not all(np.all(np.isfinite(v)) for v in nums.values()):
            raise ModelError(f"non-finite number in {row!r}", file=name, element=where,
                             value=row)
        if row.mass < 0.0:
            raise ModelError(f"mass={row.mass!r} is negative", file=name, element=where,
                             value=row.mass)
        default = DEFAULT_REVOLUTE_LIMITS if row.kind == "revolute" else DEFAULT_PRISMATIC_LIMITS
        limits = nums["limits"] if row.limits is not None else np.array(default)
        if limits.shape != (2,):
            raise ModelError(f"limits={row.limits!r}: expected (lower, upper)", file=name,
                             element=where, value=row.limits)
        lower, upper = limits
        if not lower <= upper:
            raise ModelError(f"limits {row.limits!r}: lower > upper", file=name, element=where,
                             value=row.limits)
        F = dh_transform(row.theta, row.d, row.a, row.alpha)
        RF = F[:3, :3]
        joints.append(
            Joint(f"joint{i}", row.kind, i - 1, i, placement, np.array([0.0, 0.0, 1.0]),
                  float(lower), float(upper))
        )
        bodies.append(
            Body(f"body{i}", float(row.mass), RF @ com + F[:3, 3], RF @ inertia @ RF.T,
                 (f"body{i}", f"link{i}"))
        )
        frames += [Frame(f"body{i}", i, np.eye(4)), Frame(f"link{i}", i, F)]
        placement = F
    return Robot(
        name=name,
        bodies=tuple(bodies),
        joints=tuple(joints),
        frames=tuple(frames),
        gravity=gravity,  # type: ignore[arg-type]  # checked by Robot (ModelError)
        armature=armature,  # type: ignore[arg-type]
        source=f"DH table ({len(rows)} rows)",
    )


_ROW_HELP = (
    "expected a DHRow(theta, d, a, alpha, kind='revolute'|'prismatic', mass, com, inertia, "
    "limits), e.g. DHRow(a=0.5, alpha=0.0, mass=1.0)"
)


def _rows(rows: object, name: str) -> list[DHRow]:
    """The table as a list of DHRow, or a ModelError naming the first bad row."""
    try:
        table = list(rows)  # type: ignore[call-overload]
    except TypeError:
        raise ModelError(f"rows={rows!r} is not a sequence of DH rows; {_ROW_HELP}",
                         file=name, element="rows", value=rows) from None
    if not table:
        raise ModelError("a DH table needs at least one row", file=name, element="rows",
                         value=rows)
    for i, row in enumerate(table, start=1):
        if not isinstance(row, DHRow):
            raise ModelError(f"{row!r} ({type(row).__name__}) is not a row; {_ROW_HELP}",
                             file=name, element=f"DH row {i}", value=row)
    return table


def _numbers(row: DHRow, name: str, where: str) -> dict[str, Array]:
    """The numeric fields of a row as float arrays (a ModelError naming a bad one)."""
    out = {}
    for key in ("theta", "d", "a", "alpha", "mass", "com", "inertia", "limits"):
        value = getattr(row, key)
        if key == "limits" and value is None:
            continue
        try:
            out[key] = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ModelError(f"{key}={value!r} is not numeric", file=name, element=where,
                             value=value) from None
        if key in ("theta", "d", "a", "alpha", "mass") and out[key].shape != ():
            raise ModelError(f"{key}={value!r}: expected one number", file=name,
                             element=where, value=value)
    return out


def rpy_from_matrix(R: Array) -> Array:
    """URDF rpy (roll, pitch, yaw) with ``R = Rz(yaw) Ry(pitch) Rx(roll)``; pitch in [-π/2, π/2].

    ``yaw = atan2(R[1, 0], R[0, 0])`` (``R[1, 0] = sin y cos p``, ``R[0, 0] = cos y cos
    p``); then ``M = Rz(yaw)ᵀ R = Ry(p) Rx(r)`` has ``M[0, 0] = cos p``, ``M[2, 0] =
    −sin p``, ``M[1, 1] = cos r``, ``M[1, 2] = −sin r``. Near gimbal lock (cos p → 0)
    yaw is ill-defined (only r ∓ y is), but whatever yaw the first step returns, the
    roll taken from M absorbs it, so ``matrix_from_rpy(rpy_from_matrix(R))`` equals R
    to round-off everywhere (at exact lock, yaw = 0).
    """
    R = np.asarray(R, dtype=float)
    yaw = math.atan2(R[1, 0], R[0, 0])
    cy, sy = math.cos(yaw), math.sin(yaw)
    M = np.array([[cy, sy, 0.0], [-sy, cy, 0.0], [0.0, 0.0, 1.0]]) @ R
    return np.array([math.atan2(-M[1, 2], M[1, 1]), math.atan2(-M[2, 0], M[0, 0]), yaw])


def _f(x: float) -> str:
    return repr(float(x))


def _v(x: object) -> str:
    return " ".join(_f(v) for v in np.asarray(x, dtype=float).ravel())


def _finite(x: float) -> float:
    return x if math.isfinite(x) else math.copysign(URDF_UNBOUNDED, x)


def _origin(T: Array) -> str:
    return f'<origin xyz="{_v(T[:3, 3])}" rpy="{_v(rpy_from_matrix(T[:3, :3]))}"/>'


def _xml_name(name: str) -> str:
    from xml.sax.saxutils import quoteattr

    return quoteattr(name)


def to_urdf(robot: Robot) -> str:
    """URDF text of any :class:`Robot` (DH-built or not).

    One URDF link per body (named as the body, inertial origin xyz = com, rpy 0, the
    full tensor about the com); one joint per movable joint (origin from its
    placement via :func:`rpy_from_matrix`); every other named frame becomes a
    massless link on a fixed joint, so all link names are preserved. Not written
    (URDF has no place for them): the floating base (load with
    ``floating_base=True``), gravity and armature. Infinite limits, efforts and
    velocities are written as ``±URDF_UNBOUNDED``.

    Raises:
        ModelError: if a frame shares its body's name but is not the body frame, or
            two frames share a name.
    """
    names = [b.name for b in robot.bodies]
    if len(set(names)) != len(names):
        dup = sorted(n for n, k in Counter(names).items() if k > 1)
        raise ModelError(f"two bodies share a name: {dup!r}", file=robot.name, value=dup)
    lines = ['<?xml version="1.0"?>', f"<robot name={_xml_name(robot.name)}>"]
    for body in robot.bodies:
        lines.append(f"  <link name={_xml_name(body.name)}>")
        if body.mass > 0.0 or np.any(body.inertia):
            I = body.inertia
            lines += [
                "    <inertial>",
                f'      <origin xyz="{_v(body.com)}" rpy="0 0 0"/>',
                f'      <mass value="{_f(body.mass)}"/>',
                f'      <inertia ixx="{_f(I[0, 0])}" ixy="{_f(I[0, 1])}" ixz="{_f(I[0, 2])}" '
                f'iyy="{_f(I[1, 1])}" iyz="{_f(I[1, 2])}" izz="{_f(I[2, 2])}"/>',
                "    </inertial>",
            ]
        lines.append("  </link>")
    seen = set(names)
    extra: list[str] = []
    for frame in robot.frames:
        body_name = robot.bodies[frame.body].name
        if frame.name == body_name:
            if not np.allclose(frame.placement, np.eye(4), rtol=0.0, atol=1e-12):
                raise ModelError(
                    f"frame {frame.name!r} has its body's name but is not the body frame",
                    file=robot.name,
                    value=frame.name,
                )
            continue
        if frame.name in seen:
            raise ModelError(
                f"two frames or bodies named {frame.name!r}", file=robot.name, value=frame.name
            )
        seen.add(frame.name)
        lines.append(f"  <link name={_xml_name(frame.name)}/>")
        extra += [
            f"  <joint name={_xml_name(frame.name + '_fixed')} type=\"fixed\">",
            f"    <parent link={_xml_name(body_name)}/>",
            f"    <child link={_xml_name(frame.name)}/>",
            f"    {_origin(frame.placement)}",
            "  </joint>",
        ]
    for joint in robot.joints:
        lines += [
            f"  <joint name={_xml_name(joint.name)} type=\"{joint.kind}\">",
            f"    <parent link={_xml_name(robot.bodies[joint.parent].name)}/>",
            f"    <child link={_xml_name(robot.bodies[joint.child].name)}/>",
            f"    {_origin(joint.placement)}",
            f'    <axis xyz="{_v(joint.axis)}"/>',
        ]
        lim = f'effort="{_f(_finite(joint.effort))}" velocity="{_f(_finite(joint.velocity))}"'
        if joint.kind == "continuous":
            lines.append(f"    <limit {lim}/>")
        else:
            lines.append(
                f'    <limit lower="{_f(_finite(joint.lower))}" '
                f'upper="{_f(_finite(joint.upper))}" {lim}/>'
            )
        if joint.damping or joint.friction:
            lines.append(
                f'    <dynamics damping="{_f(joint.damping)}" friction="{_f(joint.friction)}"/>'
            )
        if joint.mimic is not None:
            lines.append(
                f"    <mimic joint={_xml_name(joint.mimic.joint)} "
                f'multiplier="{_f(joint.mimic.multiplier)}" offset="{_f(joint.mimic.offset)}"/>'
            )
        lines.append("  </joint>")
    lines += extra
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
