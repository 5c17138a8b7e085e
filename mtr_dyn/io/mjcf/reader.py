"""Our own MJCF reader: a MuJoCo model file in, a frozen :class:`~mtr_dyn.model.robot.Robot` out.

Parsing follows MuJoCo's XML reader and is safe (no entities, size and depth limits;
see :mod:`~mtr_dyn.io.mjcf.xml_text`); numbers are ``xs:double``; every error is a
:class:`~mtr_dyn.errors.ModelError` naming the file, the element path and the value.

The model:

* Body 0 is the one body with a free joint directly under the world when nothing else
  moves (the floating base; its q is its world pose, as MuJoCo's free qpos in the
  order (x, y, z, w)). Otherwise body 0 is ``world`` (fixed) and the model is a forest:
  bodies under the world with their own joints are subtrees of body 0, and each free
  joint is a chain of three slides along the world axes and a ball
  (:mod:`~mtr_dyn.model.forest`: q and v are MuJoCo's qpos and qvel, D block-diagonal
  across the trees). Bodies without joints are welded to their parent (inertia
  merged, frame kept, as fixed URDF joints).
* A body with k joints becomes a chain of k bodies: ``<body>__<joint>`` for the first
  k - 1 (massless), the body's own name for the last (MuJoCo order).
* Our body frame is the MJCF body frame moved to the joint: to the anchor of a ball
  joint, to the foot of the perpendicular from the body origin on a hinge's axis
  (the body origin itself when the axis passes through it), and kept for a slide.
  The frame named after the MJCF body is the MJCF body frame (``robot.frame(name)``
  gives MuJoCo's ``xpos``/``xquat``); centres of mass are in our body frame.
* Our q equals MuJoCo's qpos for hinge and slide joints: a joint's ``ref`` is folded
  into its placement; a ball joint's q is MuJoCo's qpos in the order (x, y, z, w).
  Unnamed bodies and joints are ``body<id>``/``joint<id>`` with MuJoCo's ids (``_``
  appended while the file gives that name to another element).
* Armature: the joint's, plus ``armature gear²`` of each actuator on it (MuJoCo adds
  both to D), in ``robot.armature``; ``damping`` and ``frictionloss`` are read into
  the joint, and ``actuatorfrcrange`` as its ``effort`` (the bound MuJoCo's URDF
  import writes a URDF effort limit to).
* Mass and inertia: ``<inertial>``, or the geoms as MuJoCo's compiler takes them
  (:mod:`~mtr_dyn.io.mjcf.inertia`; meshes: :mod:`~mtr_dyn.io.mjcf.meshes`), then
  ``<compiler settotalmass>``. A body welded to the world needs no inertia: one that
  cannot be computed there (a mesh not found, say) is left out with a finding.
* Sites become frames; an attribute MuJoCo does not define on an element the reader
  interprets is refused (:mod:`~mtr_dyn.io.mjcf.schema`).

``<attach>`` and ``<replicate>`` are expanded first (:mod:`~mtr_dyn.io.mjcf.composition`).
Several free bodies (or one beside another moving tree) make a forest under the fixed
world (:mod:`~mtr_dyn.model.forest`).

Not supported, refused: ``composite``, ``flexcomp``, ``<deformable>`` content,
plugins, ``boundmass``/``boundinertia`` with ``settotalmass`` (or on a massless body
in a ``<frame>``), ``alignfree``, a free joint below the world's children or beside
another joint of its body, plane, height field and SDF geoms whose inertia is needed,
tendon armature, actuator armature on a ball, tendon, site or body. ``<compiler
balanceinertia boundmass boundinertia>`` are applied as MuJoCo applies them; mesh geoms
weigh as MuJoCo weighs them (:mod:`~mtr_dyn.io.mesh`).
Ignored with a finding: tendons and equality constraints (they add forces or
constraints, not terms of D, C or g), ball-joint ranges, a free joint's damping, the
damping a ``springdamper`` would set, gravcomp, static bodies beside a floating base,
sites whose name is already a frame's.
See :mod:`~mtr_dyn.io.mjcf.sections` for the sections around the tree.
"""

from __future__ import annotations

import dataclasses
import math
import os
import xml.etree.ElementTree as ET
from collections import Counter
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mesh import MeshError
from mtr_dyn.io.mjcf.composition import expand_attachments, expand_replicates
from mtr_dyn.io.mjcf.defaults import (
    DEFAULT_CLASS,
    Classes,
    Files,
    expand_includes,
    read_defaults,
    resolve,
)
from mtr_dyn.io.mjcf.frames import MIN_NORM, Attrs, Compiler, pose, read_compiler
from mtr_dyn.io.mjcf.inertia import Part, geom_frame, geom_part, inertial, rotated
from mtr_dyn.io.mjcf.meshes import MeshInertiaFn, read_mesh_assets
from mtr_dyn.io.mjcf.principal import mujoco_principal_tensor
from mtr_dyn.io.mjcf.refusals import check_refusals
from mtr_dyn.io.mjcf.schema import ROOT
from mtr_dyn.io.mjcf.sections import actuator_armature, check_sections, name_of, raw, read_gravity
from mtr_dyn.io.mjcf.xml_text import parse_mjcf_xml
from mtr_dyn.io.urdf import decode_xml, read_urdf_bytes
from mtr_dyn.io.urdf_elements import MAX_INERTIAL
from mtr_dyn.model.forest import free_chain_names
from mtr_dyn.model.inertia import combine, inertia_findings
from mtr_dyn.model.robot import MOVABLE_KINDS, Body, Finding, Frame, Joint, Robot, transform
from mtr_dyn.model.rotations import matrix_from_axis_angle

