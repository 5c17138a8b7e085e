"""Loading the engines for a check: which are installed, one loader per engine and
source kind (:data:`REFERENCE_LOADERS`), MuJoCo with its inertia fallback, refusals
in words.

A loader takes a :class:`LoadRequest` and returns the engine's adapter, or ``None``
when it has recorded the refusal itself (a finding and an error), or raises:
:class:`~mtr_dyn.engines.EngineUnavailable` (not installed), :class:`EngineAbsent`
(the engine does not apply to this source, e.g. MuJoCo reads no SDF) or a refusal
(:class:`~mtr_dyn.engines.EngineError`, ``RuntimeError``, ``ValueError``,
``KeyError``, ``OSError``). :func:`load_reference` turns each outcome into the row's
``engines_absent``, findings and errors.

This is the one place of the check that names each engine: its loaders take the check's
:class:`LoadRequest` and write its findings, so they live on the validation floor, and
:data:`REFERENCE_LOADERS` is built from the engine records' ``source_kinds``
(:data:`mtr_dyn.engines.base.ENGINES`) and the table :data:`_LOADERS` below.
"""

from __future__ import annotations

import contextlib
import dataclasses
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.atomic import write_text_atomic
from mtr_dyn.engines.base import ENGINES, ENGINES_BY_NAME, SOURCE_KINDS
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation import sources

# Re-exported: the seam of the check is this module (tests patch ENGINE_MODULES here).
from mtr_dyn.validation.engine_selection import ENGINE_MODULES as ENGINE_MODULES
from mtr_dyn.validation.engine_selection import INSTALL_HINTS as INSTALL_HINTS
from mtr_dyn.validation.engine_selection import engine_missing as engine_missing
from mtr_dyn.validation.engine_selection import installed_engines as installed_engines
from mtr_dyn.validation.engine_selection import select_engines as select_engines
from mtr_dyn.validation.findings import fmt, loading_log_findings
from mtr_dyn.validation.loading.mjcf_sdf import (
    MTR_DYN_NO_SDF as MTR_DYN_NO_SDF,
)
from mtr_dyn.validation.loading.mjcf_sdf import (
    drake_mjcf,
    drake_sdf,
    idyntree_mjcf,
    idyntree_sdf,
    mujoco_mjcf,
    mujoco_sdf,
    pinocchio_mjcf,
    pinocchio_sdf,
)
from mtr_dyn.validation.loading.mjcf_sdf import (
    mjcf_model_differences as mjcf_model_differences,
)
from mtr_dyn.validation.loading.request import EngineAbsent as EngineAbsent
from mtr_dyn.validation.loading.request import Loader
from mtr_dyn.validation.loading.request import LoadRequest as LoadRequest
from mtr_dyn.validation.results import FindingRecord, RobotResult
from mtr_dyn.validation.sources import RobotSource

#: Engines whose refusal of a model makes the robot an error row (their record's
#: ``refusal``; as before Drake and iDynTree came): Pinocchio and MuJoCo read every joint
#: of the URDF and MJCF models checked here, so their refusal is a broken file. Drake's
#: and iDynTree's adapters map only 1-dof joints and a free base (no ball joint, no SDF
#: gearbox): their refusal says that engine cannot hold this model, and the robot is
#: compared without it (``engines_absent``, an ``engine_refused`` finding, ``k/n pairs``
#: on its line). An SDF source has no model of ours: there a refusal is always an error.
REFUSAL_IS_ERROR: frozenset[str] = frozenset(r.name for r in ENGINES if r.refusal_is_error)
#: The same per source kind (a record's ``refusal_by_kind``): Pinocchio's refusal of an
#: MJCF file MuJoCo reads is "compared without Pinocchio", as Drake's.
REFUSAL_IS_ERROR_BY_KIND: dict[str, frozenset[str]] = {
    kind: frozenset(r.name for r in ENGINES if r.refusal_is_error_for(kind))
    for kind in SOURCE_KINDS
}


