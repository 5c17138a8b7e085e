"""Model against model: are two model files the same robot, and if not, what differs and
how much it matters (``mtr-dyn compare A B``, ``mtr_dyn.compare``).

Not the engine-against-engine comparison of the check (:mod:`.compare`): here one
implementation (ours, optionally also one engine) computes every quantity on two models.

1. A and B are read (a URDF or MJCF file, the format told as the check tells it; a
   standard robot by name, ``panda`` or ``panda (as loaded)``; a :class:`Robot`).
2. Their joints are matched by name (:func:`mtr_dyn.model.diff.match_joints`, a
   ``joint_map`` for renames). An incomplete match is bad input: nothing is compared.
3. Seeded states are sampled on A (:func:`.sampling.sample_states`) and mapped to B's
   layout (:func:`mtr_dyn.model.diff.state_maps`); the forward dynamics is taken at
   the shared τ = D_A a + b_A (A's inverse dynamics at the seeded accelerations, so the
   forces have the robot's own scale), the same for both models.
4. Every quantity of the check's table that is not a derivative (D, C q̇, g, b = C q̇ + g,
   τ, q̈, the Jacobians of the links both models have by name, K, P) is computed by ours on
   both; B's in A's dof order; compared with the check's relative error
   (:func:`.compare.compare`: ``‖x − y‖ / max(‖x‖, ‖y‖, floor)``, floors from A's scales).
5. The model differences, element by element (:func:`mtr_dyn.model.diff.model_differences`),
   each judged against the robot's scale (:func:`scale_of`).

With ``engine``, the same quantities by that engine on both models, each model loaded
in a process of its own (:mod:`.engine_process`). An SDF file, which only an engine
reads, is compared by that engine alone: joints matched by the engine's names, states
sampled on A (within ±π per joint when A is SDF too), no element differences.

Equivalent (exit 0) when every quantity is within its tolerance and no difference is
significant; 1 when they differ; 2 on bad input (the quantities then "not compared").
The result, and how it reads as text, JSON and Markdown: :mod:`.model_comparison`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.errors import ModelError
from mtr_dyn.model.diff import (
    Difference,
    JointMatch,
    match_joints,
    model_differences,
    model_scale,
    state_maps,
)
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation import quantities, sources
from mtr_dyn.validation.compare import COND_SAFETY, EPS, quantity_floors
from mtr_dyn.validation.compare import compare as relative_error
from mtr_dyn.validation.engine_process import EngineProcess, Layout
from mtr_dyn.validation.model_comparison import (
    EXIT_BAD_INPUT,
    EXIT_DIFFERENT,
    EXIT_EQUIVALENT,
    OURS,
    DifferenceResult,
    ModelComparison,
    NotCompared,
    QuantityResult,
    consequence_words,
    short_words,
)
from mtr_dyn.validation.results import TOLERANCES
from mtr_dyn.validation.sampling import sample_states

#: Default number of states: enough that a difference confined to part of the
#: configuration space (a joint near its limit) is seen, and the 7-dof arms take < 1 s.
DEFAULT_SAMPLES = 16
#: Largest number of states (as ``mtr-dyn check --samples``).
MAX_SAMPLES = 100_000
#: The quantities compared: the check's table without the derivatives (derivatives of the
#: same model terms; a difference of the model already shows in D, b, τ and q̈).
COMPARED: tuple[str, ...] = tuple(r.name for r in quantities.TABLE if not r.derivative)


# ----------------------------------------------------------------------- reading --
@dataclass(frozen=True)
class Side:
    """One model of the comparison: our Robot (None: an SDF file, which only an engine
    reads), how it is named in the output, and its source (for an engine to read; None
    for a Robot given in memory)."""

    robot: Robot | None
    label: str
    source: sources.RobotSource | None


def _looks_like_path(text: str) -> bool:
    """A file path rather than a robot name: a model file's suffix."""
    return text.lower().endswith((".urdf", ".xml", ".mjcf", ".sdf"))


