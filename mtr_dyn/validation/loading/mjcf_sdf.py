"""The engine loaders of the check for MJCF and SDF sources (see
:data:`~mtr_dyn.validation.loading.engines.REFERENCE_LOADERS`), and what MuJoCo and the
other MJCF readers read differently from one file."""

from __future__ import annotations

import contextlib
from typing import Any

from mtr_dyn.validation.loading.request import EngineAbsent, LoadRequest
from mtr_dyn.validation.results import FindingRecord, RobotResult


# ------------------------------------------------------------------ MJCF --------
def mujoco_mjcf(req: LoadRequest) -> Any:
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf

    assert req.robot is not None
    return load_mujoco_mjcf(
        req.src.urdf_path, joint_names=req.robot.joint_names, conventions=req.conventions
    )


def pinocchio_mjcf(req: LoadRequest) -> Any:
    """Pinocchio's ``buildModelFromMJCF`` of the file, or EngineAbsent when its model
    has other joints than ours (its parser keeps only the world's first subtree):
    then ``extras["structure"]`` names them and the robot disagrees."""
    from mtr_dyn.engines.pinocchio.mjcf import load_pinocchio_mjcf

    assert req.robot is not None
    names = req.robot.joint_names
    own_order = load_pinocchio_mjcf(req.src.urdf_path, conventions=req.conventions)
    req.extras["pinocchio_mjcf"] = own_order
    structure = [n for n in names if n not in own_order.joint_names]
    extra = [n for n in own_order.joint_names if n not in names]
    if not (structure or extra):
        return load_pinocchio_mjcf(
            req.src.urdf_path, joint_names=names, conventions=req.conventions
        )
    text = (
        "Pinocchio's MJCF model has other joints than the file: "
        + (f"missing {structure}" if structure else "")
        + ("; " if structure and extra else "")
        + (f"extra {extra}" if extra else "")
        + " (buildModelFromMJCF keeps only the world's first subtree)"
    )
    req.res.findings.append(
        FindingRecord("engine_structure_differs", None, text + "; Pinocchio is not compared")
    )
    req.extras["structure"] = structure or extra
    raise EngineAbsent(f"not compared: {text}")


def joint_armature(robot: Any) -> dict[str, float]:
    """Joint name -> its armature in our model (MuJoCo's reading; a ball joint's largest
    of its three dofs, which MuJoCo sets alike)."""
    dofs = robot.dof_joint()
    arm = robot.armature[len(robot.armature) - len(dofs):]
    out: dict[str, float] = {}
    for j, a in zip(dofs, arm, strict=True):
        name = robot.joints[j].name
        out[name] = max(out.get(name, 0.0), float(a))
    return out


def drake_mjcf(req: LoadRequest) -> Any:
    """Drake's MJCF model. With ``fix_inertias`` (the default) it is given our armature
    (MuJoCo's reading; Drake's parser keeps only that of actuated joints), so that the
    engines compare one model, and a finding says so; a ball joint's armature Drake
    cannot hold: the quantities that include it are not compared with Drake."""
    assert req.robot is not None
    from mtr_dyn.engines.drake.adapter import load_drake_mjcf

    arm = joint_armature(req.robot) if req.fix_inertias else None
    engine = load_drake_mjcf(
        req.src.urdf_path, joint_names=req.robot.joint_names, conventions=req.conventions,
        armature=arm,
    )
    req.extras["drake_mjcf"] = engine
    given = {n: a for n, a in (arm or {}).items() if a and n not in engine.missing_armature}
    if given:
        # Drake's own reading of the armature, which the compared model no longer holds:
        # what its parser lost is an engine defect to name (mjcf_model_differences).
        with contextlib.suppress(RuntimeError, ValueError):
            req.extras["drake_mjcf_own"] = load_drake_mjcf(
                req.src.urdf_path, joint_names=req.robot.joint_names,
                conventions=req.conventions)
    if given:
        req.res.findings.append(FindingRecord(
            "drake_armature_given", None,
            f"the file's armature of {len(given)} joint(s) was given to Drake as its "
            "actuators' rotor inertia (gear ratio 1; Drake's parser keeps it only on "
            "actuated joints), so the engines compare one model (--no-fix-inertias "
            "compares Drake's own reading)"))
    if engine.missing_armature:
        req.res.findings.append(FindingRecord(
            "drake_armature_missing", None,
            "Drake cannot hold the armature of ball joint(s) "
            f"{sorted(engine.missing_armature)} (a BallRpyJoint takes no actuator): "
            "its M, inverse and forward dynamics, the forward-dynamics derivatives and "
            "the kinetic energy are not compared"))
    return engine


