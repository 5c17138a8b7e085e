"""Hypothesis strategies: random URDF trees, random DH chains and states within limits.

Every float is bounded and finite. The robot and its state are drawn in separate
composite strategies so that a test can draw ``robot`` and then ``states(robot)``
inside one ``@given(st.data())`` or nest them with ``flatmap``.

Inertias are built from a mass distribution, so they are physically valid by
construction: with second moments ``s_k = ∫ x_k² dm / m >= S_MIN`` the principal
moments ``I_x = m (s_y + s_z)`` (and cyclically) satisfy the triangle inequality
strictly, ``I_x + I_y − I_z = 2 m s_x >= 2 m S_MIN > 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from hypothesis import strategies as st

from helpers.paths import TESTS
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.model.robot import Joint, Robot

# Bounds of the random geometry (m, rad) and of the mass distribution.
ORIGIN_XYZ = 0.5
ORIGIN_RPY = math.pi
COM_OFFSET = 0.3
S_MIN, S_MAX = 1e-3, 0.05  # second moments ∫ x² dm / m (m²): triangle margin 2 m S_MIN
PRISMATIC_RANGE = 0.5
BASE_POSITION = 1.0
VELOCITY = 2.0
ACCELERATION = 5.0
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")


def _f(x: float) -> str:
    """Shortest exact text of a float, so the parsed model equals the drawn one."""
    return repr(float(x))


def _vec(v: object) -> str:
    return " ".join(_f(x) for x in np.asarray(v, dtype=float))


def bounded(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Finite floats in [lo, hi]."""
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def unit_vectors(draw: st.DrawFn) -> np.ndarray:
    """A unit vector in any direction (not only x, y, z)."""
    v = np.array(draw(st.tuples(bounded(-1, 1), bounded(-1, 1), bounded(-1, 1))))
    n = float(np.linalg.norm(v))
    if n < 0.1:  # too short to normalise without amplifying the drawn rounding
        v, n = np.array([0.0, 0.0, 1.0]), 1.0
    return v / n


@st.composite
def rpys(draw: st.DrawFn, bound: float = ORIGIN_RPY) -> np.ndarray:
    return np.array(draw(st.tuples(*(bounded(-bound, bound) for _ in range(3)))))


@st.composite
def xyzs(draw: st.DrawFn, bound: float = ORIGIN_XYZ) -> np.ndarray:
    return np.array(draw(st.tuples(*(bounded(-bound, bound) for _ in range(3)))))


@dataclass(frozen=True)
class RandomRobot:
    """A drawn URDF text and whether to load it with a floating base."""

    urdf: str
    floating_base: bool