def read_side(
    model: str | Path | Robot,
    *,
    engine: str | None = None,
    package_paths: Mapping[str, str | Path] | None = None,
    floating_base: bool = False,
) -> Side:
    """Our model of ``model``: a :class:`Robot` as it is; a path read as the check reads a
    model file (:func:`.sources.file_source`); a standard robot name as the check loads it
    (:func:`.sources.sources_by_name`: ``panda``, ``panda (as loaded)``, ``gymnasium/ant``).

    An SDF file gives a Side without our model (``robot`` None) when ``engine`` reads
    SDF (:func:`sdf_readers`): the comparison is then the engine's alone.

    Raises:
        ModelError: the file is missing or refused by our reader, an SDF file without an
            engine that reads it, or neither a file nor a standard robot.
    """
    from mtr_dyn.validation.implementations import DEFAULT

    if isinstance(model, Robot):
        return Side(model, model.name or "<Robot>", None)
    text = str(model)
    path = Path(text)
    if path.is_file():
        # a URDF's base is the caller's to say; an MJCF or SDF states its own free joint
        from mtr_dyn.io.model_file import model_root

        urdf = floating_base and model_root(path).format == "urdf"
        src = sources.file_source(path, package_paths=package_paths, floating_base=urdf)
    elif path.exists():
        raise ModelError("not a file (a folder?)", file=text)
    elif isinstance(model, Path) or _looks_like_path(text):
        raise ModelError("no such file", file=text)
    else:
        from mtr_dyn.io.registry import UnknownRobotError

        try:
            found = sources.sources_by_name([text])
        except UnknownRobotError as exc:
            said = str(exc).split("; expected one of", 1)[0]
            raise ModelError(
                f"{text!r}: neither a model file (no such file) nor a standard robot "
                f"({said}; mtr-dyn robots --names lists them)"
            ) from exc
        if not found:
            raise ModelError(f"{text!r}: neither a model file nor a standard robot")
        src = found[0]
    label = text if path.is_file() else src.name
    if src.source == sources.SDF:
        if engine is None or engine not in sdf_readers():
            raise ModelError(_sdf_refusal(engine), file=src.urdf_path)
        return Side(None, label, src)
    try:
        return Side(DEFAULT.load_source_model(src), label, src)
    except OSError as exc:  # unreadable (permissions, a folder): bad input, said
        raise ModelError(f"cannot read it: {exc.strerror or exc}", file=src.urdf_path) from exc


def sdf_readers() -> tuple[str, ...]:
    """The engines that read SDF (their records' formats)."""
    from mtr_dyn.engines.base import engine_names

    return tuple(engine_names(lambda rec: sources.SDF in rec.formats))


def _sdf_refusal(engine: str | None) -> str:
    """Why an SDF file is refused, naming the engines that read SDF."""
    readers = sdf_readers()
    said = f" ({engine} reads no SDF)" if engine else ""
    return (
        "an SDF file: mtr_dyn reads URDF and MJCF; only "
        f"{' or '.join(readers) or 'no installed engine'} reads SDF{said}: compare it with "
        f"--engine {readers[0] if readers else 'X'} (the quantities by that engine alone), "
        "or convert it to URDF or MJCF"
    )


# --------------------------------------------------------------------- scales --
#: The joint fields an MJCF model has none of, as mtr_dyn reads it: MJCF has no joint
#: velocity limit, and our MJCF reader reads no equality constraint (MuJoCo writes a
#: URDF mimic as ``<equality><joint>``). Against an MJCF side they are not compared (and
#: said so); neither enters D, C, g, τ or q̈ (a mimic is recorded only).
MJCF_UNSTATED = {
    "velocity": "MJCF has no joint velocity limit",
    "mimic": "mtr_dyn's MJCF reader reads no equality constraint (MuJoCo writes a URDF "
    "mimic as <equality><joint>)",
}


#: Why a URDF continuous joint and an MJCF hinge without a range are the same joint.
MJCF_CONTINUOUS = (
    "MJCF has no continuous kind: a hinge without a range is one (MuJoCo writes a URDF "
    "continuous joint so)"
)


def unlimited_hinge(d: Difference, side_a: Side, side_b: Side) -> str | None:
    """:data:`MJCF_CONTINUOUS` when ``d`` is a joint's kind, continuous in one model and
    in the other an MJCF hinge without limits (the same joint, as MJCF writes it)."""
    if d.element != "joint" or d.field != "kind" or {d.a, d.b} != {"continuous", "revolute"}:
        return None
    side, name = (side_a, d.name) if d.a == "revolute" else (side_b, d.name_b or d.name)
    if side.robot is None or side.source is None or side.source.source != sources.MJCF:
        return None
    joint = side.robot.joints[side.robot.joint_index(name)]
    return MJCF_CONTINUOUS if math.isinf(joint.lower) and math.isinf(joint.upper) else None