def idyntree_mjcf(req: LoadRequest) -> Any:
    raise EngineAbsent(
        "iDynTree reads URDF, SDF and its JSON model, not MJCF (ModelLoader: "
        "'Unsupported filetype')"
    )


def mjcf_model_differences(res: RobotResult, mj: Any, req: LoadRequest) -> None:
    """What MuJoCo and Pinocchio, and MuJoCo and Drake, read differently from one MJCF
    file (gravity, masses from geoms, armature, joint placement): ``engine_model_differs``
    findings, body by body."""
    drake = req.extras.get("drake_mjcf")
    if mj is not None and drake is not None:
        from mtr_dyn.engines.drake.mjcf_differences import drake_model_differences

        try:
            found = drake_model_differences(mj, drake)
        except (RuntimeError, ValueError, KeyError) as exc:  # a file outside the measured
            found = []
            res.findings.append(FindingRecord(
                "engine_model_differs", None, f"MuJoCo and Drake: not compared: {exc}"))
        for dd in found:
            res.findings.append(FindingRecord(
                "engine_model_differs", dd.body, f"MuJoCo and Drake: {dd.describe()}"))
        _drake_armature_read(res, mj, req.extras.get("drake_mjcf_own"), found)
    own_order = req.extras.get("pinocchio_mjcf")
    if mj is None or own_order is None:
        return
    from mtr_dyn.engines.pinocchio.mjcf_differences import model_differences

    for d in model_differences(mj, own_order):
        body = d.where if d.kind != "gravity" else None
        res.findings.append(
            FindingRecord("engine_model_differs", body, f"MuJoCo and Pinocchio: {d.describe()}")
        )


#: What a finding on Drake's own reading of the armature says (not the compared model).
OWN_READING = "Drake's own reading (the compared model was given MuJoCo's armature)"


def _drake_armature_read(res: RobotResult, mj: Any, own: Any, found: list[Any]) -> None:
    """The armature Drake's parser itself lost (its own reading, before the check gave
    it MuJoCo's): one ``engine_model_differs`` finding per joint, with the reason (no
    actuator, an actuator it ignored, a nested default); the joints the compared model
    still differs on (a ball joint's) are named above already."""
    if own is None:
        return
    from mtr_dyn.engines.drake.mjcf_differences import armature_differences

    said = {dd.where for dd in found}
    try:
        lost = [dd for dd in armature_differences(mj, own) if dd.where not in said]
    except (RuntimeError, ValueError, KeyError) as exc:
        res.findings.append(FindingRecord(
            "engine_model_differs", None, f"MuJoCo and Drake: armature not compared: {exc}"))
        return
    for dd in lost:
        res.findings.append(FindingRecord(
            "engine_model_differs", dd.body,
            f"MuJoCo and Drake: {dd.describe()}; {OWN_READING}"))


# ------------------------------------------------------------------ SDF ---------
#: Why mtr_dyn gives no values for an SDF source.
MTR_DYN_NO_SDF = "mtr_dyn reads URDF and MJCF, not SDF"


def pinocchio_sdf(req: LoadRequest) -> Any:
    from mtr_dyn.engines import require
    from mtr_dyn.engines.base import PINOCCHIO

    pin = require(PINOCCHIO.modules[0])
    if not getattr(pin, "WITH_SDFORMAT", False):
        raise EngineAbsent(
            f"Pinocchio {pin.__version__} was built without SDFormat "
            "(pinocchio.WITH_SDFORMAT is False)"
        )
    raise EngineAbsent("mtr_dyn has no adapter for Pinocchio's SDF parser")


def mujoco_sdf(req: LoadRequest) -> Any:
    raise EngineAbsent("MuJoCo reads URDF and MJCF, not SDF")


def idyntree_sdf(req: LoadRequest) -> Any:
    raise EngineAbsent(
        "iDynTree 15.1.0's wheel was built without SDFormat (ModelLoader: 'iDynTree was "
        "not compiled with SDFormat support')"
    )


def drake_sdf(req: LoadRequest) -> Any:
    """Drake's model of an SDF file; its ``package://`` includes found through the
    source's package paths (``--package-path``)."""
    from mtr_dyn.engines.drake.adapter import load_drake_sdf

    packages = {name: str(folder) for name, folder in req.src.package_paths.items()}
    return load_drake_sdf(
        req.src.urdf_path, package_map=packages or None, conventions=req.conventions
    )