Array = NDArray[np.float64]

__all__ = ["generated_name", "load_mjcf", "model_files", "robot_from_mjcf_text"]

JOINT_TYPES = ("hinge", "slide", "ball", "free")
# The identity frame handed down the tree: shared and read-only (never written in place).
_I4 = np.eye(4)
_I4.setflags(write=False)
_KIND = {"hinge": "revolute", "slide": "prismatic", "ball": "ball"}


def generated_name(kind: str, mj_id: int, taken: Collection[str]) -> str:
    """Our name for an unnamed MJCF body or joint (MuJoCo names neither).

    ``<kind><id>`` with MuJoCo's id (``body3``, ``joint0``), with ``_`` appended while
    ``taken`` (the real body and joint names of the model) holds it: MuJoCo accepts a
    body named ``body1`` beside an unnamed body 1. The engine maps use this function
    with MuJoCo's ids, so both sides name the same joint alike.
    """
    name = f"{kind}{mj_id}"
    while name in taken:
        name += "_"
    return name


def load_mjcf(
    path: str | os.PathLike[str],
    *,
    gravity: Sequence[float] | None = None,
    quat_to_matrix: Callable[[Array], Array] | None = None,
    package_paths: Mapping[str, Path] | None = None,
    mesh_inertia: MeshInertiaFn | None = None,
) -> Robot:
    """Load an MJCF (MuJoCo XML) file into a :class:`Robot`.

    Args:
        path: the model file. ``<include>`` and ``<asset><model>`` files are found as
            MuJoCo finds them (its folder, then the including file's; each file
            included once); a mesh file is read only where a geom's inertia needs it,
            textures never.
        gravity: world-frame gravity (m/s²) to use instead of ``<option gravity>``
            (default 0 0 -9.81, MuJoCo's).
        quat_to_matrix: how a ``quat`` (w, x, y, z) becomes a rotation; None: MuJoCo's
            reading (fault injection hands in a mistaken one).
        package_paths: package name -> folder, for ``package://`` mesh files (with
            ``ROS_PACKAGE_PATH``; see :mod:`~mtr_dyn.io.package_paths`).
        mesh_inertia: how a mesh's mass properties are computed; None: MuJoCo's
            (:func:`~mtr_dyn.io.mjcf.meshes.mesh_inertia`; fault injection hands in a
            mistaken one).

    Raises:
        ModelError: naming the file, element and value, for broken or unsupported input.
    """
    text = decode_xml(read_urdf_bytes(path), str(path))
    return robot_from_mjcf_text(text, file=str(path), folder=Path(path).parent,
                                gravity=gravity, quat_to_matrix=quat_to_matrix,
                                package_paths=package_paths, mesh_inertia=mesh_inertia)


def robot_from_mjcf_text(
    text: str | bytes,
    *,
    file: str = "<string>",
    folder: str | os.PathLike[str] | None = None,
    gravity: Sequence[float] | None = None,
    quat_to_matrix: Callable[[Array], Array] | None = None,
    package_paths: Mapping[str, Path] | None = None,
    mesh_inertia: MeshInertiaFn | None = None,
) -> Robot:
    """Build a :class:`Robot` from MJCF text; see :func:`load_mjcf`.

    ``folder`` is where ``<include>`` and attached files are looked for (none allowed
    if None).
    """
    root = parse_mjcf_xml(text, file)
    if root.tag != ROOT:
        raise ModelError(f"root element is <{root.tag}>, expected <mujoco>", file=file,
                         value=root.tag)
    files = Files(file)
    files.mark(root, file)
    if folder is not None and Path(file).is_file():
        files.included.add(str(Path(file).resolve()))  # a model including itself: refused
    if folder is None:
        inc = root.find(".//include")
        if inc is not None:
            raise ModelError("<include> needs a model folder (load the file with load_mjcf)",
                             file=file, element="<include>", value=inc.get("file"))
    else:
        expand_includes(root, Path(folder), files)
    attached = expand_attachments(root, None if folder is None else Path(folder), files)
    expand_replicates(root, files, read_compiler(
        [raw(el, files, "<compiler>") for el in root.findall("compiler")]))
    return _Builder(root, files, gravity, quat_to_matrix, attached,
                    package_paths=package_paths, mesh_inertia=mesh_inertia).build()