def unstated_fields(side: Side) -> dict[str, str]:
    """The joint fields ``side``'s model cannot carry as we read it, with the reason."""
    if side.source is not None and side.source.source == sources.MJCF:
        return dict(MJCF_UNSTATED)
    return {}


def scale_of(d: Difference, size_m: float, mass_kg: float) -> float:
    """What a difference's amount is judged against (times rtol), as
    :func:`mtr_dyn.model.diff.significant` judges it: lengths (m) against the robot's size
    L, masses (kg) against its mass M, angles (rad) and relative amounts against 1, the
    position limits and every other number (velocity and effort limits, damping,
    friction, armature, gravity) against max(1, |A's value|, |B's value|); 0 for a
    difference of kind (kind, parent, presence, base), which no tolerance accepts."""
    if d.amount is None:
        return 0.0
    if d.unit == "m":
        return size_m
    if d.unit == "kg":
        return mass_kg
    if d.unit in ("rad", "relative") and d.field not in ("lower", "upper"):
        return 1.0
    values = [abs(v) for v in (*_numbers(d.a), *_numbers(d.b)) if math.isfinite(v)]
    return max([1.0, *values])


def _numbers(x: Any) -> list[float]:
    """The numbers in a JSON value (nested lists), strings ("inf") left out."""
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return []
    if isinstance(x, (int, float)):
        return [float(x)]
    if isinstance(x, (list, tuple)):
        return [v for item in x for v in _numbers(item)]
    return []


def consequence(d: Difference, size_m: float, mass_kg: float) -> float:
    """The amount against its scale (:func:`scale_of`): significant above rtol; inf for a
    difference of kind or an infinite amount (a limit on one side only)."""
    scale = scale_of(d, size_m, mass_kg)
    if d.amount is None or scale == 0.0 or not math.isfinite(d.amount):
        return math.inf
    return abs(d.amount) / scale


# --------------------------------------------------------------- computation --
def _check_rtol(rtol: float | None) -> None:
    if rtol is None:
        return
    if isinstance(rtol, bool) or not isinstance(rtol, (int, float)) or not (
        math.isfinite(rtol) and 0.0 < rtol < 1.0
    ):
        raise ModelError(f"rtol {rtol!r}: expected a finite number in (0, 1)")


def _check_samples(samples: int) -> None:
    if isinstance(samples, bool) or not isinstance(samples, int) or not (
        1 <= samples <= MAX_SAMPLES
    ):
        raise ModelError(f"samples {samples!r}: expected an integer in [1, {MAX_SAMPLES}]")


def _check_seed(seed: int) -> None:
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ModelError(f"seed {seed!r}: expected an integer >= 0")


def _tolerances(rtol: float | None) -> dict[str, float]:
    return {name: (TOLERANCES[name] if rtol is None else float(rtol)) for name in COMPARED}


