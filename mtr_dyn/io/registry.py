"""Registry of the standard robots: the models shipped by ``example-robot-data``.

Each record says what an engine needs to rebuild the robot the way
``example_robot_data.load(name)`` does, without running the loader (the loaders
read meshes and collision geometry, which takes seconds per robot):

* where the description files are (URDF, or SDF for Cassie) and the SRDF;
* whether a free-flyer root joint is added;
* which SRDF posture the loader uses as ``q0``;
* whether rotor parameters (armature) are read from the SRDF;
* what a loader class does to the model after loading (``notes`` and the
  structured fields ``root_joint_rotation`` and ``keep_joints_below``).

:func:`loader_steps` says in words what each loader does beyond parsing the URDF,
:func:`changes_model` whether that changes the model, and :func:`as_loaded_model`
builds our model the loader's way (the "as loaded" rows of the check).

The joint counts and the root link are read from the URDF text with
``defusedxml``; nothing here imports Pinocchio or MuJoCo.  The package
``example_robot_data`` (extra ``engines``) is imported lazily, only to read its
``ROBOTS`` table and the class attributes of its loaders.
"""

from __future__ import annotations

import functools
import importlib
import importlib.metadata
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import defusedxml.ElementTree as ET

from mtr_dyn.errors import ModelError, MtrDynError
from mtr_dyn.io.srdf import has_rotor_params, srdf_armature

__all__ = [
    "RobotDataMissingError",
    "RobotRecord",
    "UnknownRobotError",
    "as_loaded_model",
    "changes_model",
    "load",
    "loader_joint_order",
    "loader_steps",
    "robot_data_version",
    "robot_record",
    "srdf_armature",
    "standard_robots",
]

_INSTALL_HINT = "install the engines extra: pip install 'mtr_dyn[engines]'"

# Rotation the human loader forces on its free-flyer joint placement
# (example_robot_data.human.HumanLoader.freeflyer_ori): +90 degrees about x.
_HUMAN_ROOT_ROTATION = ((1.0, 0.0, 0.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0))

# Loader-specific behaviour read from the loader classes of
# example-robot-data-loaders 5.0.0 (robots_loader.py, talos.py, panda.py,
# human.py).  Keyed by the robot name in ``example_robot_data.ROBOTS``.
_NOTES: dict[str, tuple[str, ...]] = {
    "ur3": (
        "ROBOTS['ur3'] is UR5Loader, so example_robot_data.load('ur3') returns the UR5 "
        "(ur5_robot.urdf), not the UR3; this record follows the loader",
    ),
    "human": (
        "HumanLoader sets the free-flyer joint placement rotation to Rx(+90 deg) "
        "(see root_joint_rotation); no scaling with the default height/weight",
    ),
    "talos_legs": (
        "TalosLegsLoader rebuilds the model keeping only joints with id < 14 "
        "(universe, root_joint, 12 leg joints); bodies of removed joints are dropped, "
        "not merged, so the upper body mass is missing; rotor parameters are then "
        "re-read from the SRDF; it copies the frames with addFrame, which appends each "
        "fixed-joint frame's inertia to its joint again (the 'as loaded' row measures it)",
    ),
    "panda_collision": (
        "PandaLoaderCollision resets q0 to pinocchio.neutral and srdf_path to None after "
        "loading; only collision geometry changes (cylinders to capsules), not dynamics",
    ),
    "cassie": (
        "SDF model with closed kinematic loops: root link 'pelvis' and parent guidance; "
        "Pinocchio's URDF parser cannot read it",
    ),
}

# SRDF files that carry <rotor_params> the loader ignores (has_rotor_parameters False).
_IGNORED_ROTOR_NOTE = (
    "SRDF has <rotor_params> but the loader does not read them (has_rotor_parameters "
    "is False), so example_robot_data's model has zero armature"
)


class RobotDataMissingError(MtrDynError, ImportError):
    """``example_robot_data`` is not installed (it comes with the ``engines`` extra)."""


class UnknownRobotError(MtrDynError, ValueError):
    """A robot name that is not in the registry; the message lists the valid names."""