def model_files(path: str | os.PathLike[str]) -> tuple[Path, ...]:
    """Every file the MJCF model ``path`` reads besides itself, resolved and sorted: its
    ``<include>``d files (nested ones too), attached ``<asset><model>`` files (those
    that give the expanded tree an element), and the files of its ``<asset><mesh>`` elements that
    exist. No model is built and no finding made: this is the list a frozen
    reference hashes beside the main file (a mesh whose file cannot be located, e.g.
    an unresolved ``package://``, is left out: the model's load says why).

    Raises:
        ModelError: the file, an include or an attachment cannot be read.
    """
    file = str(path)
    root = parse_mjcf_xml(decode_xml(read_urdf_bytes(path), file), file)
    files = Files(file)
    files.mark(root, file)
    main = Path(file).resolve()
    files.included.add(str(main))
    folder = Path(file).parent
    expand_includes(root, folder, files)
    attached = expand_attachments(root, folder, files)
    found = {Path(f) for f in files.included}  # every <include>, nested ones too
    found |= {Path(files.of(el)).resolve() for el in root.iter()}  # attached models
    try:
        meshes = read_mesh_assets(root, files, {**read_defaults(root, files), **attached})
    except ModelError:  # a mesh not located: the model's own load reports it
        meshes = None
    if meshes is not None:
        found |= {m.file.resolve() for m in meshes.assets.values()
                  if m.file is not None and m.file.is_file()}
    found.discard(main)
    return tuple(sorted(found))


@dataclass
class _Place:
    """Where an MJCF body's frame lives in our model: our body, and the pose in it."""

    body: int
    X: Array  # MJCF body frame in our body frame
    cls: str


@dataclass
class _Out:
    names: list[str] = field(default_factory=list)
    parts: list[list[Part]] = field(default_factory=list)
    links: list[list[str]] = field(default_factory=list)
    joints: list[Joint] = field(default_factory=list)
    frames: list[Frame] = field(default_factory=list)
    armature: list[float] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)

    def new_body(self, name: str) -> int:
        self.names.append(name)
        self.parts.append([])
        self.links.append([])
        return len(self.names) - 1