def compare_models(
    a: str | Path | Robot,
    b: str | Path | Robot,
    *,
    joint_map: Mapping[str, str] | None = None,
    engine: str | None = None,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    rtol: float | None = None,
    package_paths: Mapping[str, str | Path] | None = None,
    floating_base: bool = False,
) -> ModelComparison:
    """Compare two models (see the module docstring).

    Args:
        a, b: a model file (URDF, MJCF), a standard robot's name, or a :class:`Robot`.
        joint_map: renames, name in A -> name in B; joints are otherwise matched by name.
        engine: also compute every quantity with this engine on both (a name of
            ``mtr_dyn.engines.base.ENGINE_NAMES``); its absence is said, not hidden.
        samples: how many seeded states (sampled on A within its limits).
        seed: the states' seed.
        rtol: one relative tolerance for every quantity and for the differences'
            significance, finite and in (0, 1); None: the check's per quantity
            (``results.TOLERANCES``), the largest of them for the differences.
        package_paths: package name -> folder for ``package://`` URIs.
        floating_base: read a URDF file with a free-flying base (an MJCF or SDF file
            states its own free joint; a standard robot has its loader's base).

    Raises:
        ModelError: bad input (a missing, refused or SDF file, an unknown name in
            ``joint_map``, ``rtol``, ``samples`` or ``seed`` out of range, an unknown engine,
            neither a file nor a standard robot).
    """
    _check_rtol(rtol)
    _check_samples(samples)
    _check_seed(seed)
    if engine is not None:
        _check_engine(engine)
    side_a = read_side(a, engine=engine, package_paths=package_paths,
                       floating_base=floating_base)
    side_b = read_side(b, engine=engine, package_paths=package_paths,
                       floating_base=floating_base)
    renames = dict(joint_map or {})
    tolerances = _tolerances(rtol)
    sig_rtol = float(rtol) if rtol is not None else max(tolerances.values())
    ra, rb = side_a.robot, side_b.robot
    if ra is None or rb is None:
        assert engine is not None  # read_side gives an SDF side only with an SDF reader
        return _by_engine_alone(engine, side_a, side_b, renames, samples, seed, rtol,
                                tolerances, sig_rtol)
    match = match_joints(ra, rb, renames)  # an unknown name: ModelError
    size, mass = model_scale(ra)
    unstated = unstated_fields(side_a) | unstated_fields(side_b)
    found = model_differences(ra, rb, joint_map=renames)
    why = {i: unstated.get(d.field) or unlimited_hinge(d, side_a, side_b)
           for i, d in enumerate(found)}
    diffs = _judged([d for i, d in enumerate(found) if not why[i]], size, mass, sig_rtol)
    skipped = tuple(NotCompared(d, str(why[i])) for i, d in enumerate(found) if why[i])
    common = dict(
        a=side_a.label, b=side_b.label, differences=diffs, seed=seed, rtol=rtol,
        tolerances=tolerances, significance_rtol=sig_rtol, size_m=size, mass_kg=mass,
        only_a=tuple(match.only_a), only_b=tuple(match.only_b), joint_map=renames,
        engine=engine, not_compared=skipped,
    )
    if not match.complete:
        return ModelComparison(exit_code=EXIT_BAD_INPUT, reason=_incomplete(match), **common)
    try:
        q_index, v_index = state_maps(ra, rb, match)
    except ModelError as exc:
        return ModelComparison(
            exit_code=EXIT_BAD_INPUT,
            reason=f"quantities not compared: {exc}",
            **common,
        )
    states = _states(ra, rb, samples, seed, q_index, v_index)
    ours = _ours(ra, rb, states, v_index, tolerances)
    engine_results: tuple[QuantityResult, ...] = ()
    absent = None
    if engine is not None:
        engine_results, absent = _engine(engine, side_a, side_b, states, v_index, tolerances)
    code, reason = _verdict(ours + engine_results, diffs, sig_rtol, absent, len(skipped))
    return ModelComparison(
        exit_code=code, reason=reason, quantities=ours, engine_quantities=engine_results,
        engine_absent=absent, states=samples, **common,
    )


def _check_engine(engine: str) -> None:
    from mtr_dyn.engines.base import ENGINE_NAMES

    if engine not in ENGINE_NAMES:
        raise ModelError(f"engine {engine!r}: choose from {', '.join(ENGINE_NAMES)}")


def _judged(
    diffs: Sequence[Difference], size: float, mass: float, rtol: float
) -> tuple[DifferenceResult, ...]:
    """Each difference with its consequence, largest first (model order among equals)."""
    judged = [DifferenceResult(d, c, c > rtol) for d in diffs
              for c in [consequence(d, size, mass)]]
    order = sorted(range(len(judged)), key=lambda i: (-judged[i].consequence, i))
    return tuple(judged[i] for i in order)


def _incomplete(match: Any) -> str:
    """The reason of an incomplete joint match, with the --map it may need."""
    parts = []
    if match.only_a:
        parts.append(f"joints only in A: {', '.join(map(repr, match.only_a))}")
    if match.only_b:
        parts.append(f"joints only in B: {', '.join(map(repr, match.only_b))}")
    hint = ""
    if match.only_a and match.only_b:
        hint = f"; if a joint was renamed, map it: --map {match.only_a[0]}={match.only_b[0]}"
    return "quantities not compared: the joints do not match (" + "; ".join(parts) + ")" + hint


@dataclass(frozen=True)
class States:
    """The shared states: A's (q, v, a, τ) and the same mapped to B's layout."""

    q_a: np.ndarray
    v_a: np.ndarray
    a_a: np.ndarray
    tau_a: np.ndarray
    q_b: np.ndarray
    v_b: np.ndarray
    a_b: np.ndarray
    tau_b: np.ndarray


