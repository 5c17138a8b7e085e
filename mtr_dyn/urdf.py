"""Our own URDF reader: text in, a frozen :class:`~mtr_dyn.model.Robot` out.

Safety: the text is parsed by defusedxml with entities and external references
forbidden (no billion laughs, no file reads), files over ``MAX_URDF_BYTES`` are
refused, and no path in the text (meshes) is ever opened.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .errors import ModelError
from .inertia import combine, inertia_findings, rotate_inertia
from .model import (
    DEFAULT_GRAVITY,
    Body,
    Finding,
    Frame,
    Joint,
    Mimic,
    Robot,
    transform,
)
from .rotations import matrix_from_rpy

Array = NDArray[np.float64]

# Largest URDF accepted: the biggest robot of example-robot-data is about 1 MB of
# text; 32 MB leaves room for generated models and bounds the parse time.
MAX_URDF_BYTES = 32 * 1024 * 1024
# An axis shorter than this is treated as zero: it cannot be normalised reliably.
MIN_AXIS_NORM = 1e-12

SUPPORTED_JOINTS = ("revolute", "continuous", "prismatic", "fixed")
UNSUPPORTED_JOINTS = ("floating", "planar")


@dataclass(frozen=True)
class _Link:
    name: str
    mass: float
    com: Array  # in link frame
    inertia: Array  # about com, link axes
    has_inertial: bool


@dataclass(frozen=True)
class _Joint:
    name: str
    kind: str
    parent: str
    child: str
    origin: Array  # 4x4, child frame in parent link frame
    axis: Array
    lower: float
    upper: float
    velocity: float
    effort: float
    damping: float
    friction: float
    mimic: Mimic | None
    has_limit: bool = True


class _Reader:
    """Holds the file name so every error can name it."""

    def __init__(self, file: str) -> None:
        self.file = file

    def error(self, message: str, element: str | None = None) -> ModelError:
        return ModelError(message, file=self.file, element=element)

    def floats(
        self, el: ET.Element, attr: str, n: int, default: Sequence[float] | None, where: str
    ) -> Array:
        text = el.get(attr)
        if text is None:
            if default is None:
                raise self.error(f"missing required attribute {attr!r}", where)
            return np.array(default, dtype=float)
        parts = text.split()
        if len(parts) != n:
            raise self.error(f"{attr}={text!r}: expected {n} numbers", where)
        try:
            values = np.array([float(p) for p in parts])
        except ValueError:
            raise self.error(f"{attr}={text!r} is not numeric", where) from None
        if not np.all(np.isfinite(values)):
            raise self.error(f"{attr}={text!r} is not finite", where)
        return values

    def scalar(self, el: ET.Element, attr: str, default: float | None, where: str) -> float:
        return float(self.floats(el, attr, 1, None if default is None else [default], where)[0])

    def origin(self, parent: ET.Element, where: str) -> Array:
        el = parent.find("origin")
        if el is None:
            return np.eye(4)
        xyz = self.floats(el, "xyz", 3, [0, 0, 0], f"{where}/origin")
        rpy = self.floats(el, "rpy", 3, [0, 0, 0], f"{where}/origin")
        return transform(matrix_from_rpy(rpy), xyz)

    def name(self, el: ET.Element, where: str) -> str:
        name = el.get("name")
        if name is None or not name.strip():
            raise self.error("missing required attribute 'name'", where)
        return name

    def link(self, el: ET.Element) -> _Link:
        name = self.name(el, "<link>")
        where = f"<link name={name!r}>"
        inertial = el.find("inertial")
        if inertial is None:
            return _Link(name, 0.0, np.zeros(3), np.zeros((3, 3)), False)
        T = self.origin(inertial, f"{where}/inertial")
        mass_el = inertial.find("mass")
        if mass_el is None:
            raise self.error("<inertial> without <mass>", where)
        mass = self.scalar(mass_el, "value", None, f"{where}/inertial/mass")
        if mass < 0.0:
            raise self.error(f"mass value={mass!r} is negative", f"{where}/inertial/mass")
        in_el = inertial.find("inertia")
        if in_el is None:
            I_local = np.zeros((3, 3))
        else:
            w = f"{where}/inertial/inertia"
            v = {
                k: self.scalar(in_el, k, 0.0, w) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
            }
            I_local = np.array(
                [
                    [v["ixx"], v["ixy"], v["ixz"]],
                    [v["ixy"], v["iyy"], v["iyz"]],
                    [v["ixz"], v["iyz"], v["izz"]],
                ]
            )
        # <inertial><origin rpy> gives the axes of the tensor: bring it to link axes.
        return _Link(name, mass, T[:3, 3].copy(), rotate_inertia(T[:3, :3], I_local), True)

    def joint(self, el: ET.Element) -> _Joint:
        name = self.name(el, "<joint>")
        where = f"<joint name={name!r}>"
        kind = el.get("type")
        if kind is None:
            raise self.error("missing required attribute 'type'", where)
        if kind not in SUPPORTED_JOINTS:
            expected = ", ".join(SUPPORTED_JOINTS)
            raise self.error(f"type={kind!r} is not supported (expected one of {expected})", where)
        links = []
        for tag in ("parent", "child"):
            sub = el.find(tag)
            if sub is None or not sub.get("link"):
                raise self.error(f"missing <{tag} link=...>", where)
            links.append(sub.get("link", ""))
        origin = self.origin(el, where)
        axis = np.array([1.0, 0.0, 0.0])
        axis_el = el.find("axis")
        if axis_el is not None:
            axis = self.floats(axis_el, "xyz", 3, [1, 0, 0], f"{where}/axis")
        norm = float(np.linalg.norm(axis))
        if kind != "fixed":
            if norm < MIN_AXIS_NORM:
                raise self.error(f"axis xyz={axis_el.get('xyz')!r} has zero length", where)
            axis = axis / norm
        lower, upper, velocity, effort = -math.inf, math.inf, math.inf, math.inf
        lim = el.find("limit")
        if lim is not None:
            w = f"{where}/limit"
            velocity = self.scalar(lim, "velocity", math.inf, w)
            effort = self.scalar(lim, "effort", math.inf, w)
            if kind in ("revolute", "prismatic"):
                lower = self.scalar(lim, "lower", 0.0, w)
                upper = self.scalar(lim, "upper", 0.0, w)
                if lower > upper:
                    raise self.error(f"lower={lower!r} > upper={upper!r}", w)
        # URDF requires <limit> for revolute and prismatic joints; without one the
        # range is unknown (kept infinite) and the load records a finding.
        damping = friction = 0.0
        dyn = el.find("dynamics")
        if dyn is not None:
            damping = self.scalar(dyn, "damping", 0.0, f"{where}/dynamics")
            friction = self.scalar(dyn, "friction", 0.0, f"{where}/dynamics")
        mimic = None
        mim = el.find("mimic")
        if mim is not None:
            target = mim.get("joint")
            if not target:
                raise self.error("<mimic> without joint=...", where)
            mimic = Mimic(
                target,
                self.scalar(mim, "multiplier", 1.0, f"{where}/mimic"),
                self.scalar(mim, "offset", 0.0, f"{where}/mimic"),
            )
        return _Joint(
            name,
            kind,
            links[0],
            links[1],
            origin,
            axis,
            lower,
            upper,
            velocity,
            effort,
            damping,
            friction,
            mimic,
            lim is not None or kind not in ("revolute", "prismatic"),
        )


def read_urdf_text(path: str | os.PathLike[str]) -> str:
    """Read a URDF file as text, refusing files over ``MAX_URDF_BYTES``."""
    p = Path(path)
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise ModelError(f"cannot read file: {exc.strerror}", file=str(p)) from None
    if size > MAX_URDF_BYTES:
        raise ModelError(f"file is {size} bytes, over the limit of {MAX_URDF_BYTES}", file=str(p))
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ModelError(f"cannot read file: {exc.strerror}", file=str(p)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ModelError(f"not UTF-8 text (byte {exc.start})", file=str(p)) from None


def parse_xml(text: str, file: str) -> ET.Element:
    """Parse XML text with defusedxml (entities and external references forbidden)."""
    import defusedxml.ElementTree as DET
    from defusedxml import DefusedXmlException

    if len(text.encode("utf-8", errors="replace")) > MAX_URDF_BYTES:
        raise ModelError(f"text is over the limit of {MAX_URDF_BYTES} bytes", file=file)
    try:
        return DET.fromstring(text, forbid_dtd=False, forbid_entities=True, forbid_external=True)
    except DefusedXmlException as exc:
        raise ModelError(f"refused unsafe XML ({type(exc).__name__}: {exc})", file=file) from None
    except ET.ParseError as exc:
        raise ModelError(f"not well-formed XML: {exc}", file=file) from None


def load_urdf(
    path: str | os.PathLike[str],
    floating_base: bool = False,
    *,
    armature: dict[str, float] | None = None,
    gravity: Sequence[float] = DEFAULT_GRAVITY,
) -> Robot:
    """Load a URDF file into a :class:`Robot`.

    Args:
        path: the URDF file. Meshes are never read.
        floating_base: give the root link a free-floating 6-dof joint.
        armature: per-joint armature (kg m² or kg), e.g. from an SRDF.
        gravity: world-frame gravity vector (m/s²).

    Raises:
        ModelError: naming the file, element and value, for broken or unsupported input.
    """
    text = read_urdf_text(path)
    return robot_from_urdf_text(
        text, floating_base, file=str(path), armature=armature, gravity=gravity
    )


def robot_from_urdf_text(
    text: str,
    floating_base: bool = False,
    *,
    file: str = "<string>",
    armature: dict[str, float] | None = None,
    gravity: Sequence[float] = DEFAULT_GRAVITY,
) -> Robot:
    """Build a :class:`Robot` from URDF text; see :func:`load_urdf`."""
    rd = _Reader(file)
    root = parse_xml(text, file)
    if root.tag != "robot":
        raise rd.error(f"root element is <{root.tag}>, expected <robot>")
    robot_name = root.get("name") or Path(file).stem
    links: dict[str, _Link] = {}
    for el in root.findall("link"):
        link = rd.link(el)
        if link.name in links:
            raise rd.error("duplicate link name", f"<link name={link.name!r}>")
        links[link.name] = link
    joints: dict[str, _Joint] = {}
    for el in root.findall("joint"):
        joint = rd.joint(el)
        if joint.name in joints:
            raise rd.error("duplicate joint name", f"<joint name={joint.name!r}>")
        joints[joint.name] = joint
    if not links:
        raise rd.error("no <link> elements")

    children: dict[str, list[_Joint]] = {name: [] for name in links}
    parent_of: dict[str, _Joint] = {}
    for joint in joints.values():
        where = f"<joint name={joint.name!r}>"
        for role, link_name in (("parent", joint.parent), ("child", joint.child)):
            if link_name not in links:
                raise rd.error(f"{role} link={link_name!r} names no <link>", where)
        if joint.child in parent_of:
            other = parent_of[joint.child].name
            raise rd.error(
                f"child link={joint.child!r} already has parent joint {other!r} "
                "(a URDF must be a tree)",
                where,
            )
        parent_of[joint.child] = joint
        children[joint.parent].append(joint)
    for joint in joints.values():
        if joint.mimic is not None and joint.mimic.joint not in joints:
            raise rd.error(
                f"mimic joint={joint.mimic.joint!r} names no <joint>",
                f"<joint name={joint.name!r}>/mimic",
            )
    roots = [name for name in links if name not in parent_of]
    if not roots:
        raise rd.error("no root link: the joints form a cycle")
    if len(roots) > 1:
        raise rd.error(f"{len(roots)} root links {roots!r}: expected one tree")

    root_name = roots[0]
    if floating_base and root_name == "world":
        raise rd.error(
            "root link is 'world' (fixed to the world) but a floating base was asked for",
            "<link name='world'>",
        )

    # Depth-first walk in file order; fixed joints fold links into the current body.
    bodies_parts: list[list[tuple[str, Array]]] = []  # per body: (link, T_body_link)
    body_names: list[str] = []
    out_joints: list[Joint] = []
    frames: list[Frame] = []
    visited: set[str] = set()

    def walk(link_name: str, body: int, T_body_link: Array) -> None:
        visited.add(link_name)
        bodies_parts[body].append((link_name, T_body_link))
        frames.append(Frame(link_name, body, T_body_link))
        for joint in children[link_name]:
            T = T_body_link @ joint.origin
            if joint.kind == "fixed":
                walk(joint.child, body, T)
                continue
            child = len(body_names)
            body_names.append(joint.child)
            bodies_parts.append([])
            out_joints.append(
                Joint(
                    joint.name,
                    joint.kind,
                    body,
                    child,
                    T,
                    joint.axis,  # type: ignore[arg-type]
                    joint.lower,
                    joint.upper,
                    joint.velocity,
                    joint.effort,
                    joint.damping,
                    joint.friction,
                    joint.mimic,
                )
            )
            walk(joint.child, child, np.eye(4))

    body_names.append(root_name)
    bodies_parts.append([])
    walk(root_name, 0, np.eye(4))
    unreached = [name for name in links if name not in visited]
    if unreached:
        raise rd.error(f"links {unreached!r} are not reachable from the root (a cycle)")

    findings: list[Finding] = [
        Finding(
            "missing_limit",
            j.child,
            f"{j.kind} joint {j.name!r} has no <limit>: its range is unknown",
        )
        for j in joints.values()
        if not j.has_limit
    ]
    bodies: list[Body] = []
    for b, parts in enumerate(bodies_parts):
        pieces = []
        for link_name, T in parts:
            link = links[link_name]
            if not link.has_inertial and not (b == 0 and link_name == "world"):
                findings.append(Finding("massless_link", link_name, "no <inertial>: mass 0"))
            elif link.mass > 0.0 or np.any(link.inertia):
                findings.extend(inertia_findings(link_name, link.mass, link.inertia))
            pieces.append(
                (
                    link.mass,
                    T[:3, :3] @ link.com + T[:3, 3],
                    rotate_inertia(T[:3, :3], link.inertia),
                )
            )
        mass, com, inertia = combine(pieces)
        moving = b > 0 or floating_base
        if moving and mass <= 0.0:
            findings.append(
                Finding(
                    "massless_moving_body",
                    body_names[b],
                    f"moving body {body_names[b]!r} (links {[n for n, _ in parts]}) "
                    "has zero total mass",
                )
            )
        bodies.append(Body(body_names[b], mass, com, inertia, tuple(n for n, _ in parts)))

    if not out_joints and not floating_base:
        fixed = [j.name for j in joints.values()]
        raise rd.error(
            f"the robot has no movable joint: joints {fixed!r} are all fixed "
            "(expected at least one revolute, continuous or prismatic joint)"
        )

    n = len(out_joints) + (6 if floating_base else 0)
    arm = np.zeros(n)
    if armature:
        offset = 6 if floating_base else 0
        index = {j.name: i for i, j in enumerate(out_joints)}
        for name, value in armature.items():
            if name not in index:
                raise ModelError(f"armature names unknown joint {name!r}", file=file)
            if not (math.isfinite(value) and value >= 0.0):
                raise ModelError(f"armature {value!r} of joint {name!r} is not >= 0", file=file)
            arm[offset + index[name]] = value
    return Robot(
        name=robot_name,
        bodies=tuple(bodies),
        joints=tuple(out_joints),
        floating_base=floating_base,
        frames=tuple(frames),
        gravity=np.asarray(gravity, dtype=float),
        armature=arm,
        findings=tuple(findings),
        source=file,
    )