class _Builder:
    def __init__(self, root: ET.Element, files: Files, gravity: Sequence[float] | None,
                 quat_to_matrix: Callable[[Array], Array] | None = None,
                 attached: Classes | None = None, *,
                 package_paths: Mapping[str, Path] | None = None,
                 mesh_inertia: MeshInertiaFn | None = None):
        self.root, self.files, self.file = root, files, files.main
        self.out = _Out()
        self.body_ids = 0
        self.joint_ids = 0
        self.floating = False
        self.synthetic: set[int] = set()  # our bodies made for a free joint's slides
        self.classes: Classes = {**read_defaults(root, files), **(attached or {})}
        self.out.findings += check_sections(root, files, self.classes)
        check_refusals(root, files, self.classes)
        self.compiler: Compiler = read_compiler(
            [raw(el, files, "<compiler>") for el in root.findall("compiler")])
        if quat_to_matrix is not None:
            self.compiler = dataclasses.replace(self.compiler, quat_to_matrix=quat_to_matrix)
        bounded = self.compiler.boundmass > 0 or self.compiler.boundinertia > 0
        if bounded and self.compiler.settotalmass > 0:
            # the order MuJoCo applies the two in is not measured here
            raise ModelError("<compiler boundmass/boundinertia> together with settotalmass "
                             "is not supported", file=self.file, element="<compiler>",
                             value=self.compiler.settotalmass)
        if self.compiler.alignfree:
            raise ModelError("<compiler alignfree='true'> is not supported (it moves the "
                             "free body's frame to its inertial frame)", file=self.file,
                             element="<compiler>", value="true")
        self.gravity = read_gravity(root, files) if gravity is None else gravity
        self.meshes = read_mesh_assets(root, files, self.classes, package_paths,
                                       compute=mesh_inertia)
        self.mjcf_mass: list[tuple[int, int]] = []  # (our body, index of its part) per body
        # the file's body and joint names: what generated and forest names must avoid
        self.taken = {e.get("name") for w in root.findall("worldbody") for e in w.iter()
                      if e.tag in ("body", "joint", "freejoint") and e.get("name")}

    def _generated(self, kind: str, mj_id: int) -> str:
        return generated_name(kind, mj_id, self.taken)

    # --- the tree -------------------------------------------------------------------
    def build(self) -> Robot:
        worlds = self.root.findall("worldbody")
        top = [b for w in worlds for b in self._children(w, np.eye(4), DEFAULT_CLASS, "body")]
        free = [(el, T, c) for el, T, c in top if self._free_joint(el, c) is not None]
        top_free = {id(self._free_joint(el, c)) for el, _, c in free}
        # One pass over the tree (a body's subtree is not scanned again per body: a
        # 10,000-body chain would cost 10⁸ steps).
        for w in worlds:
            for j in w.iter():
                if j.tag not in ("joint", "freejoint") or id(j) in top_free:
                    continue
                if self._joint_type(j) == "free":
                    raise ModelError("a free joint must be in a body directly under "
                                     "<worldbody>", file=self.files.of(j),
                                     element=name_of(j), value=j.get("name"))
        free_ids = {id(el) for el, _, _ in free}
        others_move = any(j.tag in ("joint", "freejoint") for el, _, _ in top
                          if id(el) not in free_ids for j in el.iter())
        # One free body and nothing else moving: the floating base, as ever. Otherwise
        # the model is a forest under the fixed world: each free joint a chain of three
        # world slides and a ball (mtr_dyn.model.forest).
        self.floating = len(free) == 1 and not others_move
        world = _Place(-1, np.eye(4), DEFAULT_CLASS)
        if not self.floating:
            world = _Place(self.out.new_body("world"), np.eye(4), DEFAULT_CLASS)
            self.out.frames.append(Frame("world", 0, np.eye(4)))
            for w in worlds:
                self._sites(w, world, np.eye(4), DEFAULT_CLASS)
        self.body_ids = 1
        for el, T, cls in top:
            if self.floating and id(el) not in free_ids:
                self._static_body(el, cls)
            else:
                self._body(el, T, cls, world, top_level=True)
        return self._robot()

    def _children(
        self, el: ET.Element, T: Array, cls: str, tag: str
    ) -> list[tuple[ET.Element, Array, str]]:
        """The ``tag`` children of ``el``, looking through ``<frame>`` elements (their
        pose and childclass applied): (element, pose of the frame in el, class), in
        document order. Iterative: frames nest as deep as includes make them."""
        found = []
        stack = [(iter(el), T, cls)]
        while stack:
            children, T, cls = stack[-1]
            child = next(children, None)
            if child is None:
                stack.pop()
            elif child.tag == tag:
                found.append((child, T, cls))
            elif child.tag == "frame":
                a = raw(child, self.files, name_of(child))
                sub = child.get("childclass", cls)
                if sub not in self.classes:
                    raise a.error(f"childclass={sub!r} names no <default class>",
                                  "childclass", sub)
                stack.append((iter(child), T @ pose(a, self.compiler), sub))
        return found

    def _joint_type(self, el: ET.Element, cls: str = DEFAULT_CLASS) -> str:
        if el.tag == "freejoint":
            return "free"
        own = el.get("class", cls)
        default = self.classes.get(own, {}).get("joint", {}).get("type", ("hinge", ""))[0]
        return el.get("type", default)

    def _free_joint(self, el: ET.Element, cls: str) -> ET.Element | None:
        sub = el.get("childclass", cls)
        for j in list(el.findall("joint")) + list(el.findall("freejoint")):
            if self._joint_type(j, sub) == "free":
                return j
        return None

    def _static_body(self, el: ET.Element, cls: str) -> None:
        """A body under the world beside a floating base (nothing in it moves: else the
        model is a forest): dropped."""
        n = sum(1 for _ in el.iter("body"))
        self.body_ids += n
        self.out.findings.append(Finding(
            "static_body_dropped", el.get("name"),
            f"{n} bodies welded to the world beside the floating base are not in the model "
            "(they do not move and add nothing to D, C or g)"))

    def _body(self, el: ET.Element, T_in_parent: Array, cls: str, parent: _Place,
              top_level: bool = False) -> None:
        """Add MJCF body ``el`` (pose ``T_in_parent`` of its enclosing frame) and its
        subtree, iteratively (a chain may be any length)."""
        stack = [(el, T_in_parent, cls, parent, top_level)]
        while stack:
            el, T_frame, cls, parent, top_level = stack.pop()
            place = self._one_body(el, T_frame, cls, parent, top_level)
            children = self._children(el, _I4, place.cls, "body")
            for child, T, c in reversed(children):
                stack.append((child, T, c, place, False))

    def _one_body(self, el: ET.Element, T_frame: Array, cls: str, parent: _Place,
                  top_level: bool) -> _Place:
        body_id = self.body_ids
        self.body_ids += 1
        name = el.get("name") or self._generated("body", body_id)
        where = f"<body name={name!r}>"
        a = raw(el, self.files, where)
        sub = el.get("childclass", cls)
        if sub not in self.classes:
            raise a.error(f"childclass={sub!r} names no <default class>", "childclass", sub)
        if a.get("gravcomp") not in (None, "0"):
            self.out.findings.append(Finding(
                "ignored_gravcomp", name, f"gravcomp={a.get('gravcomp')!r}: a passive force, "
                "not part of g"))
        for j, _, _ in self._children(el, _I4, sub, "joint"):
            if j not in el:
                raise ModelError("a <joint> inside a <frame> is not supported",
                                 file=self.files.of(j), element=f"{where}/<frame>/{name_of(j)}")
        T0 = parent.X @ T_frame @ pose(a, self.compiler)
        joints = [j for j in el if j.tag in ("joint", "freejoint")]
        if not joints:
            our, X = parent.body, T0
        else:
            our, X = self._joints(joints, name, where, sub, parent, T0, top_level)
        self.out.frames.append(Frame(name, our, X))
        self.out.links[our].append(name)
        welded = our == 0 and not self.floating
        part = self._welded_mass(el, sub, where, name) if welded else self._mass(el, sub, where)
        if self.compiler.boundmass > 0 or self.compiler.boundinertia > 0:
            part = self._bounded(part, a, T_frame)
        if part is not None:
            R, p = X[:3, :3], X[:3, 3]
            self.out.parts[our].append(
                Part(part.mass, R @ part.com + p, rotated(R, part.inertia)))
            self.mjcf_mass.append((our, len(self.out.parts[our]) - 1))
        self._sites(el, _Place(our, X, sub), _I4, sub, where)
        return _Place(our, X, sub)

    def _joints(self, joints: list[ET.Element], name: str, where: str, cls: str,
                parent: _Place, T0: Array, top_level: bool) -> tuple[int, Array]:
        """Our bodies for the joints of one MJCF body: (last body, MJCF frame in it)."""
        pre, offset = T0, np.zeros(3)
        our = parent.body
        for k, jel in enumerate(joints):
            joint_id = self.joint_ids
            self.joint_ids += 1
            jname = jel.get("name") or self._generated("joint", joint_id)
            jwhere = f"{where}/<{jel.tag} name={jname!r}>"
            kind = self._joint_type(jel, cls)
            if kind not in JOINT_TYPES:
                ja = resolve(jel, cls, self.classes, self.files, jwhere)
                raise ja.error(f"type={kind!r} is not one of {', '.join(JOINT_TYPES)}",
                               "type", kind)
            if kind == "free":
                return self._free(jel, jname, jwhere, cls, joints, top_level, name)
            if kind in ("hinge", "ball") and any(j.kind == "ball" for j in self.out.joints[
                    len(self.out.joints) - k:]):
                raise ModelError(f"{kind} joint {jname!r} follows a ball joint in one body "
                                 "(MuJoCo refuses a rotation after a ball)",
                                 file=self.files.of(jel), element=jwhere, value=kind)
            a = resolve(jel, cls, self.classes, self.files, jwhere)
            if kind == "ball" and "ball" not in MOVABLE_KINDS:
                raise a.error("ball joints are not supported by this model version", "type",
                              kind)
            axis = np.zeros(3) if kind == "ball" else _unit_axis(a)
            placement, offset = self._joint_frame(a, kind, axis, pre, offset)
            body_name = name if k == len(joints) - 1 else f"{name}__{jname}"
            child = self.out.new_body(body_name)
            lower, upper = self._range(a, kind, jname, name)
            self._springdamper(a, jname, name)
            self.out.joints.append(Joint(
                jname, _KIND[kind], our, child, placement, axis,  # type: ignore[arg-type]
                lower, upper, effort=self._effort(a), damping=a.nonnegative("damping", 0.0),
                friction=a.nonnegative("frictionloss", 0.0)))
            self.out.armature += [a.nonnegative("armature", 0.0)] * (3 if kind == "ball" else 1)
            if k < len(joints) - 1:
                self.out.frames.append(Frame(body_name, child, np.eye(4)))
            our, pre = child, np.eye(4)
        return our, transform(np.eye(3), -offset)

    def _joint_frame(self, a: Attrs, kind: str, axis: Array, pre: Array, offset: Array
                     ) -> tuple[Array, Array]:
        """The placement of a joint and the new offset of our body frame from the MJCF one.

        MuJoCo moves the body by ``Trans(p) Rot(axis, q - ref) Trans(-p)`` (hinge) or
        ``Trans(axis (q - ref))`` (slide), in body coordinates; our joint frame origin
        must lie on the axis, and q = qpos needs the ``-ref`` in the placement.
        """
        p = a.floats("pos", 3, [0, 0, 0])
        if kind == "ball":
            return pre @ transform(np.eye(3), p - offset), p
        ref = a.scalar("ref", 0.0)
        if kind == "slide":
            return pre @ transform(np.eye(3), -axis * ref), offset
        foot = p - np.dot(p, axis) * axis
        R = matrix_from_axis_angle(axis, -self.compiler.angle(ref))
        return pre @ transform(R, foot - offset), foot

    def _free(self, jel: ET.Element, jname: str, jwhere: str, cls: str,
              joints: list[ET.Element], top_level: bool, name: str) -> tuple[int, Array]:
        if len(joints) > 1 or not top_level:
            raise ModelError("a free joint must be the only joint of a body directly under "
                             "<worldbody>", file=self.files.of(jel), element=jwhere, value=jname)
        if jel.tag == "freejoint":
            a = raw(jel, self.files, jwhere)  # <freejoint> takes no defaults (MuJoCo)
            armature = damping = 0.0
        else:
            a = resolve(jel, cls, self.classes, self.files, jwhere)
            armature = a.nonnegative("armature", 0.0)
            damping = a.nonnegative("damping", 0.0)
        if a.get("align") not in (None, "false", "auto"):
            raise a.error("align='true' is not supported (it moves the free body's frame "
                          "to its inertial frame)", "align", a.get("align"))
        if damping:
            self.out.findings.append(Finding("ignored_free_damping", name,
                                             f"free joint {jname!r} damping={damping!r}"))
        if self.floating:
            self.out.armature[:0] = [armature] * 6
            return self.out.new_body(name), np.eye(4)
        return self._free_chain(jname, name, armature), np.eye(4)

    def _free_chain(self, jname: str, name: str, armature: float) -> int:
        """A free joint in a forest: slides along the world x, y, z (massless bodies),
        then a ball at the body origin (:mod:`mtr_dyn.model.forest`). q = MuJoCo's qpos
        with the quaternion as (x, y, z, w), v = its qvel. Returns the free body."""
        chain = free_chain_names(jname, name, self.taken)
        our = 0  # the fixed world: a free joint is directly under it
        for axis, jn, bn in zip(np.eye(3), chain.slides, chain.slide_bodies, strict=True):
            child = self.out.new_body(bn)
            self.out.joints.append(Joint(jn, "prismatic", our, child, np.eye(4), axis))
            self.out.frames.append(Frame(bn, child, np.eye(4)))
            self.synthetic.add(child)
            our = child
        body = self.out.new_body(name)
        self.out.joints.append(Joint(jname, "ball", our, body, np.eye(4), np.zeros(3)))
        self.out.armature += [armature] * 6  # MuJoCo's dof_armature on all six dofs
        return body

    def _springdamper(self, a: Attrs, jname: str, body: str) -> None:
        """``springdamper="timeconst dampratio"``, both positive: MuJoCo replaces the
        joint's stiffness and damping by values made from the joint's inertia at qpos0.
        Neither enters D, C, g or q̈, so ours keeps the ``damping`` attribute as written
        and says so (the joint's damping differs from MuJoCo's ``dof_damping``)."""
        if a.get("springdamper") is None:
            return
        tc, ratio = a.floats("springdamper", 2, [0, 0])
        if tc > 0 and ratio > 0:
            self.out.findings.append(Finding(
                "ignored_springdamper", body, f"joint {jname!r} springdamper="
                f"{a.get('springdamper')!r}: MuJoCo derives its stiffness and damping from "
                "the joint's inertia at qpos0; ours keeps damping as written (no compared "
                "quantity uses either)"))

    def _range(self, a: Attrs, kind: str, jname: str, body: str) -> tuple[float, float]:
        limited = a.choice("limited", "auto", ("true", "false", "auto"))
        has_range = a.get("range") is not None
        if limited == "auto":
            if has_range and not self.compiler.autolimits:
                raise a.error("range given with limited='auto' and <compiler "
                              "autolimits='false'> (MuJoCo refuses this)", "range", a.get("range"))
            limited = "true" if has_range else "false"
        if limited == "false":
            return -math.inf, math.inf
        lo, hi = a.floats("range", 2, [0, 0])
        if kind == "ball":
            self.out.findings.append(Finding("ignored_ball_range", body,
                                             f"ball joint {jname!r} range={a.get('range')!r}"))
            return -math.inf, math.inf
        if not lo < hi:
            raise a.error(f"range={a.get('range')!r}: a limited joint needs lower < upper",
                          "range", a.get("range"))
        if kind == "hinge":
            lo, hi = self.compiler.angle(lo), self.compiler.angle(hi)
        return float(lo), float(hi)

    def _effort(self, a: Attrs) -> float:
        """The joint's force bound (N m, N): ``actuatorfrcrange``, the bound MuJoCo puts on
        the actuators' force at the joint and where its URDF import writes a URDF
        ``effort``; the larger magnitude of the two ends; inf when not limited.

        As MuJoCo 4.0.1 decides (measured): ``actuatorfrclimited="true"`` needs
        lower < upper (refused otherwise); "auto" with a range needs ``<compiler
        autolimits>`` (refused otherwise) and limits only a range with lower < upper
        (an empty or inverted one leaves the joint unlimited, silently)."""
        limited = a.choice("actuatorfrclimited", "auto", ("true", "false", "auto"))
        text = a.get("actuatorfrcrange")
        if limited == "false" or (limited == "auto" and text is None):
            return math.inf
        if limited == "auto" and not self.compiler.autolimits:
            raise a.error("joint has `actuatorfrcrange` but not `actuatorfrclimited` "
                          "with <compiler autolimits='false'> (MuJoCo refuses this)",
                          "actuatorfrcrange", text)
        lo, hi = a.floats("actuatorfrcrange", 2, [0, 0])
        if not lo < hi:
            if limited == "true":
                raise a.error(f"actuatorfrcrange={text!r}: actuatorfrclimited='true' needs "
                              "lower < upper (MuJoCo refuses this)", "actuatorfrcrange", text)
            return math.inf
        return float(max(abs(lo), abs(hi)))

    def _mass(self, el: ET.Element, cls: str, where: str) -> Part | None:
        """The MJCF body's own mass, centre and inertia in its frame (None: nothing)."""
        mode = self.compiler.inertiafromgeom
        inert = el.find("inertial")
        if inert is not None and mode != "true":
            part = inertial(raw(inert, self.files, f"{where}/<inertial>"), self.compiler)
            return self._balanced(
                _combined([(part.mass, part.com, part.inertia)], self.files.of(el), where))
        if mode == "false":
            return None
        parts = []
        for k, (g, T, c) in enumerate(self._children(el, _I4, cls, "geom")):
            gname = g.get("name")
            gwhere = f"{where}/<geom {'name=' + repr(gname) if gname else f'#{k}'}>"
            part = geom_part(resolve(g, c, self.classes, self.files, gwhere), self.compiler,
                             self.meshes)
            if part is not None:
                R, p = T[:3, :3], T[:3, 3]
                parts.append((part.mass, R @ part.com + p, rotated(R, part.inertia)))
        if not parts:
            return None
        one = [Part(*parts[0])] if len(parts) == 1 else []
        total = _combined(parts, self.files.of(el), where, one)
        if len(parts) > 1:  # MuJoCo keeps the sum in the principal frame its Jacobi finds
            total = Part(total.mass, total.com, mujoco_principal_tensor(total.inertia))
        return self._balanced(total)

    def _bounded(self, part: Part | None, a: Attrs, T_frame: Array) -> Part:
        """``<compiler boundmass boundinertia>``: every body's mass at least ``boundmass``
        and each principal moment at least ``boundinertia`` (MuJoCo's rule, measured with
        4.0.1). A body with no mass of its own gets both at MuJoCo's inertial frame for
        it, which is the body's own ``pos`` and orientation read in the body frame (a
        quirk, measured: ipos = pos, iquat = quat)."""
        lo_m, lo_i = self.compiler.boundmass, self.compiler.boundinertia
        if part is None:
            if not np.array_equal(T_frame, _I4):
                raise a.error("boundmass on a massless body inside a <frame> is not "
                              "supported (where MuJoCo puts its mass is not measured)")
            part = Part(0.0, a.floats("pos", 3, [0, 0, 0]), np.zeros((3, 3)))
        moments, axes = np.linalg.eigh(part.inertia)
        inertia = part.inertia
        if moments.min() < lo_i:
            inertia = axes @ np.diag(np.maximum(moments, lo_i)) @ axes.T
            inertia = 0.5 * (inertia + inertia.T)
        return Part(max(part.mass, lo_m), part.com, inertia)

    def _balanced(self, part: Part) -> Part:
        """``<compiler balanceinertia="true">``: principal moments with ``I_a + I_b < I_c``
        become their mean ``tr(I)/3`` (MuJoCo's rule, strict: equality is kept; measured
        with MuJoCo 4.0.1, diaginertia 1 1 2+1e-14 is balanced, 1 1 2 is not)."""
        if not self.compiler.balanceinertia:
            return part
        moments = np.linalg.eigvalsh(part.inertia)
        if moments[0] + moments[1] < moments[2]:
            return Part(part.mass, part.com, np.eye(3) * float(np.trace(part.inertia)) / 3.0)
        return part

    def _welded_mass(self, el: ET.Element, cls: str, where: str, name: str) -> Part | None:
        """A body welded to the world: its inertia cannot enter D, C or g, so a mesh that
        cannot be read or weighed there is left out with a finding (what MuJoCo refuses
        for other reasons is still refused)."""
        try:
            return self._mass(el, cls, where)
        except MeshError as exc:
            if self.compiler.settotalmass > 0:
                raise  # MuJoCo's total counts it
            self.out.findings.append(Finding(
                "welded_inertia_skipped", name, f"body {name!r} is welded to the world, so "
                f"its inertia is not needed and was not computed ({exc})"))
            return None

    def _sites(self, el: ET.Element, place: _Place, T: Array, cls: str,
               where: str = "<worldbody>") -> None:
        for s, Ts, c in self._children(el, T, cls, "site"):
            sname = s.get("name")
            if not sname:
                continue  # an unnamed site cannot be looked up
            a = resolve(s, c, self.classes, self.files, f"{where}/<site name={sname!r}>")
            # fromto: the frame at the middle, z along the segment (as for a capsule)
            T = geom_frame(a, "capsule", self.compiler)[0] if a.get("fromto") else pose(
                a, self.compiler)
            self.out.frames.append(Frame(sname, place.body, place.X @ Ts @ T))

    # --- the Robot --------------------------------------------------------------------
    def _robot(self) -> Robot:
        out = self.out
        for row, extra in actuator_armature(self.root, self.files, self.classes, out.joints,
                                            self.floating):
            out.armature[row] += extra
        if self.compiler.settotalmass > 0:
            if any(f.kind == "static_body_dropped" for f in out.findings):
                # MuJoCo's total counts the dropped bodies, whose mass is not computed
                raise ModelError("settotalmass with bodies welded to the world beside a "
                                 "floating base is not supported", file=self.file,
                                 element="<compiler>", value=self.compiler.settotalmass)
            self._scale_mass(self.compiler.settotalmass)
        for kind, names in (("joint", [j.name for j in out.joints]), ("body", out.names)):
            dup = sorted(n for n, k in Counter(names).items() if k > 1)  # linear
            if dup:
                raise ModelError(f"duplicate {kind} names {dup!r} (MuJoCo refuses them; "
                                 "joints are matched by name)", file=self.file,
                                 element=f"<{kind} name={dup[0]!r}>", value=dup)
        bodies, seen = [], set()
        for b, name in enumerate(out.names):
            total = _combined([(p.mass, p.com, p.inertia) for p in out.parts[b]], self.file,
                              f"<body name={name!r}>", out.parts[b])
            mass, com, inertia = total.mass, total.com, total.inertia
            moving = b > 0 or self.floating
            if moving and mass <= 0.0 and "__" not in name and b not in self.synthetic:
                out.findings.append(Finding("massless_moving_body", name,
                                            f"moving body {name!r} has zero mass"))
            elif moving and mass > 0.0:
                out.findings.extend(inertia_findings(name, mass, inertia))
            bodies.append(Body(name, mass, com, inertia, tuple(out.links[b])))
        # A body's own frame wins over a site of the same name wherever the site stands
        # (a parent's site comes first in document order: rodent's toe_L, CMU's lwrist),
        # as MuJoCo's name lookup of a body finds the body; else the first frame wins.
        own = {}
        for i, f in enumerate(out.frames):
            if f.name == out.names[f.body]:
                own.setdefault(f.name, i)
        frames = []
        for i, f in enumerate(out.frames):
            body_frame = own.get(f.name)
            if f.name in seen or (body_frame is not None and body_frame != i):
                why = " (the body of that name keeps it)" if body_frame is not None else ""
                out.findings.append(Finding(
                    "duplicate_frame_name", f.name,
                    f"a second frame named {f.name!r} is not kept{why}"))
                continue
            seen.add(f.name)
            frames.append(f)
        if not out.joints and not self.floating:
            raise ModelError("the model has no joint (nothing moves)", file=self.file,
                             element="<worldbody>")
        name = self.root.get("model") or Path(self.file).stem
        return Robot(name=name, bodies=tuple(bodies), joints=tuple(out.joints),
                     floating_base=self.floating, frames=tuple(frames),
                     gravity=self.gravity,  # type: ignore[arg-type]  # checked by Robot
                     armature=np.array(out.armature), findings=tuple(out.findings),
                     source=self.file)

    def _scale_mass(self, total: float) -> None:
        """``<compiler settotalmass>``: every body's mass and inertia times one factor."""
        current = sum(self.out.parts[b][i].mass for b, i in self.mjcf_mass)
        if current <= 0.0:
            raise ModelError("settotalmass on a model with no mass", file=self.file,
                             element="<compiler>", value=total)
        s = total / current
        for b, i in self.mjcf_mass:
            p = self.out.parts[b][i]
            self.out.parts[b][i] = Part(p.mass * s, p.com, p.inertia * s)