def source_kind(src: RobotSource) -> str:
    """The key of :data:`REFERENCE_LOADERS` for a source: as loaded, MJCF, SDF, or
    URDF (a URDF file, a standard robot, a textbook arm)."""
    if src.source in (sources.AS_LOADED, sources.MJCF, sources.SDF):
        return src.source
    return sources.URDF


def load_reference(
    name: str, req: LoadRequest, loaders: dict[str, dict[str, Loader]] | None = None
) -> Any:
    """Engine ``name``'s adapter for ``req.src``, or None with ``engines_absent[name]``
    saying why (and a refusal also as a finding and an error). ``loaders``: the table
    of :data:`REFERENCE_LOADERS`' form to take the loader from (None: that one)."""
    from mtr_dyn.engines import EngineError, EngineUnavailable

    res = req.res
    table = REFERENCE_LOADERS if loaders is None else loaders
    loader = table[source_kind(req.src)].get(name)
    if loader is None:
        res.engines_absent[name] = f"{name} has no loader for {source_kind(req.src)} sources"
        return None
    if req.messages is not None:
        req.messages.drain()  # what was printed before: not this engine's
    try:
        engine = _load_and_log(name, loader, req)
    except EngineUnavailable as exc:
        res.engines_absent[name] = f"not installed: {exc}"
        return None
    except EngineAbsent as exc:
        res.engines_absent[name] = str(exc)
        return None
    except (EngineError, RuntimeError, ValueError, KeyError, OSError) as exc:
        msg = " ".join(str(getattr(exc, "engine_message", exc)).split())
        if name in REFUSAL_IS_ERROR_BY_KIND[source_kind(req.src)] or req.robot is None:
            req.errors.append(f"{name}: {msg}")
        res.findings.append(FindingRecord("engine_refused", None, f"{name}: {exc}"))
        res.engines_absent[name] = f"{name} refused: {msg}"
        return None
    if engine is None and name not in res.engines_absent:
        # The loader recorded its refusal (finding and error): the row says the same.
        said = [e for e in req.errors if e.startswith(name)]
        res.engines_absent[name] = said[-1] if said else f"{name} refused the model"
    return engine


def _load_and_log(name: str, loader: Loader, req: LoadRequest) -> Any:
    """``loader(req)``; what the engine said while loading (its adapter's capture, and
    native output printed during the call) becomes ``engine_log`` findings naming it,
    whether it loaded or refused."""
    printed: list[str] = []
    engine = None
    try:
        engine = loader(req)
    finally:
        if req.messages is not None:
            printed = req.messages.take()
        said = (*getattr(engine, "parser_log", getattr(engine, "engine_messages", ())),
                *printed)
        record = ENGINES_BY_NAME.get(name)  # a test's stand-in engine has no record
        loading_log_findings(req.res, record.title if record else name, said)
    return engine


# ------------------------------------------------------------------ URDF loaders --
def _urdf_kwargs(req: LoadRequest) -> dict[str, Any]:
    src = req.src
    return {
        "floating_base": src.floating_base,
        "srdf_path": src.srdf_path if src.use_srdf_armature else None,
        "joint_names": req.robot.joint_names if req.robot is not None else None,
        "conventions": req.conventions,
    }


def _pinocchio_urdf(req: LoadRequest) -> Any:
    """Pinocchio from the URDF, or None with the refusal as a finding and an error."""
    from mtr_dyn.engines import EngineError, load_pinocchio

    try:
        return load_pinocchio(req.src.urdf_path, **_urdf_kwargs(req))
    except (EngineError, RuntimeError, ValueError, KeyError) as exc:
        # Pinocchio's own exception says only "not a valid URDF model"; urdfdom printed
        # the reason ("joint [j]: limit has no effort") on the native stderr.
        drained = req.messages.drain() if req.messages is not None else []
        reasons = [line for line in drained if line.startswith("Error:")]
        why = f" (urdfdom: {'; '.join(r[6:].strip() for r in reasons)})" if reasons else ""
        req.errors.append(f"pinocchio: {exc}{why}")
        req.res.findings.append(FindingRecord("engine_refused", None, f"pinocchio: {exc}{why}"))
        return None


