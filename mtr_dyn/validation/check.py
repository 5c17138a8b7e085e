"""One robot, end to end: load, sample, evaluate in every implementation, compare,
diagnose. Never raises for a bad robot: it becomes an error row."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.engines.base import (
    AS_LOADED_ENGINE,
    ENGINES,
    MJCF_REFERENCE,
    PINOCCHIO,
    EngineError,
    engine_record,
)
from mtr_dyn.errors import MtrDynError
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation import causes, evaluate, sources
from mtr_dyn.validation.bodies import body_table
from mtr_dyn.validation.compare import compare_all
from mtr_dyn.validation.evaluate import jacobian_links
from mtr_dyn.validation.findings import (
    captured_python_log,
    conventions_applied,
    coriolis_matrix_finding,
    diagnose,
    engine_log_findings,
    python_log_findings,
    record_worst,
)
from mtr_dyn.validation.implementations import DEFAULT, Implementations
from mtr_dyn.validation.loading.engines import (
    MTR_DYN_NO_SDF,
    LoadRequest,
    engine_missing,
    load_as_loaded_engines,
    load_reference,
    mjcf_model_differences,
    sameframe_findings,
    select_engines,
)
from mtr_dyn.validation.loading.mjcf_sdf import OWN_READING
from mtr_dyn.validation.results import (
    DERIVATIVE_QUANTITIES,
    DYNAMIC_QUANTITIES,
    IMPLEMENTATIONS,
    OURS_DERIVATIVE_METHOD,
    FindingRecord,
    RobotResult,
)
from mtr_dyn.validation.sampling import robot_seed, sample_states
from mtr_dyn.validation.severities import findings_of, invalid_text, model_findings
from mtr_dyn.validation.sources import RobotSource
from mtr_dyn.validation.vote import names_text, votes

# Largest distance (m) of a centre of mass from the root that is compared. Relative
# errors are judged against the robot's scale; for a model spanning 1e300 m that scale
# hides any error (and squares overflow), so such a model is refused, not "agreed".
MAX_MODEL_REACH = 1e4
# Memory the values of one robot may take (bytes): every quantity of every sample is
# held by every implementation at once; beyond this the run would swap or die.
MAX_CHECK_BYTES = 6 * 1024**3
# Largest nv whose full Coriolis matrix (Christoffel symbols, nv³ numbers per state) is
# compared with Pinocchio's: the largest standard robot has nv 60-some and takes < 1 s;
# a 150-link chain took 27 s there, and 1,200 links ran out of 24 GiB.
CORIOLIS_MATRIX_MAX_NV = 80
# Largest nv whose derivatives of the dynamics are compared: ∂τ/∂q needs ∂D/∂q · q̈ and
# ∂(C q̇)/∂q (nv³ numbers per state, nv⁴ work in the second derivatives of D), and
# the engines' derivatives are called one state at a time. Every standard robot
# (largest nv 101, tiago_dual) is under it.
DERIVATIVES_MAX_NV = 128
#: The finding of an engine that crashed (raised what no engine refusal raises, or
#: ended its worker process): the row is compared without it.
ENGINE_CRASHED = "engine_crashed"

#: ``on_stage(implementation, what)``: called before each step that runs an engine's
#: or our code (see :func:`check_robot`); the worker pool records the last one, so
#: that a process that dies can be said to have died in it.
StageCallback = Callable[[str, str], None]


def _no_stage(implementation: str, what: str) -> None:
    """The default ``on_stage``: a check in this process records nothing."""


def engine_title(name: str) -> str:
    """An implementation's display title (``Drake``), or the name itself for ours and
    for a name the registry does not know."""
    try:
        return engine_record(name).title
    except (KeyError, ValueError):
        return name


def without_engine(name: str, why: str) -> str:
    """The row's words for an engine left out after it crashed:
    ``compared without Drake: Drake <why>``."""
    title = engine_title(name)
    return f"compared without {title}: {title} {why}"


def _crash_words(exc: BaseException, what: str) -> str:
    """``raised SystemExit while loading the model: <message on one line>``."""
    msg = " ".join(str(exc).split())
    return f"raised {type(exc).__name__} while {what}" + (f": {msg}" if msg else "")


def check_robot(
    src: RobotSource,
    samples: int = 10,
    seed: int = 0,
    fix_inertias: bool = True,
    engines: Sequence[str] | None = None,
    threads: int | None = None,
    implementations: Implementations = DEFAULT,
    *,
    excluded: Mapping[str, str] | None = None,
    on_stage: StageCallback | None = None,
) -> RobotResult:
    """Cross-check one robot; never raises for a bad robot (it becomes an error row).

    ``engines``: the reference engines to compare with ours (None: all installed); a
    selected engine that gives no values is in ``engines_absent`` with the reason.
    ``threads``: our evaluation's batch split over threads (the same bits for any count).
    Engine messages (MuJoCo's warnings, Drake's log, native output of any engine) are
    captured for the duration and become ``engine_log`` findings; nothing is printed.
    ``implementations``: what is compared (our loading and evaluation, the engines'
    loaders and layout maps; a fault hands in a faulty one).

    Any exception of an engine's loading or evaluation other than its documented
    refusals (pydrake's ``SystemExit`` from a failed C++ check, Pinocchio's
    ``IndexError``, ...; anything but Ctrl-C) leaves that engine out: the row says
    "compared without <engine>" (``engines_absent`` and an ``engine_crashed``
    finding) and the other pairs are compared. ``excluded``: engine -> why it is left
    out before it is loaded (the pool's rerun of a robot whose worker that engine
    ended). ``on_stage(implementation, what)`` is called before each step that runs
    an implementation's code (the pool's record of where a dying process was).
    """
    from mtr_dyn.engines.messages import captured_engine_messages

    selected = select_engines(engines)
    with contextlib.ExitStack() as stack:
        logs = [
            (r.title, stack.enter_context(captured_python_log(r.python_logger)))
            for r in ENGINES
            if r.python_logger is not None
        ]
        messages = stack.enter_context(captured_engine_messages())
        res = _check_robot(
            src, samples, seed, fix_inertias, messages, selected, threads, implementations,
            dict(excluded or {}), on_stage or _no_stage,
        )
    engine_log_findings(res, messages)
    for title, log in logs:
        python_log_findings(res, title, log)
    return res


def _check_robot(
    src: RobotSource,
    samples: int,
    seed: int,
    fix_inertias: bool,
    messages: Any,
    selected: tuple[str, ...],
    threads: int | None = None,
    impl: Implementations = DEFAULT,
    excluded: dict[str, str] | None = None,
    on_stage: StageCallback = _no_stage,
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
    for name in selected:
        missing = engine_missing(name)
        if missing:
            res.engines_absent[name] = missing
        elif excluded and name in excluded:
            res.engines_absent[name] = excluded[name]
            res.findings.append(FindingRecord(ENGINE_CRASHED, None, excluded[name]))
    if src.source == sources.SDF:
        _check_sdf(src, res, selected, messages, impl, on_stage)
        res.seconds = time.perf_counter() - t0
        return res
    on_stage("mtr_dyn", "reading the model")
    try:
        robot = impl.load_source_model(src)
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
    res.findings += model_findings(robot.findings, src.urdf_path, src.source)
    refusal = _refuse_scale(robot, samples, 1 + len(selected))
    if refusal:
        res.error = refusal
        res.seconds = time.perf_counter() - t0
        return res
    rseed = robot_seed(seed, src.name)
    res.seed = rseed
    q, v, a = sample_states(robot, samples, rseed)
    try:
        # One joint-force vector per sample, shared by every forward dynamics.
        tau = dyn.inverse_dynamics(robot, q, v, a)
    except MtrDynError as exc:  # e.g. a result that overflows float64
        res.error = f"mtr_dyn cannot evaluate the model: {exc}"
        res.seconds = time.perf_counter() - t0
        return res
    links = jacobian_links(robot)
    values: dict[str, dict[str, np.ndarray]] = {}
    with_derivatives = _derivatives_compared(res, robot, ("mtr_dyn", *selected))
    on_stage("mtr_dyn", "evaluating the model")
    try:
        values["mtr_dyn"] = impl.evaluate_ours(
            robot, q, v, a, tau, with_derivatives, threads=threads
        )
    except (np.linalg.LinAlgError, MtrDynError) as exc:
        res.findings.append(FindingRecord("mtr_dyn_failed", None, f"{type(exc).__name__}: {exc}"))
        res.engines_absent["mtr_dyn"] = f"mtr_dyn failed: {type(exc).__name__}: {exc}"
    engine_errors: list[str] = []
    messages.drain()
    req = LoadRequest(
        src, robot, res, fix_inertias, engine_errors, messages, conventions=impl.conventions
    )
    if (
        src.source == sources.AS_LOADED
        and AS_LOADED_ENGINE in selected
        and AS_LOADED_ENGINE not in res.engines_absent
    ):
        on_stage(AS_LOADED_ENGINE, "running the robot's loader")
        try:
            req.as_loaded = load_as_loaded_engines(
                src, robot, res, engine_errors, conventions=impl.conventions
            )
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - see _guarded_load
            _left_out(res, AS_LOADED_ENGINE, _crash_words(exc, "running the robot's loader"))
    loaded = {
        name: engine
        for name in selected
        if name not in res.engines_absent
        and (engine := _guarded_load(name, req, impl, on_stage)) is not None
    }
    if src.source == sources.MJCF:
        if MJCF_REFERENCE.name in loaded:
            on_stage(MJCF_REFERENCE.name, "comparing its model with ours")
        mjcf_model_differences(res, loaded.get(MJCF_REFERENCE.name), req)
        on_stage("mtr_dyn", "pairing the Jacobians' bodies with the engines'")
        links = _shared_links(res, values, links, q, tuple(loaded.values()))
    # 'sameframe' drops a com offset a URDF gives; an MJCF file means what MuJoCo's
    # compiler makes of it.
    if src.source != sources.MJCF:
        sameframe_findings(res, loaded)
    res.derivative_methods = {"mtr_dyn": OURS_DERIVATIVE_METHOD}
    crashed: list[str] = []
    for name, engine in loaded.items():
        method = getattr(engine, "derivative_method", None)
        if isinstance(method, str):
            res.derivative_methods[name] = method
        missing_q = res.quantities_unavailable.setdefault(name, {})
        on_stage(name, "evaluating the model")
        try:
            values[name] = evaluate.evaluate_engine(
                engine, links, q, v, a, tau, with_derivatives, missing_q
            )
        except (EngineError, ValueError, KeyError, RuntimeError, np.linalg.LinAlgError) as exc:
            engine_errors.append(f"{name}: {exc}")
            res.engines_absent[name] = f"{name} failed: {' '.join(str(exc).split())}"
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - anything else: compared without it
            _left_out(res, name, _crash_words(exc, "evaluating the model"))
            res.quantities_unavailable.pop(name, None)
            res.derivative_methods.pop(name, None)
            crashed.append(name)
    # A crashed engine is not asked again (body table, Coriolis matrix); one that
    # refused to evaluate keeps its column there, as before.
    loaded = {n: e for n, e in loaded.items() if n not in crashed}
    res.engines_loaded = [n for n in IMPLEMENTATIONS if n in values]
    res.quantities_unavailable = {k: d for k, d in res.quantities_unavailable.items() if d}

    compare_all(res, robot, values, q, ("mtr_dyn", *selected))
    res.conventions = conventions_applied(robot, loaded)
    on_stage("mtr_dyn", "building the body table")
    try:
        res.body_table = _body_table(robot, loaded, src.urdf_path, req.as_loaded)
    except Exception as exc:  # noqa: BLE001 - the table is diagnostic only
        res.findings.append(FindingRecord("body_table_failed", None, str(exc)))
    aliases = {AS_LOADED_ENGINE: ("as_loaded",)} if src.source == sources.AS_LOADED else None
    _add_lever_arms(res.body_table, robot)
    res.votes = votes(
        res.comparisons, res.body_table, aliases, _named_bodies(res), source=src.source
    )
    res.causes = _causes(res, src, aliases)
    diagnose(res, robot, values, q, v, a)
    pin_robot = loaded.get(PINOCCHIO.name)
    if pin_robot is not None and "mtr_dyn" in values:
        if robot.nv <= CORIOLIS_MATRIX_MAX_NV:
            on_stage(PINOCCHIO.name, "computing the Coriolis matrix")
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
    on_stage("mtr_dyn", "comparing the values")
    record_worst(res, values, q, v, a)
    res.status, res.error = _status(res, engine_errors, "mtr_dyn" in values)
    structure = req.as_loaded is not None and req.as_loaded.structure_differs
    if structure and res.status != "error":
        res.status = "disagree"  # the loader built other joints than ours: no pair to compare
    if req.extras.get("structure") and res.status != "error":
        res.status = "disagree"  # Pinocchio's MJCF model lacks joints of the file
    _invalid_model(res)
    res.seconds = time.perf_counter() - t0
    return res


def _invalid_model(res: RobotResult) -> None:
    """A compared row whose model has a finding of severity "error" is "invalid",
    whatever the engines said (kept in ``compared_status``, and said on its line);
    an error row stays one (it was not compared)."""
    res.compared_status = res.status
    if res.status == "error" or not findings_of(res.findings, "error"):
        return
    said = f"; {res.error}" if res.error else ""
    res.error = f"{invalid_text(res.findings)}; the comparisons: {res.status}{said}"
    res.status = "invalid"


def _left_out(res: RobotResult, name: str, why: str) -> None:
    """Engine ``name`` crashed (``why``): compared without it, in words in the row."""
    text = without_engine(name, why)
    res.engines_absent[name] = text
    res.findings.append(FindingRecord(ENGINE_CRASHED, None, text))


def _guarded_load(
    name: str, req: LoadRequest, impl: Implementations, on_stage: StageCallback
) -> Any:
    """:func:`load_reference`, with anything it raises beyond an engine's refusals
    (``SystemExit`` from pydrake's failed C++ checks, ``IndexError``, ...) turned into
    "compared without <engine>" instead of ending the check; Ctrl-C still stops it."""
    on_stage(name, "loading the model")
    try:
        return load_reference(name, req, impl.reference_loaders)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - an engine's crash must not end the run
        _left_out(req.res, name, _crash_words(exc, "loading the model"))
        return None


#: How an ``engine_model_differs`` finding names the engine it compares with MuJoCo (the
#: other MJCF readers, by their records).
_DIFFERS_PREFIX = {
    f"{MJCF_REFERENCE.title} and {r.title}:": r.name
    for r in ENGINES
    if "mjcf" in r.formats and not r.mjcf_reference
}


def _named_bodies(res: RobotResult) -> dict[str, list[str]]:
    """Engine -> bodies its ``engine_model_differs`` findings name (MJCF parser
    differences against MuJoCo), in the order found."""
    out: dict[str, list[str]] = {}
    for f in res.findings:
        if f.kind != "engine_model_differs" or not f.body or OWN_READING in f.detail:
            continue  # (Drake's own armature: the compared model was given MuJoCo's)
        for prefix, engine in _DIFFERS_PREFIX.items():
            if f.detail.startswith(prefix) and f.body not in out.setdefault(engine, []):
                out[engine].append(f.body)
    return out


def _add_lever_arms(table: list[dict[str, Any]], robot: Robot) -> None:
    """Each row's ``lever_arm`` (m, its com from the root at the neutral configuration):
    the robot's size that the vote's and the causes' ranking weigh masses with."""
    try:
        arms = causes.lever_arms(robot)
    except (MtrDynError, ValueError, FloatingPointError):  # diagnostic only
        return
    for row in table:
        if row["body"] in arms:
            row["lever_arm"] = arms[row["body"]]


def _causes(
    res: RobotResult, src: RobotSource, aliases: Mapping[str, Sequence[str]] | None
) -> list[dict[str, Any]]:
    """The cause records of the votes (see :mod:`.causes`), with the lines of the model
    file's elements; a URDF's massless links come from the file as written."""
    from mtr_dyn.io.source_lines import element_line

    path = src.urdf_path
    mjcf = src.source == sources.MJCF
    inertials: dict[str, tuple[float, Any]] = {}
    if path and not mjcf and src.source != sources.SDF:
        with contextlib.suppress(Exception):  # the file as written is optional here
            from mtr_dyn.engines.mujoco.adapter import urdf_inertials

            inertials = {k: (u.mass, u.inertia_com_link) for k, u in urdf_inertials(path).items()}
    return causes.find_causes(
        res.body_table, res.votes, link_inertials=inertials, aliases=aliases, file=path,
        tag="body" if mjcf else "link", line_of=lambda tag, name: element_line(path, tag, name),
        parser_differences=_parser_differences(res),
    )


def _parser_differences(res: RobotResult) -> list[tuple[str, str, str]]:
    """(engine, body, what) of each ``engine_model_differs`` finding on a body, the
    first per engine and body; ``what`` its words up to the values (``joint placement
    of joint 'abdomen_z' of body 'lwaist'``)."""
    out: dict[tuple[str, str], str] = {}
    for f in res.findings:
        if f.kind != "engine_model_differs" or not f.body or OWN_READING in f.detail:
            continue  # (Drake's own armature: the compared model was given MuJoCo's)
        for prefix, engine in _DIFFERS_PREFIX.items():
            if f.detail.startswith(prefix):
                what = f.detail[len(prefix):].strip().split(": ", 1)[0]
                out.setdefault((engine, f.body), what)
    return [(engine, body, what) for (engine, body), what in out.items()]


def _body_table(robot: Robot, loaded: dict[str, Any], urdf_path: str, run: Any) -> list:
    """The per-body table of the loaded engines (an as-loaded row: Pinocchio's column
    from the plain URDF, the loader's model as ``as_loaded``)."""
    engines = dict(loaded)
    if run is not None:
        engines[AS_LOADED_ENGINE] = run.pin_urdf
    engines = {k: e for k, e in engines.items() if e is not None}
    loaded_pin = run.loaded if run is not None else None
    return body_table(robot, engines, urdf_path, loaded=loaded_pin)


def _check_sdf(
    src: RobotSource, res: RobotResult, selected: tuple[str, ...], messages: Any,
    impl: Implementations = DEFAULT, on_stage: StageCallback = _no_stage,
) -> None:
    """An SDF source: no model of ours, so no states to compare at. The row says which
    implementations read the file (``engines_loaded``, nq/nv from the first) and why
    each other one did not (``engines_absent``)."""
    res.engines_absent["mtr_dyn"] = MTR_DYN_NO_SDF
    errors: list[str] = []
    req = LoadRequest(src, None, res, True, errors, messages, conventions=impl.conventions)
    for name in selected:
        if name in res.engines_absent:
            continue
        engine = _guarded_load(name, req, impl, on_stage)
        if engine is not None:
            res.engines_loaded.append(name)
            if not res.nq:
                res.nq, res.nv = int(engine.nq), int(engine.nv)
                res.joint_names = list(engine.joint_names)
    if errors:
        res.status, res.error = "error", "; ".join(errors)
        return
    name = Path(src.urdf_path).name
    res.status = "vacuous"
    if not res.engines_loaded:
        res.error = f"no dynamics compared: no selected implementation reads {name}"
    elif len(res.engines_loaded) == 1:
        res.error = (
            f"no dynamics compared: only {res.engines_loaded[0]} read {name}, and one "
            "implementation has nothing to be compared with"
        )
    else:
        res.error = (
            f"no dynamics compared: {names_text(res.engines_loaded)} read {name}, but "
            "without a model of ours there are no states to compare them at"
        )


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


def _derivatives_compared(res: RobotResult, robot: Robot, names: Sequence[str]) -> bool:
    """Whether the derivatives are evaluated at this size; if not, every
    implementation's reason is in ``res.quantities_unavailable``."""
    if robot.nv <= DERIVATIVES_MAX_NV:
        return True
    why = (
        f"not evaluated: nv = {robot.nv} is over {DERIVATIVES_MAX_NV} (the derivatives "
        "cost nv³ memory and about nv⁴ time per state)"
    )
    for name in names:
        res.quantities_unavailable[name] = dict.fromkeys(DERIVATIVE_QUANTITIES, why)
    return False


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


def _refuse_scale(robot: Robot, samples: int, implementations: int = 3) -> str | None:
    """Why a robot is not checked at this size (reach, memory), or None; every one of
    ``implementations`` holds its values of all samples at once."""
    kin = forward_kinematics_batch(robot, sample_states(robot, 1, 0)[0])
    # Largest coordinate, not the norm: the norm of 1e300 m overflows to inf.
    reach = float(np.max(np.abs(kin.p[0] - kin.p[0, 0]), initial=0.0))
    if not reach <= MAX_MODEL_REACH:
        return (
            f"the model spans {reach:.3g} m (joint origins), more than {MAX_MODEL_REACH:g} m: "
            "relative errors against such a scale hide any difference; not compared"
        )
    n_links = len(jacobian_links(robot))
    # D (nv²) and the Jacobians (6 L nv) with temporaries (x3); the three derivatives
    # (6 nv²) held and stacked once (x2); ours' intermediates go in bounded chunks.
    derivatives = 6 * robot.nv**2 if robot.nv <= DERIVATIVES_MAX_NV else 0
    per_sample = 8 * (3 * (robot.nv**2 + 6 * n_links * robot.nv) + 2 * derivatives + 20 * robot.nv)
    n = max(implementations, 3)  # at least the temporaries of three
    need = n * samples * per_sample
    if need > MAX_CHECK_BYTES:
        most = MAX_CHECK_BYTES // (n * per_sample)
        if most < 1:
            return (
                f"too large to check: one sample needs about {n * per_sample / 1024**3:.1f} "
                f"GiB (nv {robot.nv}, {n_links} links), over the "
                f"{MAX_CHECK_BYTES / 1024**3:g} GiB limit"
            )
        return (
            f"{samples} samples need about {need / 1024**3:.1f} GiB for this robot "
            f"(nv {robot.nv}, {n_links} links), over the {MAX_CHECK_BYTES / 1024**3:g} GiB "
            f"limit: use at most {most} samples"
        )
    return None