@dataclass(frozen=True, slots=True)
class RobotRecord:
    """One standard robot, as ``example_robot_data.load(name)`` would build it.

    Attributes:
        name: Key in ``example_robot_data.ROBOTS``.
        loader: Name of the loader class.
        urdf_path: Absolute path of the URDF, or None for SDF models.
        sdf_path: Absolute path of the SDF, or None for URDF models.
        srdf_path: Absolute path of the SRDF the loader reads, or None.
        package_dir: Directory to pass as Pinocchio ``package_dirs`` (for meshes).
        free_flyer: True when the loader adds a ``JointModelFreeFlyer`` root joint.
        ref_posture: SRDF group state used as ``q0``; None means ``neutral``.
        has_rotor_parameters: True when the loader reads armature from the SRDF.
        root_joint_rotation: Row-major 3x3 rotation the loader imposes on the root
            joint placement (``R_parent_joint``), or None.
        keep_joints_below: The loader keeps only joints with id below this, or None.
        n_revolute: URDF joints of type ``revolute``.
        n_continuous: URDF joints of type ``continuous``.
        n_prismatic: URDF joints of type ``prismatic``.
        n_fixed: URDF joints of type ``fixed``.
        n_other: URDF joints of any other type (floating, planar).
        mimic_joints: Movable URDF joints carrying a ``<mimic>`` element.  Pinocchio's
            URDF parser (``mimic=False``, what the loaders use) and hence
            example_robot_data make them independent joints.
        root_link: Name of the URDF link that is nobody's child (e.g. ``world``).
        notes: Loader tweaks that change the model, in words.
    """

    name: str
    loader: str
    urdf_path: Path | None
    sdf_path: Path | None
    srdf_path: Path | None
    package_dir: Path
    free_flyer: bool
    ref_posture: str | None
    has_rotor_parameters: bool
    root_joint_rotation: tuple[tuple[float, float, float], ...] | None = None
    keep_joints_below: int | None = None
    n_revolute: int = 0
    n_continuous: int = 0
    n_prismatic: int = 0
    n_fixed: int = 0
    n_other: int = 0
    mimic_joints: tuple[str, ...] = ()
    root_link: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def has_mimic(self) -> bool:
        """True when the URDF has at least one mimic joint."""
        return bool(self.mimic_joints)

    @property
    def description_path(self) -> Path:
        """The URDF or SDF file, whichever the loader reads."""
        path = self.urdf_path or self.sdf_path
        assert path is not None
        return path


def _import_robot_data() -> Any:
    try:
        return importlib.import_module("example_robot_data")
    except ImportError as exc:
        raise RobotDataMissingError(
            f"the robot registry needs the package example_robot_data ({exc}); {_INSTALL_HINT}"
        ) from exc


def robot_data_version() -> str:
    """Version of ``example-robot-data-loaders``, which defines the registry.

    It pins ``example-robot-data`` (the URDF/SRDF files) to the same version.
    """
    for dist in ("example-robot-data-loaders", "example-robot-data"):
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            continue
    raise RobotDataMissingError(f"example-robot-data is not installed; {_INSTALL_HINT}")


def _model_dir(erd: Any, subpath: str) -> Path:
    # The loaders resolve files with getModelPath, searching sys.path; reuse it.
    try:
        return Path(erd.getModelPath(subpath)).resolve()
    except OSError as exc:
        raise RobotDataMissingError(
            f"example_robot_data is installed but its model files are missing: {exc}"
        ) from exc


def _scan_urdf(path: Path) -> dict[str, Any]:
    """Counts joint types, lists mimic joints and finds the root link of a URDF."""
    root = ET.parse(path).getroot()
    counts = {"revolute": 0, "continuous": 0, "prismatic": 0, "fixed": 0}
    other = 0
    mimic: list[str] = []
    children: set[str] = set()
    for joint in root.iter("joint"):
        kind = joint.get("type")
        if kind is None:  # <joint> inside <transmission> has no type
            continue
        if kind in counts:
            counts[kind] += 1
        else:
            other += 1
        # Some URDFs (Talos grippers) put <mimic> on fixed joints, where it does nothing.
        if kind != "fixed" and joint.find("mimic") is not None:
            mimic.append(joint.get("name", ""))
        child = joint.find("child")
        if child is not None:
            children.add(child.get("link", ""))
    links = [link.get("name", "") for link in root.findall("link")]
    roots = [name for name in links if name not in children]
    return {
        "n_revolute": counts["revolute"],
        "n_continuous": counts["continuous"],
        "n_prismatic": counts["prismatic"],
        "n_fixed": counts["fixed"],
        "n_other": other,
        "mimic_joints": tuple(mimic),
        "root_link": roots[0] if len(roots) == 1 else None,
    }