def _mujoco_urdf(req: LoadRequest) -> Any:
    assert req.robot is not None
    return load_mujoco_model(
        req.src, req.robot, req.res, req.fix_inertias, req.errors, req.conventions
    )


def _drake_urdf(req: LoadRequest, **extra: Any) -> Any:
    """Drake from the URDF. With ``fix_inertias`` the URDF's own inertias are written
    into Drake's context where its parser replaced them (``raw_inertias``: as for
    MuJoCo, the engines then compare one model); each replacement is a finding."""
    from mtr_dyn.engines.drake.adapter import load_drake

    engine = load_drake(
        req.src.urdf_path, **_urdf_kwargs(req), **extra, raw_inertias=req.fix_inertias
    )
    changes = engine.inertia_changes
    for link, change in changes.items():
        req.res.findings.append(
            FindingRecord("drake_importer_changed", link, _describe_drake_change(change))
        )
    for joint, tilt in engine.snapped_axes.items():
        req.res.findings.append(
            FindingRecord(
                "drake_axis_snapped",
                None,
                f"Drake computes joint {joint!r} about the coordinate axis its axis is "
                f"{tilt:.1e} rad from (drake 1.51.1 snaps a unit axis with a component of "
                "exactly 1.0): its values differ from the others' by about that, relative",
            )
        )
    if changes and req.fix_inertias:
        req.res.findings.append(
            FindingRecord(
                "drake_raw_inertias",
                None,
                "Drake's parser replaced inertias it judged not physically valid; the URDF's "
                "own inertias were written into its context, so the engines compare the "
                "same inertias (--no-fix-inertias compares Drake's replacements)",
            )
        )
    return engine


def _describe_drake_change(change: dict[str, Any]) -> str:
    parts = []
    for key, d in change.items():
        u, c = np.asarray(d["urdf"]), np.asarray(d["drake"])
        parts.append(
            f"{key}: URDF {np.array2string(u, precision=4)} -> Drake "
            f"{np.array2string(c, precision=4)}"
        )
    return "Drake's parser changed " + "; ".join(parts)


def _idyntree_urdf(req: LoadRequest) -> Any:
    from mtr_dyn.engines import load_idyntree

    return load_idyntree(req.src.urdf_path, **_urdf_kwargs(req))