def _states(
    ra: Robot, rb: Robot, n: int, seed: int, q_index: np.ndarray, v_index: np.ndarray
) -> States:
    """``n`` seeded states on A (within A's limits) and their images on B
    (``q_b[q_index] = q_a``); τ = D_A a + b_A, A's inverse dynamics, shared."""
    from mtr_dyn.dynamics.terms import evaluate

    q, v, acc = sample_states(ra, n, seed)
    tau = np.asarray(evaluate(ra, q, v, acc).tau)

    def to_b(x: np.ndarray, index: np.ndarray, size: int) -> np.ndarray:
        out = np.zeros((len(x), size))
        out[:, index] = x
        return out

    return States(q, v, acc, tau, to_b(q, q_index, rb.nq), to_b(v, v_index, rb.nv),
                  to_b(acc, v_index, rb.nv), to_b(tau, v_index, rb.nv))


def common_links(ra: Robot, rb: Robot) -> list[str]:
    """The moving links both models have by name, in A's order (their Jacobians)."""
    from mtr_dyn.validation.evaluate import jacobian_links

    in_b = set(jacobian_links(rb))
    return [name for name in jacobian_links(ra) if name in in_b]


def _jacobian_rows(values: np.ndarray, links: Sequence[str], keep: Sequence[str]) -> np.ndarray:
    """The rows of the stacked Jacobians (n, 6·len(links), nv) of the links ``keep``."""
    n, _, nv = values.shape
    blocks = values.reshape(n, len(links), 6, nv)
    index = [list(links).index(name) for name in keep]
    return blocks[:, index].reshape(n, 6 * len(keep), nv)


def in_a_order(name: str, value_b: np.ndarray, v_index: np.ndarray) -> np.ndarray:
    """B's value of quantity ``name`` in A's dof order: matrices ``D_b[:, v_index][:, :,
    v_index]``, vectors ``g_b[:, v_index]``, Jacobian columns ``J_b[..., v_index]``,
    scalars as they are."""
    x = np.asarray(value_b)
    if name == "mass_matrix":
        return x[:, v_index[:, None], v_index[None, :]]
    if name == "jacobian":
        return x[..., v_index]
    if x.ndim == 2:
        return x[:, v_index]
    return x


def _ours(
    ra: Robot, rb: Robot, st: States, v_index: np.ndarray, tolerances: Mapping[str, float]
) -> tuple[QuantityResult, ...]:
    """Ours on both models at the shared states, B's in A's order."""
    from mtr_dyn.validation.evaluate import jacobian_links
    from mtr_dyn.validation.implementations import DEFAULT

    va = DEFAULT.evaluate_ours(ra, st.q_a, st.v_a, st.a_a, st.tau_a, with_derivatives=False)
    vb = DEFAULT.evaluate_ours(rb, st.q_b, st.v_b, st.a_b, st.tau_b, with_derivatives=False)
    links = common_links(ra, rb)
    va = dict(va, jacobian=_jacobian_rows(va["jacobian"], jacobian_links(ra), links))
    vb = dict(vb, jacobian=_jacobian_rows(vb["jacobian"], jacobian_links(rb), links))
    floors = quantity_floors(ra, st.q_a, np.asarray(va["mass_matrix"]))
    return _compared(OURS, floors, ra.dof_names, va, vb, v_index, links, tolerances)


def _compared(
    who: str,
    floors: Mapping[str, float],
    dofs: Sequence[str],
    va: Mapping[str, np.ndarray],
    vb: Mapping[str, np.ndarray],
    v_index: np.ndarray,
    links: Sequence[str],
    tolerances: Mapping[str, float],
) -> tuple[QuantityResult, ...]:
    """Each quantity of ``va`` against B's in A's order, with the check's relative error
    and ``floors`` (A's scales, ``compare.quantity_floors``; none: 0); forward dynamics'
    tolerance widened by cond(D_A) as the check widens it (solving with D loses
    cond(D)·eps in any implementation). ``dofs``: A's dof names, for the worst entry."""
    out = []
    for name in COMPARED:
        if name not in va or name not in vb:
            continue
        x = np.array(va[name], dtype=float)
        y = np.array(in_a_order(name, vb[name], v_index), dtype=float)
        # NaN where D is singular (q̈ undefined): the same in both is agreement; NaN in
        # one model only is not (it stays, and fails the finiteness below).
        both = np.isnan(x) & np.isnan(y)
        x[both] = y[both] = 0.0
        tol = np.full(len(x), tolerances[name])
        if quantities.BY_NAME[name].solves_with_mass_matrix:
            conds = np.linalg.cond(np.asarray(va["mass_matrix"]))
            tol = np.maximum(tol, COND_SAFETY * conds * EPS)
        c = relative_error(name, f"A~B ({who})", x, y, tol, floors.get(name, 0.0))
        passed = c.passed and bool(np.all(np.isfinite(x)) and np.all(np.isfinite(y)))
        where = _where(name, x[c.worst_sample], y[c.worst_sample], dofs, links)
        out.append(QuantityResult(name, who, c.max_rel, c.max_abs, tolerances[name], passed,
                                  c.worst_sample, where))
    return tuple(out)