def _record(erd: Any, name: str, cls: type) -> RobotRecord:
    urdf_name = getattr(cls, "urdf_filename", "")
    sdf_name = getattr(cls, "sdf_filename", "")
    if urdf_name:
        sub = f"{cls.path}/{cls.urdf_subpath}/{urdf_name}"
    else:
        sub = f"{cls.path}/{cls.sdf_subpath}/{sdf_name}"
    model_dir = _model_dir(erd, sub)
    description = model_dir / sub
    srdf_name = getattr(cls, "srdf_filename", "")
    srdf = model_dir / cls.path / cls.srdf_subpath / srdf_name if srdf_name else None

    notes = list(_NOTES.get(name, ()))
    has_rotor = bool(cls.has_rotor_parameters) and srdf is not None
    if srdf is not None and not has_rotor and has_rotor_params(srdf):
        notes.append(_IGNORED_ROTOR_NOTE)
    ref_posture = cls.ref_posture if srdf is not None else None

    scan = _scan_urdf(description) if urdf_name else {}
    return RobotRecord(
        name=name,
        loader=cls.__name__,
        urdf_path=description if urdf_name else None,
        sdf_path=None if urdf_name else description,
        srdf_path=None if name == "panda_collision" else srdf,
        package_dir=(model_dir / "../..").resolve(),
        free_flyer=bool(cls.free_flyer),
        ref_posture=None if name == "panda_collision" else ref_posture,
        has_rotor_parameters=has_rotor,
        root_joint_rotation=_HUMAN_ROOT_ROTATION if name == "human" else None,
        keep_joints_below=14 if name == "talos_legs" else None,
        notes=tuple(notes),
        **scan,
    )


@functools.cache
def _record_of(name: str) -> RobotRecord:
    """The record of the robot ``name`` of ``example_robot_data.ROBOTS``, built once:
    one robot's record scans one URDF, not the registry's 70 (0.4 s of a
    ``check --robot panda``)."""
    erd = _import_robot_data()
    return _record(erd, name, erd.ROBOTS[name])


@functools.cache
def standard_robots() -> tuple[RobotRecord, ...]:
    """All robots of ``example_robot_data.ROBOTS``, sorted by name.

    Raises:
        RobotDataMissingError: ``example_robot_data`` is not installed.
    """
    erd = _import_robot_data()
    return tuple(_record_of(name) for name in sorted(erd.ROBOTS))


def robot_record(name: str) -> RobotRecord:
    """The record of one standard robot.

    Raises:
        UnknownRobotError: ``name`` is not a standard robot (a ValueError); the message
            lists the valid names.
    """
    erd = _import_robot_data()
    if isinstance(name, str) and name in erd.ROBOTS:
        return _record_of(name)
    names = sorted(erd.ROBOTS)
    raise UnknownRobotError(
        f"unknown robot {name!r}{_suggestion(name, names)}; expected one of: {', '.join(names)}"
    )


def _suggestion(name: str, names: list[str]) -> str:
    """``"; did you mean 'panda'?"`` for a near miss (case and close spellings), or ''."""
    import difflib

    lowered = {n.lower(): n for n in names}
    close = [lowered[name.lower()]] if name.lower() in lowered else []
    close += [n for n in difflib.get_close_matches(name, names, n=3, cutoff=0.6) if n not in close]
    if not close:
        return ""
    return "; did you mean " + " or ".join(repr(n) for n in close[:3]) + "?"


def load(name: str, *, floating_base: bool | None = None) -> Any:
    """A standard robot of example-robot-data as our :class:`~mtr_dyn.model.robot.Robot`.

    Built the way ``example_robot_data.load(name)`` builds its Pinocchio model from the
    same files: the URDF, a free-flyer root when the loader adds one (``floating_base``
    overrides it), and the SRDF armature (``rotor inertia · gear ratio²``) when the
    loader reads rotor parameters. Loader steps that reduce or rotate the model are not
    applied here (they are listed in ``robot_record(name).notes``); :func:`as_loaded_model`
    applies them too.

    Raises:
        UnknownRobotError: not a standard robot (the message suggests close names).
        ModelError: the robot has no URDF (cassie ships only an SDF).
    """
    from mtr_dyn.io.urdf import load_urdf

    record = robot_record(name)
    if record.urdf_path is None:
        raise ModelError(
            f"robot {name!r} ships only an SDF ({record.sdf_path}); mtr_dyn reads URDF",
            file=str(record.sdf_path),
        )
    fb = record.free_flyer if floating_base is None else floating_base
    armature = None
    if record.srdf_path is not None and record.has_rotor_parameters:
        probe = load_urdf(record.urdf_path, fb)
        armature = {
            k: v for k, v in srdf_armature(record.srdf_path, probe.joint_names).items() if v
        }
    return load_urdf(record.urdf_path, fb, armature=armature).replace(name=name)