@st.composite
def inertials(
    draw: st.DrawFn, min_mass: float = 1e-2, max_mass: float = 1e2
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """``(mass, com xyz, principal-axes rpy, principal moments)``; mass log-uniform."""
    log_m = draw(bounded(math.log(min_mass), math.log(max_mass)))
    mass = float(min(max(math.exp(log_m), min_mass), max_mass))
    s = np.array(draw(st.tuples(*(bounded(S_MIN, S_MAX) for _ in range(3)))))
    moments = mass * np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    return mass, draw(xyzs(COM_OFFSET)), draw(rpys()), moments


@st.composite
def random_urdf(
    draw: st.DrawFn,
    max_bodies: int = 8,
    floating_base: bool | None = None,
    min_mass: float = 1e-2,
    max_mass: float = 1e2,
    joint_types: tuple[str, ...] = JOINT_TYPES,
) -> RandomRobot:
    """URDF text of a random tree of 1..max_bodies links, each with an ``<inertial>``.

    Link i > 0 hangs from a link drawn among 0..i-1 by a joint of a drawn type with a
    random unit axis, origin (xyz within ±0.5 m, rpy within ±π) and limits. A
    fixed-base robot gets at least one movable joint (else the file is invalid).
    """
    floating = draw(st.booleans()) if floating_base is None else floating_base
    n = draw(st.integers(1 if floating else 2, max(max_bodies, 1 if floating else 2)))
    parents = [draw(st.integers(0, i - 1)) for i in range(1, n)]
    kinds = [draw(st.sampled_from(joint_types)) for _ in parents]
    if kinds and not floating and all(k == "fixed" for k in kinds):
        kinds[-1] = "revolute"
    lines = ['<?xml version="1.0"?>', '<robot name="random">']
    for i in range(n):
        mass, com, rpy, moments = draw(inertials(min_mass, max_mass))
        lines += [
            f'  <link name="link{i}">',
            "    <inertial>",
            f'      <origin xyz="{_vec(com)}" rpy="{_vec(rpy)}"/>',
            f'      <mass value="{_f(mass)}"/>',
            f'      <inertia ixx="{_f(moments[0])}" ixy="0" ixz="0" '
            f'iyy="{_f(moments[1])}" iyz="0" izz="{_f(moments[2])}"/>',
            "    </inertial>",
            "  </link>",
        ]
    for i, (parent, kind) in enumerate(zip(parents, kinds, strict=True), start=1):
        lines += [
            f'  <joint name="joint{i}" type="{kind}">',
            f'    <parent link="link{parent}"/>',
            f'    <child link="link{i}"/>',
            f'    <origin xyz="{_vec(draw(xyzs()))}" rpy="{_vec(draw(rpys()))}"/>',
        ]
        if kind != "fixed":
            lines.append(f'    <axis xyz="{_vec(draw(unit_vectors()))}"/>')
        if kind == "revolute":
            lo, hi = draw(bounded(-math.pi, -0.1)), draw(bounded(0.1, math.pi))
        elif kind == "prismatic":
            lo, hi = draw(bounded(-PRISMATIC_RANGE, -0.01)), draw(bounded(0.01, PRISMATIC_RANGE))
        if kind in ("revolute", "prismatic"):
            lines.append(
                f'    <limit lower="{_f(lo)}" upper="{_f(hi)}" effort="100" velocity="10"/>'
            )
        lines.append("  </joint>")
    lines.append("</robot>")
    return RandomRobot("\n".join(lines) + "\n", floating)


@st.composite
def robots(
    draw: st.DrawFn,
    max_bodies: int = 8,
    floating_base: bool | None = None,
    min_mass: float = 1e-2,
    max_mass: float = 1e2,
) -> tuple[Robot, str]:
    """``(Robot, urdf_text)`` of a random tree; see :func:`random_urdf`."""
    rr = draw(random_urdf(max_bodies, floating_base, min_mass, max_mass))
    return robot_from_urdf_text(rr.urdf, rr.floating_base, file="random.urdf"), rr.urdf


@st.composite
def ball_robots(
    draw: st.DrawFn,
    max_bodies: int = 8,
    floating_base: bool | None = None,
    min_mass: float = 1e-2,
    max_mass: float = 1e2,
) -> Robot:
    """A random tree of :func:`robots` with some joints turned into ball joints (opt-in:
    URDF has no ball joints, so :func:`robots` never draws them). At least one ball;
    each other joint becomes a ball with probability ½, keeping its placement."""
    drawn = robots(max(max_bodies, 2), floating_base, min_mass, max_mass)
    robot, _ = draw(drawn.filter(lambda r: r[0].n_joints > 0))
    first = draw(st.integers(0, robot.n_joints - 1))
    joints = []
    for j, joint in enumerate(robot.joints):
        if j == first or draw(st.booleans()):
            joint = Joint(joint.name, "ball", joint.parent, joint.child, joint.placement, ())
        joints.append(joint)
    return robot.replace(joints=tuple(joints), armature=None)


class RobotState(NamedTuple):
    """A drawn state: q (nq,), v (nv,), a (nv,)."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray


def _joint_range(joint: object) -> tuple[float, float]:
    lo, hi = float(joint.lower), float(joint.upper)  # type: ignore[attr-defined]
    if not math.isfinite(lo):
        lo = -math.pi
    if not math.isfinite(hi):
        hi = math.pi
    return lo, hi


@st.composite
def unit_quaternions(draw: st.DrawFn) -> np.ndarray:
    """Uniformly distributed unit quaternion ``(x, y, z, w)`` (Shoemake's method)."""
    u1, u2, u3 = draw(st.tuples(bounded(0, 1), bounded(0, 1), bounded(0, 1)))
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    quat = np.array(
        [
            a * math.sin(2 * math.pi * u2),
            a * math.cos(2 * math.pi * u2),
            b * math.sin(2 * math.pi * u3),
            b * math.cos(2 * math.pi * u3),
        ]
    )
    return quat / np.linalg.norm(quat)


@st.composite
def configurations(draw: st.DrawFn, robot: Robot) -> np.ndarray:
    """q within the joint limits (continuous joints within ±π; ball joints: a unit
    quaternion, uniform)."""
    parts: list[float] = []
    if robot.floating_base:
        parts += list(draw(xyzs(BASE_POSITION)))
        parts += list(draw(unit_quaternions()))
    for joint in robot.joints:
        if joint.is_ball:
            parts += list(draw(unit_quaternions()))
            continue
        lo, hi = _joint_range(joint)
        parts.append(draw(bounded(lo, hi)))
    return np.array(parts, dtype=float)


@st.composite
def states(draw: st.DrawFn, robot: Robot) -> RobotState:
    """q within limits, v within ±2 (rad/s or m/s), a within ±5; unpacks as (q, v, a)."""
    q = draw(configurations(robot))
    v = np.array([draw(bounded(-VELOCITY, VELOCITY)) for _ in range(robot.nv)])
    a = np.array([draw(bounded(-ACCELERATION, ACCELERATION)) for _ in range(robot.nv)])
    return RobotState(q, v, a)


@st.composite
def random_dh_chain(draw: st.DrawFn, min_joints: int = 1, max_joints: int = 6) -> tuple:
    """A tuple of random standard-DH rows (:class:`mtr_dyn.io.dh.DHRow`), 1..6 joints.

    θ offset and α within ±π, d and a within ±0.5 m, revolute or prismatic, with a
    valid random inertia in DH frame i. Build the robot with ``from_dh(rows)``.
    """
    from mtr_dyn.io.dh import DHRow
    from mtr_dyn.model.rotations import matrix_from_rpy

    n = draw(st.integers(min_joints, max_joints))
    rows = []
    for _ in range(n):
        mass, com, rpy, moments = draw(inertials())
        R = matrix_from_rpy(rpy)
        rows.append(
            DHRow(
                theta=draw(bounded(-math.pi, math.pi)),
                d=draw(bounded(-ORIGIN_XYZ, ORIGIN_XYZ)),
                a=draw(bounded(-ORIGIN_XYZ, ORIGIN_XYZ)),
                alpha=draw(bounded(-math.pi, math.pi)),
                kind=draw(st.sampled_from(("revolute", "revolute", "prismatic"))),
                mass=mass,
                com=tuple(com),
                inertia=R @ np.diag(moments) @ R.T,
            )
        )
    return tuple(rows)


# --- largest error seen per property test, for the closing note ----------------------
PROPERTY_ERRORS: dict[str, float] = {}
ARTIFACT = TESTS / "artifacts" / "property_errors.json"


def record_error(name: str, value: float) -> None:
    """Keep the largest ``value`` seen under ``name``; written to ARTIFACT at exit."""
    value = float(value)
    if value > PROPERTY_ERRORS.get(name, -1.0):
        PROPERTY_ERRORS[name] = value


def _dump_errors() -> None:
    if not PROPERTY_ERRORS:
        return
    from helpers.artifacts import RUN, merge_json

    def merge(old: dict) -> dict:
        # this run's largest value over its xdist workers; an earlier run's is replaced
        runs = old.get("_runs") if isinstance(old.get("_runs"), dict) else {}
        for name, value in PROPERTY_ERRORS.items():
            was = old.get(name)
            same_run = runs.get(name) == RUN and isinstance(was, (int, float))
            old[name] = max(value, was) if same_run else value
            runs[name] = RUN
        old["_runs"] = runs
        return old

    merge_json(ARTIFACT, merge)


__import__("atexit").register(_dump_errors)