def _where(name: str, x: np.ndarray, y: np.ndarray, dofs: Sequence[str],
           links: Sequence[str]) -> str:
    """The entry of the largest |x − y| at one state, by A's dof names."""
    d = np.abs(np.asarray(x) - np.asarray(y))
    if d.ndim == 0 or d.size == 0 or not np.any(d > 0) and not np.any(np.isnan(d)):
        return ""
    flat = int(np.nanargmax(np.where(np.isnan(d), np.inf, d)))
    idx = np.unravel_index(flat, d.shape)
    if name == "jacobian":
        row, col = int(idx[0]), int(idx[1])
        return f"{links[row // 6]}, row {row % 6}, {dofs[col]}"
    return ", ".join(dofs[int(i)] for i in idx)


def _engine(
    engine: str, side_a: Side, side_b: Side, st: States, v_index: np.ndarray,
    tolerances: Mapping[str, float],
) -> tuple[tuple[QuantityResult, ...], str | None]:
    """The engine's quantities on both models, each loaded as the check loads it in a
    process of its own (:class:`.engine_process.EngineProcess`); (results, why absent)."""
    ra, rb = side_a.robot, side_b.robot
    assert ra is not None and rb is not None
    links = common_links(ra, rb)
    values = []
    for side, (q, v, acc, tau) in (
        (side_a, (st.q_a, st.v_a, st.a_a, st.tau_a)),
        (side_b, (st.q_b, st.v_b, st.a_b, st.tau_b)),
    ):
        if side.source is None:
            return (), f"{side.label}: a Robot given in memory has no file for {engine}"
        with EngineProcess(engine, side.source, side.robot) as proc:
            got = proc.values(links, q, v, acc, tau)
        if isinstance(got, str):
            return (), f"{side.label}: {got}"
        values.append(got)
    floors = quantity_floors(ra, st.q_a, np.asarray(values[0]["mass_matrix"]))
    return _compared(engine, floors, ra.dof_names, values[0], values[1], v_index, links,
                     tolerances), None


# ------------------------------------------------------------ an SDF side --
#: Why the element differences need our model of both files.
NO_SDF_DIFFERENCES = (
    "mtr_dyn reads no SDF: the element differences need our model of both files"
)


