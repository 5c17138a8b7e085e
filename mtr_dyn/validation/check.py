"""One robot, end to end: load, sample, evaluate in every implementation, compare,
diagnose. Never raises for a bad robot: it becomes an error row."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import dynamics as dyn
from ..errors import MtrDynError
from ..kinematics import forward_kinematics_batch
from ..model import Robot
from . import evaluate, sources
from .bodies import body_table
from .compare import compare_all
from .engine_loading import load_as_loaded_engines, load_mjcf_engines, load_mujoco_model
from .evaluate import jacobian_links
from .findings import (
    conventions_applied,
    coriolis_matrix_finding,
    diagnose,
    engine_log_findings,
    fmt,
    record_worst,
)
from .results import DYNAMIC_QUANTITIES, FindingRecord, RobotResult
from .sampling import robot_seed, sample_states
from .sources import RobotSource

# Largest distance (m) of a centre of mass from the root that is compared. Relative
# errors are judged against the robot's scale; for a model spanning 1e300 m that scale
# hides any error (and squares overflow), so such a model is refused, not "agreed".
MAX_MODEL_REACH = 1e4
# Memory the values of one robot may take (bytes): every quantity of every sample is
# held by three implementations at once; beyond this the run would swap or die.
MAX_CHECK_BYTES = 6 * 1024**3
# Largest nv whose full Coriolis matrix (Christoffel symbols, nv³ numbers per state) is
# compared with Pinocchio's: the largest standard robot has nv 60-some and takes < 1 s;
# a 150-link chain took 27 s there, and 1,200 links ran out of 24 GiB.
CORIOLIS_MATRIX_MAX_NV = 80


def check_robot(
    src: RobotSource, samples: int = 10, seed: int = 0, fix_inertias: bool = True
) -> RobotResult:
    """Cross-check one robot; never raises for a bad robot (it becomes an error row).

    Engine messages (MuJoCo's warnings, native output of any engine) are captured for
    the duration and become ``engine_log`` findings; nothing is printed.
    """
    from ..engines.messages import captured_engine_messages

    with captured_engine_messages() as messages:
        res = _check_robot(src, samples, seed, fix_inertias, messages)
    engine_log_findings(res, messages)
    return res


def _check_robot(
    src: RobotSource, samples: int, seed: int, fix_inertias: bool, messages: Any
) -> RobotResult:
    import time

    t0 = time.perf_counter()
    res = RobotResult(
        src.name,
        src.source,
        0,
        0,
        "error",
        None,
        urdf_path=src.urdf_path,
        srdf_path=src.srdf_path,
        floating_base=src.floating_base,
    )
    for note in src.notes:
        res.findings.append(FindingRecord("loader_note", None, note))
    try:
        robot = sources.load_source_model(src)
    except MtrDynError as exc:
        res.error = f"mtr_dyn could not load the model: {exc}"
        res.seconds = time.perf_counter() - t0
        return res
    except OSError as exc:
        res.error = f"cannot read {src.urdf_path}: {exc}"
        res.seconds = time.perf_counter() - t0
        return res
    res.nq, res.nv = robot.nq, robot.nv
    res.joint_names = list(robot.joint_names)
    res.dof_names = list(robot.dof_names)
    for f in robot.findings:
        res.findings.append(FindingRecord(f.kind, f.body, f.detail))
    refusal = _refuse_scale(robot, samples)
    if refusal:
        res.error = refusal
        res.seconds = time.perf_counter() - t0
        return res
    rseed = robot_seed(seed, src.name)
    res.seed = rseed
    q, v, a = sample_states(robot, samples, rseed)
    try:
        # One joint-force vector per sample, shared by the three forward dynamics.
        tau = dyn.inverse_dynamics(robot, q, v, a)
    except MtrDynError as exc:  # e.g. a result that overflows float64
        res.error = f"mtr_dyn cannot evaluate the model: {exc}"
        res.seconds = time.perf_counter() - t0
        return res
    links = jacobian_links(robot)
    values: dict[str, dict[str, np.ndarray]] = {}
    try:
        values["mtr_dyn"] = evaluate.evaluate_ours(robot, q, v, a, tau)
    except (np.linalg.LinAlgError, MtrDynError) as exc:
        res.findings.append(FindingRecord("mtr_dyn_failed", None, f"{type(exc).__name__}: {exc}"))
    pin_robot = mj_robot = None
    engine_errors: list[str] = []

    from ..engines import EngineError

    messages.drain()
    loaded = None
    structure: list[str] = []
    if src.source == sources.MJCF:
        pin_robot, mj_robot, structure = load_mjcf_engines(src, robot, res, engine_errors)
        links = _shared_links(res, values, links, q, (pin_robot, mj_robot))
        if pin_robot is not None:
            values["pinocchio"] = evaluate.evaluate_engine(pin_robot, links, q, v, a, tau)
            res.engines_loaded.append("pinocchio")
    elif src.source == sources.AS_LOADED:
        loaded = load_as_loaded_engines(src, robot, res, fix_inertias, engine_errors)
        pin_robot, mj_robot = loaded.loaded, loaded.mujoco
        if pin_robot is not None:
            values["pinocchio"] = evaluate.evaluate_engine(pin_robot, links, q, v, a, tau)
            res.engines_loaded.append("pinocchio")
    else:
        pin_robot = _load_pinocchio(src, robot, res, messages, engine_errors)
        if pin_robot is not None:
            values["pinocchio"] = evaluate.evaluate_engine(pin_robot, links, q, v, a, tau)
            res.engines_loaded.append("pinocchio")
        mj_robot = load_mujoco_model(src, robot, res, fix_inertias, engine_errors)
    # 'sameframe' drops a com offset a URDF gives; an MJCF file means what MuJoCo's
    # compiler makes of it.
    if mj_robot is not None and src.source != sources.MJCF:
        for link, ipos in mj_robot.sameframe_offsets().items():
            res.findings.append(
                FindingRecord(
                    "mujoco_sameframe",
                    link,
                    f"MuJoCo's compiler marked body {link!r} 'sameframe': its kinematics put "
                    f"the com at the body origin, dropping the offset {fmt(ipos)} m that the "
                    "URDF gives (and body_ipos stores)",
                )
            )
    if mj_robot is not None:
        try:
            values["mujoco"] = evaluate.evaluate_engine(mj_robot, links, q, v, a, tau)
            res.engines_loaded.append("mujoco")
        except (EngineError, ValueError, KeyError, RuntimeError) as exc:
            engine_errors.append(f"mujoco: {exc}")
    if "mtr_dyn" in values:
        res.engines_loaded.insert(0, "mtr_dyn")

    compare_all(res, robot, values, q)
    if loaded is not None and loaded.mujoco_absent:
        absent_reason(res, "mujoco", loaded.mujoco_absent)
    res.conventions = conventions_applied(robot, pin_robot, mj_robot)
    try:
        if loaded is None:
            res.body_table = body_table(robot, pin_robot, mj_robot, src.urdf_path)
        else:
            res.body_table = body_table(
                robot, loaded.pin_urdf, mj_robot, src.urdf_path, loaded=pin_robot
            )
    except Exception as exc:  # noqa: BLE001 - the table is diagnostic only
        res.findings.append(FindingRecord("body_table_failed", None, str(exc)))
    diagnose(res, robot, values, q, v, a)
    if pin_robot is not None and "mtr_dyn" in values:
        if robot.nv <= CORIOLIS_MATRIX_MAX_NV:
            coriolis_matrix_finding(res, robot, pin_robot, q, v)
        else:
            res.findings.append(
                FindingRecord(
                    "coriolis_matrix",
                    None,
                    f"not compared with computeCoriolisMatrix: nv = {robot.nv} is over "
                    f"{CORIOLIS_MATRIX_MAX_NV} (the Christoffel symbols cost nv³ memory and "
                    "about nv⁴ time); C q̇ is compared above",
                )
            )
    record_worst(res, values, q, v, a)
    res.status, res.error = _status(res, engine_errors, "mtr_dyn" in values)
    if loaded is not None and loaded.structure_differs and res.status != "error":
        res.status = "disagree"  # the loader built other joints than ours: no pair to compare
    if structure and res.status != "error":
        res.status = "disagree"  # Pinocchio's MJCF model lacks joints of the file
    res.seconds = time.perf_counter() - t0
    return res


def _shared_links(
    res: RobotResult,
    values: dict[str, dict[str, np.ndarray]],
    links: list[str],
    q: np.ndarray,
    engines: tuple[Any, ...],
) -> list[str]:
    """The links every loaded engine knows by name; ours restricted to them.

    An MJCF body without a name, and the intermediate bodies of several joints in one
    body (``<body>__<joint>``), exist only in our model: their Jacobians cannot be
    paired. They are listed in a finding, and the rest is compared.
    """

    def known(engine: Any, name: str) -> bool:
        try:
            engine.jacobians(q[0], [name])
        except (KeyError, ValueError):
            return False
        return True

    keep = [i for i, n in enumerate(links) if all(known(e, n) for e in engines if e is not None)]
    if len(keep) == len(links):
        return links
    dropped = [links[i] for i in range(len(links)) if i not in set(keep)]
    res.findings.append(
        FindingRecord(
            "jacobian_links_not_shared",
            None,
            f"Jacobians not compared for {len(dropped)} bodies an engine does not name alike "
            f"(unnamed MJCF bodies, our intermediate bodies of multi-joint bodies): {dropped}",
        )
    )
    if "mtr_dyn" in values:
        J = values["mtr_dyn"]["jacobian"]
        B, nv = J.shape[0], J.shape[-1]
        values["mtr_dyn"]["jacobian"] = J.reshape(B, len(links), 6, nv)[:, keep].reshape(B, -1, nv)
    return [links[i] for i in keep]


def _load_pinocchio(
    src: RobotSource, robot: Robot, res: RobotResult, messages: Any, engine_errors: list[str]
) -> Any:
    """Pinocchio from the URDF, or None with the refusal as a finding and an error."""
    from ..engines import EngineError, load_pinocchio

    try:
        return load_pinocchio(
            src.urdf_path,
            floating_base=src.floating_base,
            srdf_path=src.srdf_path if src.use_srdf_armature else None,
            joint_names=robot.joint_names,
        )
    except (EngineError, RuntimeError, ValueError, KeyError) as exc:
        # Pinocchio's own exception says only "not a valid URDF model"; urdfdom printed
        # the reason ("joint [j]: limit has no effort") on the native stderr.
        reasons = [line for line in messages.drain() if line.startswith("Error:")]
        why = f" (urdfdom: {'; '.join(r[6:].strip() for r in reasons)})" if reasons else ""
        engine_errors.append(f"pinocchio: {exc}{why}")
        res.findings.append(FindingRecord("engine_refused", None, f"pinocchio: {exc}{why}"))
        return None


def absent_reason(res: RobotResult, engine: str, reason: str) -> None:
    """Give the ``not_compared`` entries of ``engine``'s pairs the reason it is absent."""
    for entry in res.not_compared:
        if engine in entry["pair"].split("~") and entry["reason"].endswith("gave no values"):
            entry["reason"] = reason


def _status(res: RobotResult, engine_errors: list[str], ours: bool) -> tuple[str, str | None]:
    """(status, error) from the comparisons: see :data:`STATUSES`."""
    if engine_errors or not ours:
        return "error", "; ".join(engine_errors) or "mtr_dyn failed"
    if any(not c.passed for c in res.comparisons):
        return "disagree", None
    if not any(c.quantity in DYNAMIC_QUANTITIES for c in res.comparisons):
        reasons = [n["reason"] for n in res.not_compared if n["quantity"] in DYNAMIC_QUANTITIES]
        construction = [r for r in reasons if r.startswith("zero by construction")]
        return "vacuous", "no dynamics compared: " + (construction or reasons or ["?"])[0]
    return "agree", None


def _refuse_scale(robot: Robot, samples: int) -> str | None:
    """Why a robot is not checked at this size (reach, memory), or None."""
    kin = forward_kinematics_batch(robot, sample_states(robot, 1, 0)[0])
    # Largest coordinate, not the norm: the norm of 1e300 m overflows to inf.
    reach = float(np.max(np.abs(kin.p[0] - kin.p[0, 0]), initial=0.0))
    if not reach <= MAX_MODEL_REACH:
        return (
            f"the model spans {reach:.3g} m (joint origins), more than {MAX_MODEL_REACH:g} m: "
            "relative errors against such a scale hide any difference; not compared"
        )
    n_links = len(jacobian_links(robot))
    per_sample = 8 * (3 * (robot.nv**2 + 6 * n_links * robot.nv) + 20 * robot.nv)
    need = 3 * samples * per_sample  # three implementations, and temporaries alike
    if need > MAX_CHECK_BYTES:
        most = MAX_CHECK_BYTES // (3 * per_sample)
        if most < 1:
            return (
                f"too large to check: one sample needs about {3 * per_sample / 1024**3:.1f} "
                f"GiB (nv {robot.nv}, {n_links} links), over the "
                f"{MAX_CHECK_BYTES / 1024**3:g} GiB limit"
            )
        return (
            f"{samples} samples need about {need / 1024**3:.1f} GiB for this robot "
            f"(nv {robot.nv}, {n_links} links), over the {MAX_CHECK_BYTES / 1024**3:g} GiB "
            f"limit: use at most {most} samples"
        )
    return None