def _unit_axis(a: Attrs) -> Array:
    axis = a.floats("axis", 3, [0, 0, 1])
    norm = float(np.linalg.norm(axis))
    if norm < MIN_NORM:
        raise a.error(f"axis={a.get('axis')!r} has zero length", "axis", a.get("axis"))
    return axis / norm


def _combined(parts: list[tuple[float, Array, Array]], file: str, where: str,
              same: Sequence[Part] = ()) -> Part:
    """The parts' sum (``inertia.combine``), refused when it overflows. ``same``: the
    parts as Part objects, when one part is its own sum (no combine: the cost of a
    long chain)."""
    with np.errstate(over="ignore", invalid="ignore"):
        if len(same) == 1 and same[0].mass > 0.0:
            mass, com, inertia = same[0].mass, same[0].com, same[0].inertia
        else:
            mass, com, inertia = combine(parts)
    ok = math.isfinite(mass) and np.all(np.isfinite(com)) and np.all(np.isfinite(inertia))
    if not ok or mass > MAX_INERTIAL or np.max(np.abs(inertia), initial=0.0) > MAX_INERTIAL:
        raise ModelError(
            f"the mass or inertia overflows (|value| > {MAX_INERTIAL:g}: masses, inertias "
            "or lengths are too large for the dynamics)", file=file, element=where,
            value=mass)
    return Part(mass, com, inertia)