def _by_engine_alone(
    engine: str, side_a: Side, side_b: Side, renames: Mapping[str, str], samples: int,
    seed: int, rtol: float | None, tolerances: dict[str, float], sig_rtol: float,
) -> ModelComparison:
    """A comparison where one side is an SDF file: the engine's quantities alone, joints
    matched by the engine's names, states sampled on A (ours when A is ours; else
    within ±π per joint, the limits being unknown) and mapped by name."""
    sdf = [s.label for s in (side_a, side_b) if s.robot is None]
    common: dict[str, Any] = dict(
        a=side_a.label, b=side_b.label, seed=seed, rtol=rtol, tolerances=tolerances,
        significance_rtol=sig_rtol, joint_map=dict(renames), engine=engine,
        ours_absent=f"mtr_dyn reads no SDF ({', '.join(sdf)})",
        differences_absent=NO_SDF_DIFFERENCES,
    )
    assert side_a.source is not None and side_b.source is not None
    with EngineProcess(engine, side_a.source, side_a.robot) as pa, \
            EngineProcess(engine, side_b.source, side_b.robot) as pb:
        for side, proc in ((side_a, pa), (side_b, pb)):
            if proc.layout is None:
                return ModelComparison(
                    exit_code=EXIT_BAD_INPUT, engine_absent=f"{side.label}: {proc.absent}",
                    reason=f"quantities not compared: {engine} did not read {side.label}: "
                    f"{proc.absent}", **common)
        assert pa.layout is not None and pb.layout is not None
        match = match_names(pa.layout.joint_names, pb.layout.joint_names, renames)
        common.update(only_a=match.only_a, only_b=match.only_b)
        if not match.complete:
            return ModelComparison(exit_code=EXIT_BAD_INPUT, reason=_incomplete(match),
                                   **common)
        try:
            q_index, v_index = name_maps(pa.layout, pb.layout, match)
        except ModelError as exc:
            return ModelComparison(exit_code=EXIT_BAD_INPUT,
                                   reason=f"quantities not compared: {exc}", **common)
        links = [n for n in pa.layout.links if n in set(pb.layout.links)]
        st = _engine_states(side_a.robot, pa, links, samples, seed, q_index, v_index,
                            pb.layout)
        if isinstance(st, str):
            return ModelComparison(exit_code=EXIT_BAD_INPUT, engine_absent=st,
                                   reason=f"quantities not compared: {st}", **common)
        va = pa.values(links, st.q_a, st.v_a, st.a_a, st.tau_a)
        vb = pb.values(links, st.q_b, st.v_b, st.a_b, st.tau_b)
    for side, got in ((side_a, va), (side_b, vb)):
        if isinstance(got, str):
            return ModelComparison(exit_code=EXIT_BAD_INPUT, engine_absent=got,
                                   reason=f"quantities not compared: {side.label}: {got}",
                                   **common)
    assert not isinstance(va, str) and not isinstance(vb, str)
    ra = side_a.robot
    floors = (quantity_floors(ra, st.q_a, np.asarray(va["mass_matrix"]))
              if ra is not None else {})
    dofs = ra.dof_names if ra is not None else layout_dof_names(pa.layout)
    results = _compared(engine, floors, dofs, va, vb, v_index, links, tolerances)
    code, reason = _verdict(results, (), sig_rtol, None)
    if code == EXIT_EQUIVALENT:
        reason = f"every quantity by {engine} within its tolerance over the states"
    reason += f"; the model differences not compared ({NO_SDF_DIFFERENCES})"
    return ModelComparison(exit_code=code, reason=reason, engine_quantities=results,
                           states=samples, **common)


def match_names(names_a: Sequence[str], names_b: Sequence[str],
                renames: Mapping[str, str]) -> JointMatch:
    """Joints matched by name (``renames`` {A: B}) between two engine layouts.

    Raises:
        ModelError: a name of ``renames`` that is not a joint of its model.
    """
    for key, value in renames.items():
        if key not in names_a:
            raise ModelError(f"--map {key}={value}: A has no joint {key!r}", element=key)
        if value not in names_b:
            raise ModelError(f"--map {key}={value}: B has no joint {value!r}", element=value)
    index_b = {n: i for i, n in enumerate(names_b)}
    pairs = tuple((i, index_b[renames.get(n, n)]) for i, n in enumerate(names_a)
                  if renames.get(n, n) in index_b)
    taken = {j for _, j in pairs}
    only_a = tuple(n for n in names_a if renames.get(n, n) not in index_b)
    only_b = tuple(n for j, n in enumerate(names_b) if j not in taken)
    return JointMatch(pairs, only_a, only_b)


def name_maps(la: Layout, lb: Layout, match: JointMatch) -> tuple[np.ndarray, np.ndarray]:
    """``(q_index, v_index)`` between two engine layouts of 1-dof joints (the only joints
    the engine adapters map, with a free base): ``q_b[q_index] = q_a``.

    Raises:
        ModelError: another base, or a joint of more than one coordinate.
    """
    if la.floating_base != lb.floating_base:
        raise ModelError("one model's base floats and the other's does not: their states "
                         "differ in kind")
    base_q, base_v = la.nq - len(la.joint_names), la.nv - len(la.joint_names)
    if (base_q, base_v) != (lb.nq - len(lb.joint_names), lb.nv - len(lb.joint_names)) or (
            base_q, base_v) not in ((0, 0), (7, 6)):
        raise ModelError("a joint of more than one coordinate: compared by name only for "
                         "1-dof joints and a free base")
    q_index = np.arange(la.nq, dtype=np.intp)
    v_index = np.arange(la.nv, dtype=np.intp)
    for i, j in match.pairs:
        q_index[base_q + i] = base_q + j
        v_index[base_v + i] = base_v + j
    return q_index, v_index