def load_mujoco_model(
    src: RobotSource, robot: Robot, res: RobotResult, fix_inertias: bool, errors: list[str],
    conventions: Any = None,
) -> Any:
    """MuJoCo's model of ``src``, or None; a refusal becomes a finding with MuJoCo's
    message, and with ``fix_inertias`` the model is compiled again with bounds and
    the raw URDF inertias written back (what the importer changed: more findings).
    ``conventions``: the maps of the adapter's layout (None: its own)."""
    from mtr_dyn.engines import EngineError, load_mujoco

    srdf = src.srdf_path if src.use_srdf_armature else None
    kwargs = {
        "floating_base": src.floating_base,
        "srdf_path": srdf,
        "joint_names": robot.joint_names,
        "conventions": conventions,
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
    from mtr_dyn.engines.mujoco.adapter import urdf_inertials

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


def sameframe_findings(res: RobotResult, loaded: dict[str, Any]) -> None:
    """MuJoCo's 'sameframe' bodies (a com offset or inertia rotation its kinematics drop),
    one ``mujoco_sameframe`` finding each, when MuJoCo is among the ``loaded`` engines."""
    if "mujoco" not in loaded:
        return
    for link, ipos in loaded["mujoco"].sameframe_offsets().items():
        res.findings.append(
            FindingRecord(
                "mujoco_sameframe",
                link,
                f"MuJoCo's compiler marked body {link!r} 'sameframe': its kinematics put "
                f"the com at the body origin, dropping the offset {fmt(ipos)} m that the "
                "URDF gives (and body_ipos stores)",
            )
        )
    for link, angle in loaded["mujoco"].sameframe_rotations().items():
        res.findings.append(
            FindingRecord(
                "mujoco_sameframe",
                link,
                f"MuJoCo's compiler marked body {link!r} 'sameframe': its kinematics use "
                f"the body axes as inertia axes, dropping the rotation of {angle:.2e} rad "
                "that the URDF's inertial rpy gives (and body_iquat stores)",
            )
        )


# ------------------------------------------------------------------ as loaded --
@dataclass
class AsLoadedEngines:
    """The loader's run of an "as loaded" row.

    ``loaded``: the loader's Pinocchio model (compared as "pinocchio"); ``pin_urdf``:
    Pinocchio from the plain URDF (the body table's "pinocchio" column);
    ``structure_differs``: the loaded joints are not ours (a disagreement).
    """

    loaded: Any = None
    pin_urdf: Any = None
    structure_differs: bool = False


def load_as_loaded_engines(
    src: RobotSource, robot: Robot, res: RobotResult, errors: list[str],
    conventions: Any = None,
) -> AsLoadedEngines:
    """Run the loader of ``src.robot``: its Pinocchio model, and Pinocchio from the
    plain URDF for the body table (``conventions``: the maps of their layouts)."""
    from mtr_dyn.engines import EngineError, load_pinocchio
    from mtr_dyn.engines.pinocchio.as_loaded import StructureDiffers, load_as_loaded

    out = AsLoadedEngines()
    try:
        out.loaded = load_as_loaded(
            str(src.robot), joint_names=robot.joint_names, conventions=conventions
        )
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
            conventions=conventions,
        )
    except (EngineError, RuntimeError, ValueError, KeyError):
        out.pin_urdf = None  # only the body table's column is missing
    return out


#: The finding that says what MuJoCo, Drake and iDynTree read on an as-loaded row whose
#: loader reduces the model (talos_legs).
REDUCED_URDF = "as_loaded_reduced_urdf"


def reduced_urdf_text(src: RobotSource) -> str:
    """The loader's reduction of ``src``'s URDF as URDF text: our rebuild of it
    (:func:`mtr_dyn.io.registry.as_loaded_model`: the joints the loader keeps, the
    bodies below the others dropped, not merged) written by :func:`mtr_dyn.io.dh.to_urdf`.

    Built from the source itself, not from the check's model: a fault handed to the
    check (a wrapped ``load_source_model``) stays ours, the engines do not read it.
    The free flyer, armature (the SRDF, by joint name) and gravity are not in the text:
    the loaders pass them as they do for the plain URDF.
    """
    from mtr_dyn.io.dh import to_urdf
    from mtr_dyn.io.registry import as_loaded_model

    return to_urdf(as_loaded_model(str(src.robot)))


@contextlib.contextmanager
def _as_loaded_urdf(req: LoadRequest) -> Iterator[LoadRequest]:
    """``req`` itself where the loader keeps the URDF's structure; where it reduces the
    model (``keep_joints_below``), a request whose source is the reduced URDF
    (:func:`reduced_urdf_text`) in a temporary folder, removed on leaving (the text is
    made once per row, in ``req.extras``). The engine's adapter reads the file while it
    loads and keeps only its path, for messages."""
    from mtr_dyn.io.registry import robot_record

    if robot_record(str(req.src.robot)).keep_joints_below is None:
        yield req
        return
    text = req.extras.get(REDUCED_URDF)
    if text is None:
        text = req.extras[REDUCED_URDF] = reduced_urdf_text(req.src)
        req.res.findings.append(
            FindingRecord(
                REDUCED_URDF,
                None,
                "MuJoCo, Drake and iDynTree read the loader's reduction as a URDF: "
                "mtr_dyn's rebuild of it (the kept joints; the bodies below the others "
                "dropped) written by to_urdf, free flyer and SRDF armature as for the "
                "plain URDF; they check the loader's model and mtr_dyn's dynamics on the "
                "same reduced model, while mtr_dyn's reading of the URDF itself is checked "
                "on the plain row",
            )
        )
    with tempfile.TemporaryDirectory(prefix="mtr_dyn-reduced-") as folder:
        path = Path(folder) / f"{_file_stem(str(req.src.robot))}_reduced.urdf"
        write_text_atomic(path, text)
        yield dataclasses.replace(req, src=dataclasses.replace(req.src, urdf_path=str(path)))


