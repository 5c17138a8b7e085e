"""Loading the engines for a check: MuJoCo with its inertia fallback, refusals in words."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model import Robot
from .findings import fmt
from .results import FindingRecord, RobotResult
from .sources import RobotSource


def load_mujoco_model(
    src: RobotSource, robot: Robot, res: RobotResult, fix_inertias: bool, errors: list[str]
) -> Any:
    """MuJoCo's model of ``src``, or None; a refusal becomes a finding with MuJoCo's
    message, and with ``fix_inertias`` the model is compiled again with bounds and
    the raw URDF inertias written back (what the importer changed: more findings)."""
    from ..engines import EngineError, load_mujoco

    srdf = src.srdf_path if src.use_srdf_armature else None
    kwargs = {
        "floating_base": src.floating_base,
        "srdf_path": srdf,
        "joint_names": robot.joint_names,
    }
    try:
        return load_mujoco(src.urdf_path, **kwargs)
    except EngineError as exc:
        msg = getattr(exc, "engine_message", str(exc))
        body = body_in_message(robot, msg)
        res.findings.append(
            FindingRecord(
                "mujoco_refused",
                body,
                f"MuJoCo refused the URDF: {' '.join(msg.split())}{urdf_values(src, body)}",
            )
        )
        if not fix_inertias:
            errors.append(
                f"mujoco: {msg} [with --fix-inertias (the default) mtr-dyn compiles it with "
                "bounds and compares the raw URDF inertias]"
            )
            return None
    except (ValueError, KeyError, RuntimeError) as exc:
        errors.append(f"mujoco: {exc}")
        res.findings.append(FindingRecord("engine_refused", None, f"mujoco: {exc}"))
        return None
    try:
        mj_robot = load_mujoco(src.urdf_path, fix_inertias=True, **kwargs)
    except (EngineError, ValueError) as exc:
        errors.append(f"mujoco (bounded): {exc}")
        return None
    res.findings.append(
        FindingRecord(
            "mujoco_raw_inertias",
            None,
            "compiled with mass/inertia bounds (and a placeholder for tensors that are not "
            "positive definite), then the raw URDF inertias were written back into the "
            "compiled model, so the engines compare the same inertias",
        )
    )
    for link, change in mj_robot.importer_changes.items():
        res.findings.append(
            FindingRecord("mujoco_importer_changed", link, describe_change(change))
        )
    return mj_robot


def urdf_values(src: RobotSource, link: str | None) -> str:
    """``; URDF <inertial> of 'link': mass .., com .., principal moments ..`` or ''."""
    if link is None:
        return ""
    from ..engines.mujoco_engine import urdf_inertials

    try:
        raw = urdf_inertials(src.urdf_path).get(link)
    except (OSError, ValueError):
        return ""
    if raw is None:
        return ""
    moments = np.linalg.eigvalsh((raw.inertia_com_link + raw.inertia_com_link.T) / 2)
    return (
        f"; URDF <inertial> of {link!r}: mass {raw.mass:.6g} kg, com {fmt(raw.com_link)} m, "
        f"principal moments {fmt(moments)} kg m²"
    )


def body_in_message(robot: Robot, msg: str) -> str | None:
    """The link MuJoCo's compiler error names (``Element name 'X', id N``), if ours."""
    import re

    m = re.search(r"Element name '([^']*)'", msg)
    return m.group(1) if m and m.group(1) in robot.link_names else None


def describe_change(change: dict[str, Any]) -> str:
    parts = []
    for key, d in change.items():
        u, c = np.asarray(d["urdf"]), np.asarray(d["compiled"])
        parts.append(
            f"{key}: URDF {np.array2string(u, precision=4)} -> MuJoCo "
            f"{np.array2string(c, precision=4)}"
        )
    return "; ".join(parts)


# ------------------------------------------------------------------ as loaded --
@dataclass
class AsLoadedEngines:
    """The engines of an "as loaded" row.

    ``loaded``: the loader's Pinocchio model (compared as "pinocchio"); ``pin_urdf``:
    Pinocchio from the plain URDF (the body table's "pinocchio" column); ``mujoco``:
    MuJoCo with the loader's structure, or None with ``mujoco_absent`` saying why;
    ``structure_differs``: the loaded joints are not ours (a disagreement).
    """

    loaded: Any = None
    pin_urdf: Any = None
    mujoco: Any = None
    mujoco_absent: str | None = None
    structure_differs: bool = False