def layout_dof_names(layout: Layout) -> tuple[str, ...]:
    """One name per velocity of an engine layout: the base dofs as ours names them."""
    base = ("root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz")
    return (*(base if layout.floating_base else ()), *layout.joint_names)


def _free_states(layout: Layout, n: int, seed: int) -> tuple[np.ndarray, ...]:
    """``n`` seeded states of an engine layout without our model: as
    :func:`.sampling.sample_states`, but each joint within ±π (its limits unknown)."""
    from mtr_dyn.validation.sampling import (
        ACCELERATION_RANGE,
        BASE_POSITION_RANGE,
        VELOCITY_RANGE,
    )

    rng = np.random.default_rng(seed)
    base = layout.nq - len(layout.joint_names)
    q = np.empty((n, layout.nq))
    if base:
        q[:, 0:3] = rng.uniform(-BASE_POSITION_RANGE, BASE_POSITION_RANGE, (n, 3))
        quat = rng.normal(size=(n, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    q[:, base:] = rng.uniform(-np.pi, np.pi, (n, layout.nq - base))
    v = rng.uniform(-VELOCITY_RANGE, VELOCITY_RANGE, (n, layout.nv))
    a = rng.uniform(-ACCELERATION_RANGE, ACCELERATION_RANGE, (n, layout.nv))
    return q, v, a


def _engine_states(
    ra: Robot | None, pa: EngineProcess, links: Sequence[str], n: int, seed: int,
    q_index: np.ndarray, v_index: np.ndarray, lb: Layout,
) -> States | str:
    """The shared states of an engine-alone comparison; τ = A's inverse dynamics (ours
    when A is ours, else the engine's), or why the engine gave none."""
    if ra is not None:
        q, v, acc = sample_states(ra, n, seed)
        from mtr_dyn.dynamics.terms import evaluate

        tau = np.asarray(evaluate(ra, q, v, acc).tau)
    else:
        assert pa.layout is not None
        q, v, acc = _free_states(pa.layout, n, seed)
        first = pa.values(links, q, v, acc, np.zeros_like(v))
        if isinstance(first, str):
            return first
        tau = np.asarray(first["inverse_dynamics"])

    def to_b(x: np.ndarray, index: np.ndarray, size: int) -> np.ndarray:
        out = np.zeros((len(x), size))
        out[:, index] = x
        return out

    return States(q, v, acc, tau, to_b(q, q_index, lb.nq), to_b(v, v_index, lb.nv),
                  to_b(acc, v_index, lb.nv), to_b(tau, v_index, lb.nv))


def _verdict(
    results: Sequence[QuantityResult], diffs: Sequence[DifferenceResult], rtol: float,
    absent: str | None, skipped: int = 0,
) -> tuple[int, str]:
    """(exit code, reason): 1 when a quantity is beyond its tolerance or a difference is
    significant, else 0."""
    failed = [r for r in results if not r.passed]
    significant = [d for d in diffs if d.significant]
    parts = []
    if significant:
        top = significant[0]
        parts.append(
            f"{len(significant)} model difference(s) significant at rtol {rtol:g} (the "
            f"largest: {short_words(top.difference)}, {consequence_words(top)})"
        )
    if failed:
        worst = max(failed, key=lambda r: r.max_rel / r.tolerance if r.tolerance else math.inf)
        parts.append(
            f"{len(failed)} quantity result(s) beyond tolerance (the worst: {worst.name} "
            f"by {worst.implementation}, max_rel {worst.max_rel:.3g} > {worst.tolerance:g})"
        )
    if parts:
        return EXIT_DIFFERENT, "; ".join(parts)
    engine_note = f"; the engine was not compared: {absent}" if absent else ""
    below = (f"; {len(diffs)} model difference(s), none significant at rtol {rtol:g}"
             if diffs else "; no model difference")
    if skipped:
        below += f" ({skipped} field(s) one model cannot carry not compared)"
    return EXIT_EQUIVALENT, (
        f"every quantity within its tolerance over the states{below}{engine_note}"
    )


__all__ = [
    "COMPARED",
    "DEFAULT_SAMPLES",
    "MJCF_UNSTATED",
    "Side",
    "common_links",
    "compare_models",
    "consequence",
    "in_a_order",
    "read_side",
    "scale_of",
    "unstated_fields",
]