def _file_stem(name: str) -> str:
    """``name`` with only letters, digits, ``-`` and ``_`` (a file name of a robot name)."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "robot"


def _pinocchio_as_loaded(req: LoadRequest) -> Any:
    run = req.as_loaded
    if run is None or run.structure_differs:
        raise EngineAbsent(
            "not compared: the loader's model has other joints than ours "
            "(finding as_loaded_structure)"
        )
    if run.loaded is None:  # the loader failed: its error is the row's
        raise EngineAbsent("not compared: example_robot_data's loader failed")
    return run.loaded


def _mujoco_as_loaded(req: LoadRequest) -> Any:
    from mtr_dyn.io.registry import robot_record

    record = robot_record(str(req.src.robot))
    assert req.robot is not None
    with _as_loaded_urdf(req) as sub:
        mj = load_mujoco_model(
            sub.src, req.robot, req.res, req.fix_inertias, req.errors, req.conventions
        )
    if mj is not None and record.root_joint_rotation is not None:
        # The same structure: a free base in a world whose axes are the root joint's.
        mj.model.opt.gravity[:] = req.robot.gravity
    return mj


def _drake_as_loaded(req: LoadRequest) -> Any:
    assert req.robot is not None
    with _as_loaded_urdf(req) as sub:
        return _drake_urdf(sub, gravity=req.robot.gravity)


def _idyntree_as_loaded(req: LoadRequest) -> Any:
    from mtr_dyn.engines import load_idyntree

    assert req.robot is not None
    with _as_loaded_urdf(req) as sub:
        return load_idyntree(sub.src.urdf_path, **_urdf_kwargs(sub), gravity=req.robot.gravity)


#: Engine -> source kind -> the check's loader of that engine for that kind of source.
_LOADERS: dict[str, dict[str, Loader]] = {
    "pinocchio": {
        sources.URDF: _pinocchio_urdf,
        sources.AS_LOADED: _pinocchio_as_loaded,
        sources.MJCF: pinocchio_mjcf,
        sources.SDF: pinocchio_sdf,
    },
    "mujoco": {
        sources.URDF: _mujoco_urdf,
        sources.AS_LOADED: _mujoco_as_loaded,
        sources.MJCF: mujoco_mjcf,
        sources.SDF: mujoco_sdf,
    },
    "drake": {
        sources.URDF: _drake_urdf,
        sources.AS_LOADED: _drake_as_loaded,
        sources.MJCF: drake_mjcf,
        sources.SDF: drake_sdf,
    },
    "idyntree": {
        sources.URDF: _idyntree_urdf,
        sources.AS_LOADED: _idyntree_as_loaded,
        sources.MJCF: idyntree_mjcf,
        sources.SDF: idyntree_sdf,
    },
}

#: Source kind -> engine -> loader (see the module docstring), in the records' order, for
#: the source kinds each record has a loader for. Tests replace entries (a fake engine)
#: with ``monkeypatch.setitem``.
REFERENCE_LOADERS: dict[str, dict[str, Loader]] = {
    kind: {r.name: _LOADERS[r.name][kind] for r in ENGINES if kind in r.source_kinds}
    for kind in SOURCE_KINDS
}