def load_as_loaded_engines(
    src: RobotSource, robot: Robot, res: RobotResult, fix_inertias: bool, errors: list[str]
) -> AsLoadedEngines:
    """Run the loader of ``src.robot`` and build the engines to compare with ours."""
    from ..engines import EngineError, load_pinocchio
    from ..engines.as_loaded import StructureDiffers, load_as_loaded
    from ..io.registry import robot_record

    out = AsLoadedEngines()
    record = robot_record(str(src.robot))
    try:
        out.loaded = load_as_loaded(str(src.robot), joint_names=robot.joint_names)
    except StructureDiffers as exc:
        out.structure_differs = True
        res.findings.append(FindingRecord("as_loaded_structure", None, str(exc)))
    except (EngineError, RuntimeError, ValueError, KeyError) as exc:
        errors.append(f"example_robot_data: {exc}")
        res.findings.append(FindingRecord("engine_refused", None, f"example_robot_data: {exc}"))
    if out.loaded is not None:
        res.findings.append(
            FindingRecord(
                "as_loaded_loader",
                None,
                f"example_robot_data.load({src.robot!r}) ran as shipped, except that its "
                "BuildFromURDF built no geometry (geometry_types=[]): Pinocchio builds "
                "geometry from a const model, so robot.model is the same (tested), and the "
                "meshes took 0.1-6 s per robot",
            )
        )
        R0 = out.loaded.root_rotation
        if not np.array_equal(R0, np.eye(3)):
            res.findings.append(
                FindingRecord(
                    "as_loaded_root_rotation",
                    None,
                    f"the loaded root joint placement rotates by {fmt(R0)}; compared in the "
                    "loader's coordinates: our world is the root joint's parent frame "
                    "(gravity R0ᵀ g), Pinocchio's Jacobians rotated into its axes",
                )
            )
    try:
        out.pin_urdf = load_pinocchio(
            src.urdf_path,
            floating_base=src.floating_base,
            srdf_path=src.srdf_path if src.use_srdf_armature else None,
        )
    except (EngineError, RuntimeError, ValueError, KeyError):
        out.pin_urdf = None  # only the body table's column is missing
    if record.keep_joints_below is not None:
        out.mujoco_absent = (
            "not compared: MuJoCo reads the whole URDF, and the loader's reduction "
            f"(joints with id < {record.keep_joints_below}, the other bodies dropped) has "
            "no MuJoCo counterpart here"
        )
        return out
    out.mujoco = load_mujoco_model(src, robot, res, fix_inertias, errors)
    if out.mujoco is not None and record.root_joint_rotation is not None:
        # The same structure: a free base in a world whose axes are the root joint's.
        out.mujoco.model.opt.gravity[:] = robot.gravity
    return out


def load_mjcf_engines(
    src: RobotSource, robot: Robot, res: RobotResult, errors: list[str]
) -> tuple[Any, Any, list[str]]:
    """MuJoCo (native) and Pinocchio (``buildModelFromMJCF``) of an MJCF source.

    Returns ``(pinocchio, mujoco, structure)``: either engine None when it refuses
    the file (its message becomes an error), and in ``structure`` the joints of ours
    that Pinocchio's model lacks (its parser keeps only the world's first subtree):
    then Pinocchio is left out of the comparison and the robot disagrees, with the
    joints and bodies named. What the two engines read differently (gravity, masses
    from geoms, armature) becomes ``engine_model_differs`` findings, body by body.
    """
    from ..engines import EngineError
    from ..engines.mjcf_engines import load_mujoco_mjcf, load_pinocchio_mjcf

    names = robot.joint_names
    mj = pin = None
    structure: list[str] = []
    try:
        mj = load_mujoco_mjcf(src.urdf_path, joint_names=names)
    except (EngineError, ValueError, KeyError, RuntimeError) as exc:
        errors.append(f"mujoco: {getattr(exc, 'engine_message', exc)}")
        res.findings.append(FindingRecord("engine_refused", None, f"mujoco: {exc}"))
    try:
        own_order = load_pinocchio_mjcf(src.urdf_path)
    except (EngineError, ValueError, KeyError, RuntimeError) as exc:
        errors.append(f"pinocchio: {getattr(exc, 'engine_message', exc)}")
        res.findings.append(FindingRecord("engine_refused", None, f"pinocchio: {exc}"))
        own_order = None
    if own_order is not None:
        structure = [n for n in names if n not in own_order.joint_names]
        extra = [n for n in own_order.joint_names if n not in names]
        if structure or extra:
            res.findings.append(
                FindingRecord(
                    "engine_structure_differs",
                    None,
                    "Pinocchio's MJCF model has other joints than the file: "
                    + (f"missing {structure}" if structure else "")
                    + ("; " if structure and extra else "")
                    + (f"extra {extra}" if extra else "")
                    + " (buildModelFromMJCF keeps only the world's first subtree); "
                    "Pinocchio is not compared",
                )
            )
            structure = structure or extra
        else:
            pin = load_pinocchio_mjcf(src.urdf_path, joint_names=names)
    if mj is not None and own_order is not None:
        from ..engines.mjcf_differences import model_differences

        for d in model_differences(mj, own_order):
            body = d.where if d.kind != "gravity" else None
            res.findings.append(
                FindingRecord("engine_model_differs", body, f"MuJoCo and Pinocchio: {d.describe()}")
            )
    return pin, mj, structure