# ------------------------------------------------------------ as loaded --
def loader_steps(record: RobotRecord) -> tuple[str, ...]:
    """What the loader does to the model beyond ``buildModelFromUrdf(urdf)``, in words.

    Read from the loader classes (robots_loader.py, utils.py, talos.py, panda.py,
    human.py of example-robot-data-loaders 5.0.0). Steps that change no dynamics
    (reference postures, collision pairs, capsules) are named where a loader has them.
    """
    steps = []
    if record.free_flyer:
        steps.append("adds a JointModelFreeFlyer root joint")
    if record.has_rotor_parameters:
        steps.append(
            "reads <rotor_params> from the SRDF: armature = rotor inertia x gear ratio^2"
        )
    elif _IGNORED_ROTOR_NOTE in record.notes:
        steps.append("skips the SRDF's <rotor_params> (has_rotor_parameters False): armature 0")
    if record.root_joint_rotation is not None:
        steps.append(f"sets the root joint placement rotation to {record.root_joint_rotation}")
    if record.keep_joints_below is not None:
        steps.append(
            f"rebuilds the model from the joints with id < {record.keep_joints_below}: the "
            "bodies of the other joints are dropped, not merged"
        )
    if record.name == "panda_collision":
        steps.append("resets q0 to neutral and srdf_path to None; cylinders become capsules")
    return tuple(steps)


def changes_model(record: RobotRecord) -> bool:
    """True when the loader's model differs from ``buildModelFromUrdf(urdf)`` in
    structure or dynamics: a free flyer, armature, a root rotation or a reduction.
    Robots with no URDF (cassie) are excluded: there is no model of ours to rebuild."""
    if record.urdf_path is None:
        return False
    return bool(
        record.free_flyer
        or record.has_rotor_parameters
        or record.root_joint_rotation is not None
        or record.keep_joints_below is not None
    )


def loader_joint_order(urdf_path: str | Path) -> tuple[str, ...]:
    """The movable joints of a URDF in Pinocchio's joint-id order.

    Pinocchio's URDF parser walks the tree depth first from the root link; urdfdom
    keeps joints in a map sorted by name, so the children of each link come in the
    order of their joints' names. Fixed joints take no id (their links are merged),
    but their subtrees are walked where they hang.
    """
    root = ET.parse(urdf_path).getroot()
    children: dict[str, list[tuple[str, str, str]]] = {}
    child_links: set[str] = set()
    for joint in root.findall("joint"):
        kind, name = joint.get("type"), joint.get("name", "")
        parent, child = joint.find("parent"), joint.find("child")
        if kind is None or parent is None or child is None:
            continue
        children.setdefault(parent.get("link", ""), []).append((name, kind, child.get("link", "")))
        child_links.add(child.get("link", ""))
    roots = [link.get("name", "") for link in root.findall("link")]
    roots = [n for n in roots if n not in child_links]
    order: list[str] = []
    # Iterative depth-first walk (deep chains must not hit the recursion limit); a
    # link's children are pushed in reverse name order so they pop in name order.
    walk = sorted(children.get(roots[0], []) if roots else [], reverse=True)
    while walk:
        name, kind, child = walk.pop()
        if kind != "fixed":
            order.append(name)
        walk.extend(sorted(children.get(child, []), reverse=True))
    return tuple(order)


def as_loaded_model(name: str) -> Any:
    """Our model of robot ``name`` built the way its loader builds the Pinocchio model.

    :func:`load` (URDF, free flyer, armature read or skipped as the loader does), then:

    * a root joint rotation ``R0`` (human): the loader's world is the root joint's
      parent frame, ``T_world_base = [R0, 0] T(q)``; in that frame's axes q keeps its
      meaning and gravity is ``R0ᵀ g`` (so our world is the root joint's frame);
    * a reduction to the joints with id < N (talos_legs): the other joints and the
      bodies below them are dropped (:func:`mtr_dyn.model.reduction.drop_subtrees`).
    """
    import numpy as np

    from mtr_dyn.model.reduction import drop_subtrees

    record = robot_record(name)
    robot = load(name)
    if record.root_joint_rotation is not None:
        R0 = np.array(record.root_joint_rotation, dtype=float)
        robot = robot.replace(gravity=R0.T @ np.asarray(robot.gravity))
    if record.keep_joints_below is not None:
        assert record.urdf_path is not None  # load() refused SDF models above
        first = record.keep_joints_below - 1 - (1 if record.free_flyer else 0)
        kept = set(loader_joint_order(record.urdf_path)[:first])
        robot = drop_subtrees(robot, [j for j in robot.joint_names if j not in kept])
    return robot.replace(name=name, source=str(record.description_path))
