"""Three-way cross-check: mtr_dyn, Pinocchio and MuJoCo on the same robot and states.

For each robot: build our model, Pinocchio's and MuJoCo's from one URDF (and SRDF
for armature), draw seeded states, evaluate every quantity in all three, compare
each pair with relative norm-wise errors, and turn every disagreement above
tolerance into a named finding (which body, which quantity, what value where).

Relative error of a pair (x, y) at one sample: ``‖x − y‖ / max(‖x‖, ‖y‖, floor)``
with the Frobenius norm for matrices and the 2-norm for vectors; ``floor`` is
``REL_FLOOR_FRACTION`` times the largest norm of that quantity over all samples, so
that a sample where the quantity is nearly zero (gravity on a horizontal link) is
judged against the robot's scale and not against its own round-off.
"""

from __future__ import annotations

import math
import platform
import zlib
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import dynamics as dyn
from .errors import MtrDynError
from .io.urdf import load_urdf
from .jacobian import link_jacobians
from .kinematics import forward_kinematics_batch
from .model import Robot

QUANTITIES: tuple[str, ...] = (
    "mass_matrix",
    "bias_forces",
    "gravity",
    "coriolis",
    "inverse_dynamics",
    "forward_dynamics",
    "jacobian",
    "kinetic_energy",
    "potential_energy",
)
PAIRS: tuple[str, ...] = ("mtr_dyn~pinocchio", "mtr_dyn~mujoco", "pinocchio~mujoco")
ENGINES: tuple[str, ...] = ("mtr_dyn", "pinocchio", "mujoco")

# Agreement threshold, relative and norm-wise, for every quantity and pair. The
# engines agree with each other to ~1e-15 (float64 round-off, growing about
# linearly with the depth of the tree and with cond(M) for forward dynamics); 1e-10
# leaves five orders of margin for round-off while any modelling or formula slip
# (a wrong inertia, frame or sign) shows up at 1e-6 or far above.
TOLERANCES: dict[str, float] = dict.fromkeys(QUANTITIES, 1e-10)
# Fraction of the largest norm over the samples used as the denominator floor.
REL_FLOOR_FRACTION = 1e-3
# Forward dynamics solves with M: its round-off is about cond(M) · eps; an error
# below COND_SAFETY · cond(M) · eps is explained by conditioning alone.
COND_SAFETY = 10.0
EPS = float(np.finfo(float).eps)
# Per-body model comparison: masses/inertias read from the same text agree to
# round-off; anything above this relative difference is a modelling difference.
BODY_RTOL = 1e-9
# Quantities that carry dynamics (mass, inertia, gravity); a robot where none of them
# could be compared is "vacuous": its agreement would be 0 = 0.
DYNAMIC_QUANTITIES: tuple[str, ...] = tuple(q for q in QUANTITIES if q != "jacobian")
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
# Sampling ranges: base position (m), velocities (rad/s, m/s), accelerations.
BASE_POSITION_RANGE = 1.0
VELOCITY_RANGE = 1.0
ACCELERATION_RANGE = 1.0


@dataclass(frozen=True)
class RobotSource:
    """Where a robot comes from: one URDF (+ optional SRDF for armature)."""

    name: str
    urdf_path: str
    floating_base: bool = False
    srdf_path: str | None = None
    use_srdf_armature: bool = True
    source: str = "urdf"
    notes: tuple[str, ...] = ()


@dataclass
class Comparison:
    """One quantity compared for one pair over all samples."""

    quantity: str
    pair: str
    max_abs: float
    max_rel: float
    tolerance: float
    passed: bool
    worst_sample: int
    rel_per_sample: list[float] = field(default_factory=list)


@dataclass
class FindingRecord:
    """A named observation about the robot or a disagreement, in plain words."""

    kind: str
    body: str | None
    detail: str


@dataclass
class RobotResult:
    """Everything the command line and the report show about one robot."""

    name: str
    source: str
    nq: int
    nv: int
    status: str  # "agree" | "disagree" | "error" | "vacuous"
    error: str | None
    comparisons: list[Comparison] = field(default_factory=list)
    not_compared: list[dict[str, str]] = field(default_factory=list)
    findings: list[FindingRecord] = field(default_factory=list)
    urdf_path: str | None = None
    srdf_path: str | None = None
    floating_base: bool = False
    joint_names: list[str] = field(default_factory=list)
    dof_names: list[str] = field(default_factory=list)
    seed: int | None = None
    worst: dict[str, Any] = field(default_factory=dict)
    mass_matrix_delta: dict[str, list[list[float]]] = field(default_factory=dict)
    body_table: list[dict[str, Any]] = field(default_factory=list)
    conventions: dict[str, Any] = field(default_factory=dict)
    engines_loaded: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (see the schema in the README)."""
        return asdict(self)


def robot_seed(seed: int, name: str) -> int:
    """Per-robot seed: the run's seed mixed with a stable hash of the robot name, so
    that a robot's states do not depend on which other robots run or in what order."""
    return int(np.random.SeedSequence([seed, zlib.crc32(name.encode())]).generate_state(1)[0])


def sample_states(robot: Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` states (q, v, a) within joint limits; unit quaternions for a floating base."""
    rng = np.random.default_rng(seed)
    q = np.empty((n, robot.nq))
    if robot.floating_base:
        q[:, 0:3] = rng.uniform(-BASE_POSITION_RANGE, BASE_POSITION_RANGE, (n, 3))
        quat = rng.normal(size=(n, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    for j, joint in enumerate(robot.joints):
        lo = joint.lower if math.isfinite(joint.lower) else -math.pi
        hi = joint.upper if math.isfinite(joint.upper) else math.pi
        q[:, robot.base_nq + j] = rng.uniform(lo, hi, n)
    v = rng.uniform(-VELOCITY_RANGE, VELOCITY_RANGE, (n, robot.nv))
    a = rng.uniform(-ACCELERATION_RANGE, ACCELERATION_RANGE, (n, robot.nv))
    return q, v, a


def jacobian_links(robot: Robot) -> list[str]:
    """Links whose Jacobians are compared: the frame of every moving body."""
    start = 0 if robot.floating_base else 1
    return [robot.bodies[b].name for b in range(start, len(robot.bodies))]


# ------------------------------------------------------------------ evaluation --
def evaluate_ours(
    robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray, tau: np.ndarray
) -> dict[str, np.ndarray]:
    """Every quantity from our formulas, batched over the samples."""
    out: dict[str, np.ndarray] = {}
    out["mass_matrix"] = dyn.mass_matrix(robot, q)
    out["gravity"] = dyn.gravity_vector(robot, q)
    out["coriolis"] = dyn.coriolis_forces(robot, q, v)
    out["bias_forces"] = out["coriolis"] + out["gravity"]
    out["inverse_dynamics"] = np.einsum("bij,bj->bi", out["mass_matrix"], a) + out["bias_forces"]
    try:
        out["forward_dynamics"] = dyn.forward_dynamics(robot, q, v, tau)
    except np.linalg.LinAlgError:
        # D is singular (a massless moving body): no acceleration is defined.
        out["forward_dynamics"] = np.full_like(tau, np.nan)
    out["kinetic_energy"] = 0.5 * np.einsum("bi,bij,bj->b", v, out["mass_matrix"], v)
    out["potential_energy"] = dyn.potential_energy(robot, q)
    # Stacked (6 · n_links, nv) per sample, as the engines' Jacobians are stacked.
    J = link_jacobians(robot, q, jacobian_links(robot))
    out["jacobian"] = J.reshape(len(q), -1, robot.nv)
    return out


def evaluate_engine(
    engine: Any,
    links: Sequence[str],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
) -> dict[str, np.ndarray]:
    """Every quantity from an engine adapter, one state at a time."""
    n = len(q)
    calls: dict[str, Callable[[int], Any]] = {
        "mass_matrix": lambda i: engine.mass_matrix(q[i]),
        "bias_forces": lambda i: engine.bias_forces(q[i], v[i]),
        "gravity": lambda i: engine.gravity(q[i]),
        "coriolis": lambda i: engine.coriolis(q[i], v[i]),
        "inverse_dynamics": lambda i: engine.inverse_dynamics(q[i], v[i], a[i]),
        "forward_dynamics": lambda i: engine.forward_dynamics(q[i], v[i], tau[i]),
        "kinetic_energy": lambda i: engine.kinetic_energy(q[i], v[i]),
        "potential_energy": lambda i: engine.potential_energy(q[i]),
        "jacobian": lambda i: (
            np.concatenate(engine.jacobians(q[i], links), axis=0)
            if links
            else np.zeros((0, len(v[i])))
        ),
    }
    return {
        k: np.array([np.asarray(f(i), dtype=float) for i in range(n)]) for k, f in calls.items()
    }


def compare(
    quantity: str,
    pair: str,
    x: np.ndarray,
    y: np.ndarray,
    tol: np.ndarray | None = None,
    scale_floor: float = 0.0,
) -> Comparison:
    """Relative, norm-wise comparison over samples (see the module docstring).

    ``tol`` optionally gives a per-sample tolerance (forward dynamics: widened by the
    conditioning of M); the default is ``TOLERANCES[quantity]`` for every sample.
    ``scale_floor`` is the robot's own scale for the quantity (see
    :func:`quantity_floors`): a quantity that is zero by symmetry at every sample is
    then judged against the robot's scale, not against its own round-off.
    """
    n = x.shape[0]
    xs, ys = x.reshape(n, -1), y.reshape(n, -1)
    diff = np.linalg.norm(xs - ys, axis=1)
    scale = np.maximum(np.linalg.norm(xs, axis=1), np.linalg.norm(ys, axis=1))
    floor = max(REL_FLOOR_FRACTION * float(np.max(scale, initial=0.0)), scale_floor, 1e-300)
    rel = diff / np.maximum(scale, floor)
    tols = np.full(n, TOLERANCES[quantity]) if tol is None else np.asarray(tol)
    worst = int(np.argmax(rel / tols)) if n else 0
    max_rel = float(np.max(rel, initial=0.0))
    return Comparison(
        quantity,
        pair,
        float(np.max(diff, initial=0.0)),
        max_rel,
        float(np.max(tols, initial=TOLERANCES[quantity])),
        bool(np.all(rel <= tols)),
        worst,
        [float(r) for r in rel],
    )


def quantity_floors(robot: Robot, q: np.ndarray, M: np.ndarray) -> dict[str, float]:
    """The robot's natural scale of each quantity, times ``REL_FLOOR_FRACTION``.

    From our own values: ``‖M‖`` (largest over samples), the reach ``L`` (largest
    com distance from the root origin), total mass ``m`` and ``|g|``. Generalised
    forces: ``max(‖M‖·(1 rad/s²), m |g| L)``; Coriolis: ``‖M‖·(1 rad/s)²``;
    accelerations: 1 rad/s²; Jacobians: ``max(L, 1)``; energies: ``‖M‖·(1 rad/s)²``
    and ``m |g| L``.
    """
    M_norm = float(np.max(np.linalg.norm(M.reshape(len(M), -1), axis=1), initial=0.0))
    kin = forward_kinematics_batch(robot, q[:1])
    reach = float(np.max(np.linalg.norm(kin.com[0] - kin.p[0, 0], axis=1), initial=0.0))
    mg_l = robot.mass * float(np.linalg.norm(robot.gravity)) * reach
    force = max(M_norm, mg_l)
    scales = {
        "mass_matrix": M_norm,
        "bias_forces": force,
        "gravity": force,
        "coriolis": M_norm,
        "inverse_dynamics": force,
        "forward_dynamics": 1.0,
        "jacobian": max(reach, 1.0),
        "kinetic_energy": M_norm,
        "potential_energy": mg_l,
    }
    return {k: REL_FLOOR_FRACTION * v for k, v in scales.items()}


# ------------------------------------------------------------ model comparison --
def _combine_into_body(robot: Robot, b: int, per_link: dict[str, tuple[float, Any, Any]]):
    """Mass, com and inertia of our body ``b`` from per-link (mass, com, I) in link frames."""
    from .inertia import combine, rotate_inertia

    parts = []
    for f in robot.frames:
        if f.body != b or f.name not in per_link:
            continue
        m, c, I_ = per_link[f.name]
        R, p = f.placement[:3, :3], f.placement[:3, 3]
        parts.append((m, R @ np.asarray(c) + p, rotate_inertia(R, np.asarray(I_))))
    if not parts:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    return combine(parts)


def body_table(robot: Robot, pin_robot: Any, mj_robot: Any, urdf_path: str) -> list[dict[str, Any]]:
    """Per body: mass, com and inertia about the com in the body frame, from the raw
    URDF, our model, Pinocchio's model and MuJoCo's compiled model."""
    rows = []
    raw: dict[str, tuple[float, Any, Any]] = {}
    try:
        from .engines.mujoco_engine import urdf_inertials

        raw = {
            k: (u.mass, u.com_link, u.inertia_com_link)
            for k, u in urdf_inertials(urdf_path).items()
        }
    except Exception:  # noqa: BLE001 - the URDF column is optional
        raw = {}
    pin_by_link: dict[str, Any] = {}
    if pin_robot is not None:
        for bi in pin_robot.body_inertias():
            pin_by_link[bi.link_name] = bi
    mj_links: dict[str, tuple[float, Any, Any]] = {}
    if mj_robot is not None:
        for bi in mj_robot.body_inertias():
            mj_links[bi.link_name] = (bi.mass, bi.com_body, bi.inertia_com_body)
    for b, body in enumerate(robot.bodies):
        if b == 0 and not robot.floating_base:
            continue
        row: dict[str, Any] = {"body": body.name, "links": list(body.links)}
        entries = {"mtr_dyn": (body.mass, body.com, body.inertia)}
        if raw:
            entries["urdf"] = _combine_into_body(robot, b, raw)
        if body.name in pin_by_link:
            bi = pin_by_link[body.name]
            entries["pinocchio"] = (bi.mass, bi.com_body, bi.inertia_com_body)
        if mj_links:
            entries["mujoco"] = _combine_into_body(robot, b, mj_links)
        for k, (m, c, I_) in entries.items():
            row[k] = {
                "mass": float(m),
                "com": [float(x) for x in np.asarray(c)],
                "inertia": [[float(x) for x in r] for r in np.asarray(I_)],
            }
        row["differs"] = _differs(entries)
        rows.append(row)
    return rows


def _differs(entries: dict[str, tuple[float, Any, Any]]) -> list[str]:
    """Which sources differ from ours, beyond ``BODY_RTOL``."""
    m0, c0, I0 = entries["mtr_dyn"]
    out = []
    for k, (m, c, I_) in entries.items():
        if k == "mtr_dyn":
            continue
        scale_m = max(abs(m0), abs(m), 1e-300)
        scale_I = max(float(np.max(np.abs(I0))), float(np.max(np.abs(I_))), 1e-300)
        scale_c = max(float(np.max(np.abs(c0))), float(np.max(np.abs(c))), 1e-3)
        if (
            abs(m - m0) > BODY_RTOL * scale_m
            or np.max(np.abs(np.asarray(I_) - I0)) > BODY_RTOL * scale_I
            or (max(m, m0) > 0 and np.max(np.abs(np.asarray(c) - c0)) > BODY_RTOL * scale_c)
        ):
            out.append(k)
    return out


# ------------------------------------------------------------------ the check --
def load_source_model(src: RobotSource) -> Robot:
    """Our model of a source (armature from the SRDF when the source says so)."""
    armature = None
    if src.srdf_path and src.use_srdf_armature:
        from .io.registry import srdf_armature

        probe = load_urdf(src.urdf_path, src.floating_base)
        armature = {k: v for k, v in srdf_armature(src.srdf_path, probe.joint_names).items() if v}
    robot = load_urdf(src.urdf_path, src.floating_base, armature=armature)
    return robot.replace(name=src.name)


def check_robot(
    src: RobotSource, samples: int = 10, seed: int = 0, fix_inertias: bool = True
) -> RobotResult:
    """Cross-check one robot; never raises for a bad robot (it becomes an error row).

    Engine messages (MuJoCo's warnings, native output of any engine) are captured for
    the duration and become ``engine_log`` findings; nothing is printed.
    """
    from .engines.messages import captured_engine_messages

    with captured_engine_messages() as messages:
        res = _check_robot(src, samples, seed, fix_inertias, messages)
    _engine_log_findings(res, messages)
    return res


STATUSES: tuple[str, ...] = ("agree", "disagree", "vacuous", "error")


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
        robot = load_source_model(src)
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
        values["mtr_dyn"] = evaluate_ours(robot, q, v, a, tau)
    except (np.linalg.LinAlgError, MtrDynError) as exc:
        res.findings.append(FindingRecord("mtr_dyn_failed", None, f"{type(exc).__name__}: {exc}"))
    pin_robot = mj_robot = None
    engine_errors: list[str] = []
    from .engines import EngineError, load_pinocchio

    messages.drain()
    try:
        pin_robot = load_pinocchio(
            src.urdf_path,
            floating_base=src.floating_base,
            srdf_path=src.srdf_path if src.use_srdf_armature else None,
            joint_names=robot.joint_names,
        )
        values["pinocchio"] = evaluate_engine(pin_robot, links, q, v, a, tau)
        res.engines_loaded.append("pinocchio")
    except (EngineError, RuntimeError, ValueError, KeyError) as exc:
        # Pinocchio's own exception says only "not a valid URDF model"; urdfdom printed
        # the reason ("joint [j]: limit has no effort") on the native stderr.
        reasons = [line for line in messages.drain() if line.startswith("Error:")]
        why = f" (urdfdom: {'; '.join(r[6:].strip() for r in reasons)})" if reasons else ""
        engine_errors.append(f"pinocchio: {exc}{why}")
        res.findings.append(FindingRecord("engine_refused", None, f"pinocchio: {exc}{why}"))
    mj_robot = _load_mujoco(src, robot, res, fix_inertias, engine_errors)
    if mj_robot is not None:
        for link, ipos in mj_robot.sameframe_offsets().items():
            res.findings.append(
                FindingRecord(
                    "mujoco_sameframe",
                    link,
                    f"MuJoCo's compiler marked body {link!r} 'sameframe': its kinematics put "
                    f"the com at the body origin, dropping the offset {_fmt(ipos)} m that the "
                    "URDF gives (and body_ipos stores)",
                )
            )
        try:
            values["mujoco"] = evaluate_engine(mj_robot, links, q, v, a, tau)
            res.engines_loaded.append("mujoco")
        except (EngineError, ValueError, KeyError, RuntimeError) as exc:
            engine_errors.append(f"mujoco: {exc}")
    if "mtr_dyn" in values:
        res.engines_loaded.insert(0, "mtr_dyn")

    _compare_all(res, robot, values, q)
    res.conventions = conventions_applied(robot, pin_robot, mj_robot)
    try:
        res.body_table = body_table(robot, pin_robot, mj_robot, src.urdf_path)
    except Exception as exc:  # noqa: BLE001 - the table is diagnostic only
        res.findings.append(FindingRecord("body_table_failed", None, str(exc)))
    _diagnose(res, robot, values, q, v, a)
    if pin_robot is not None and "mtr_dyn" in values:
        if robot.nv <= CORIOLIS_MATRIX_MAX_NV:
            _coriolis_matrix_finding(res, robot, pin_robot, q, v)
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
    _record_worst(res, values, q, v, a)
    res.status, res.error = _status(res, engine_errors, "mtr_dyn" in values)
    res.seconds = time.perf_counter() - t0
    return res


def _compare_all(
    res: RobotResult, robot: Robot, values: dict[str, dict[str, np.ndarray]], q: np.ndarray
) -> None:
    """Every quantity of every pair; what cannot be compared goes to ``not_compared``."""
    fd_tol = None
    floors: dict[str, float] = {}
    if "mtr_dyn" in values:
        floors = quantity_floors(robot, q, values["mtr_dyn"]["mass_matrix"])
        fd_tol = _forward_dynamics_tolerance(res, values["mtr_dyn"]["mass_matrix"])
    massless = [f.body for f in robot.findings if f.kind == "massless_moving_body"]
    trivial = trivially_zero(robot)
    for pair in PAIRS:
        x_name, y_name = pair.split("~")
        missing = [n for n in (x_name, y_name) if n not in values]
        for quantity in QUANTITIES:
            if missing:
                _skip(res, quantity, pair, f"{' and '.join(missing)} gave no values")
                continue
            x, y = values[x_name][quantity], values[y_name][quantity]
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                bad = [n for n, arr in ((x_name, x), (y_name, y)) if not np.all(np.isfinite(arr))]
                why = f"; M is singular: moving bodies without mass {massless}" if massless else ""
                _skip(res, quantity, pair, f"{', '.join(bad)} gave non-finite values{why}")
                continue
            if quantity in trivial and not np.any(x) and not np.any(y):
                # 0 = 0 where the model has nothing that could make it nonzero is not
                # agreement. (A zero the physics gives, e.g. gravity on a horizontal
                # planar arm, is compared: a wrong axis or sign would show.)
                _skip(res, quantity, pair, trivial[quantity])
                continue
            fd = fd_tol if quantity == "forward_dynamics" else None
            res.comparisons.append(compare(quantity, pair, x, y, fd, floors.get(quantity, 0.0)))


def trivially_zero(robot: Robot) -> dict[str, str]:
    """Quantities that are zero by construction of the model, with the reason.

    No moving mass, inertia or armature: D = 0, so C q̇, T, τ are 0 (and q̈ undefined).
    No moving mass, or no gravity: g = 0 and P = 0.
    """
    start = 0 if robot.floating_base else 1
    moving = robot.bodies[start:]
    mass = sum(b.mass for b in moving)
    inertia = any(np.any(b.inertia) for b in moving) or bool(np.any(robot.armature))
    out: dict[str, str] = {}
    if mass == 0.0 and not inertia:
        why = "zero by construction: no moving body has mass, inertia or armature"
        out.update(dict.fromkeys(DYNAMIC_QUANTITIES, why))
    elif mass == 0.0 or not np.any(robot.gravity):
        why = "zero by construction: " + ("no moving mass" if mass == 0.0 else "no gravity")
        out.update(dict.fromkeys(("gravity", "potential_energy"), why))
    return out


def _skip(res: RobotResult, quantity: str, pair: str, reason: str) -> None:
    res.not_compared.append({"quantity": quantity, "pair": pair, "reason": reason})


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


def _engine_log_findings(res: RobotResult, messages: Any) -> None:
    """One ``engine_log`` finding per distinct engine message, with its count."""
    from .engines.messages import message_counts

    for channel, text, count in message_counts(messages):
        who = "MuJoCo warned" if channel == "mujoco" else "an engine printed"
        times = "once" if count == 1 else f"{count} times"
        res.findings.append(FindingRecord("engine_log", None, f"{who} {times}: {text}"))


def _load_mujoco(
    src: RobotSource, robot: Robot, res: RobotResult, fix_inertias: bool, errors: list[str]
) -> Any:
    """MuJoCo's model of ``src``, or None; a refusal becomes a finding with MuJoCo's
    message, and with ``fix_inertias`` the model is compiled again with bounds and
    the raw URDF inertias written back (what the importer changed: more findings)."""
    from .engines import EngineError, load_mujoco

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
        body = _body_in_message(robot, msg)
        res.findings.append(
            FindingRecord(
                "mujoco_refused",
                body,
                f"MuJoCo refused the URDF: {' '.join(msg.split())}{_urdf_values(src, body)}",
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
            FindingRecord("mujoco_importer_changed", link, _describe_change(change))
        )
    return mj_robot


def _urdf_values(src: RobotSource, link: str | None) -> str:
    """``; URDF <inertial> of 'link': mass .., com .., principal moments ..`` or ''."""
    if link is None:
        return ""
    from .engines.mujoco_engine import urdf_inertials

    try:
        raw = urdf_inertials(src.urdf_path).get(link)
    except (OSError, ValueError):
        return ""
    if raw is None:
        return ""
    moments = np.linalg.eigvalsh((raw.inertia_com_link + raw.inertia_com_link.T) / 2)
    return (
        f"; URDF <inertial> of {link!r}: mass {raw.mass:.6g} kg, com {_fmt(raw.com_link)} m, "
        f"principal moments {_fmt(moments)} kg m²"
    )


def _forward_dynamics_tolerance(res: RobotResult, M: np.ndarray) -> np.ndarray:
    """Per-sample tolerance of forward dynamics: solving with M loses up to
    cond(M)·eps in any implementation, so the tolerance is widened to
    ``COND_SAFETY · cond(M) · eps`` where that exceeds the plain one (a finding)."""
    conds = np.linalg.cond(M)
    fd_tol = np.maximum(TOLERANCES["forward_dynamics"], COND_SAFETY * conds * EPS)
    widened = np.isfinite(fd_tol) & (fd_tol > TOLERANCES["forward_dynamics"])
    if np.any(widened):
        res.findings.append(
            FindingRecord(
                "ill_conditioned_mass_matrix",
                None,
                f"cond(M) reaches {float(np.max(conds[widened])):.2e}: forward dynamics is "
                f"compared within {COND_SAFETY:g}·cond(M)·eps (up to "
                f"{float(np.max(fd_tol[widened])):.1e}) instead of "
                f"{TOLERANCES['forward_dynamics']:.0e}, the round-off bound of solving with M",
            )
        )
    return fd_tol


def _body_in_message(robot: Robot, msg: str) -> str | None:
    """The link MuJoCo's compiler error names (``Element name 'X', id N``), if ours."""
    import re

    m = re.search(r"Element name '([^']*)'", msg)
    return m.group(1) if m and m.group(1) in robot.link_names else None


def _describe_change(change: dict[str, Any]) -> str:
    parts = []
    for key, d in change.items():
        u, c = np.asarray(d["urdf"]), np.asarray(d["compiled"])
        parts.append(
            f"{key}: URDF {np.array2string(u, precision=4)} -> MuJoCo "
            f"{np.array2string(c, precision=4)}"
        )
    return "; ".join(parts)


def conventions_applied(robot: Robot, pin_robot: Any, mj_robot: Any) -> dict[str, Any]:
    """The convention maps this robot needed, in words and indices."""
    out: dict[str, Any] = {
        "free_flyer": (
            "Pinocchio q [p, qx, qy, qz, qw], v [Rᵀṗ, ω_base] (as mtr_dyn); MuJoCo qpos "
            "[p, qw, qx, qy, qz], qvel [ṗ_world, ω_base]: v = S v_mj, S = blkdiag(Rᵀ, I, P), "
            "M_mj = Sᵀ M S, bias needs the velocity-product term v_lin × ω"
            if robot.floating_base
            else "none (fixed base)"
        ),
        "continuous_joints": [j.name for j in robot.joints if j.kind == "continuous"],
        "armature": {robot.dof_names[i]: float(x) for i, x in enumerate(robot.armature) if x},
        "mimic_joints_independent": [j.name for j in robot.joints if j.mimic is not None],
    }
    if pin_robot is not None:
        idx = [int(i) for i in pin_robot.layout.v_index]
        out["pinocchio_v_index"] = idx
        out["pinocchio_order_differs"] = idx != sorted(idx)
    if mj_robot is not None:
        idx = [int(i) for i in mj_robot.layout.v_index]
        out["mujoco_v_index"] = idx
        out["mujoco_order_differs"] = idx != sorted(idx)
    return out


def _diagnose(
    res: RobotResult,
    robot: Robot,
    values: dict[str, dict[str, np.ndarray]],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
) -> None:
    """Name the cause of every failed comparison."""
    failed = [c for c in res.comparisons if not c.passed]
    if not failed:
        return
    differing = [row for row in res.body_table if row.get("differs")]
    for row in differing:
        for src in row["differs"]:
            o, t = row["mtr_dyn"], row[src]
            res.findings.append(
                FindingRecord(
                    "body_model_differs",
                    row["body"],
                    f"body {row['body']!r}: mtr_dyn mass {o['mass']:.6g} kg, com {_fmt(o['com'])}, "
                    f"inertia diag {_fmt(np.diag(o['inertia']))}; {src} mass {t['mass']:.6g} kg, "
                    f"com {_fmt(t['com'])}, inertia diag {_fmt(np.diag(t['inertia']))}",
                )
            )
    sameframe = [f.body for f in res.findings if f.kind == "mujoco_sameframe"]
    passed = {(c.quantity, c.pair) for c in res.comparisons if c.passed}
    for c in failed:
        names = c.pair.split("~")
        # Body rows compare every source with mtr_dyn: a row explains this pair when one
        # of the pair's sources differs from mtr_dyn (and mtr_dyn itself is the other,
        # or the two engines differ from it differently).
        bodies = sorted({r["body"] for r in differing if set(r["differs"]) & set(names)})
        causes = []
        if bodies:
            causes.append("bodies whose models differ: " + ", ".join(bodies))
        if "mujoco" in names and sameframe:
            causes.append(
                "MuJoCo drops the com offset of 'sameframe' bodies: "
                + ", ".join(str(b) for b in sameframe)
            )
        if not causes:
            if "mtr_dyn" in names and (c.quantity, "pinocchio~mujoco") in passed:
                causes.append(
                    "the body models agree and the engines agree with each other, "
                    "so the difference is in mtr_dyn's formula"
                )
            else:
                causes.append("the body models agree; no model difference explains it")
        res.findings.append(
            FindingRecord(
                "quantity_disagrees",
                None,
                f"{c.quantity} {c.pair}: max relative error {c.max_rel:.3e} (tolerance "
                f"{c.tolerance:.0e}) at sample {c.worst_sample}; " + "; ".join(causes),
            )
        )


def _fmt(x: Any) -> str:
    return np.array2string(np.asarray(x, dtype=float), precision=5, separator=", ")


def _coriolis_matrix_finding(
    res: RobotResult, robot: Robot, pin_robot: Any, q: np.ndarray, v: np.ndarray
) -> None:
    """Compare our Christoffel(+Hamel) C with Pinocchio's computeCoriolisMatrix."""
    n = min(len(q), 3)
    C_ours = dyn.coriolis_matrix(robot, q[:n], v[:n])
    Ddot = dyn.mass_matrix_rate(robot, q[:n], v[:n])
    rel_c = skew_res = skew_pin = 0.0
    for i in range(n):
        Cp = pin_robot.coriolis_matrix(q[i], v[i])
        scale = max(np.linalg.norm(Cp), np.linalg.norm(C_ours[i]), 1e-300)
        rel_c = max(rel_c, float(np.linalg.norm(Cp - C_ours[i]) / scale))
        dscale = max(np.linalg.norm(Ddot[i]), 1e-300)
        skew_res = max(skew_res, float(np.linalg.norm(Ddot[i] - C_ours[i] - C_ours[i].T) / dscale))
        skew_pin = max(skew_pin, float(np.linalg.norm(Ddot[i] - Cp - Cp.T) / dscale))
    same = rel_c <= TOLERANCES["coriolis"]
    res.findings.append(
        FindingRecord(
            "coriolis_matrix",
            None,
            ("equal to" if same else "differs from")
            + f" Pinocchio's computeCoriolisMatrix (max relative difference {rel_c:.2e} over {n} "
            f"samples); Ḋ = C + Cᵀ holds to {skew_res:.1e} for ours and {skew_pin:.1e} for "
            "Pinocchio's; C q̇ is unique and compared above"
            + (
                ""
                if same
                else " (the matrix is not unique: with base-frame quasi-velocities ours "
                "carries the Boltzmann-Hamel term −H(p_b))"
                if robot.floating_base
                else ""
            ),
        )
    )


def _record_worst(
    res: RobotResult,
    values: dict[str, dict[str, np.ndarray]],
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
) -> None:
    for c in res.comparisons:
        key = c.quantity
        best = res.worst.get(key)
        if best is None or c.max_rel > best["max_rel"]:
            i = c.worst_sample
            res.worst[key] = {
                "pair": c.pair,
                "max_rel": c.max_rel,
                "sample": i,
                "q": q[i].tolist(),
                "v": v[i].tolist(),
                "a": a[i].tolist(),
            }
    for pair in PAIRS:
        x_name, y_name = pair.split("~")
        if x_name in values and y_name in values:
            comp = next(
                (c for c in res.comparisons if c.pair == pair and c.quantity == "mass_matrix"), None
            )
            if comp is None:
                continue
            i = comp.worst_sample
            d = np.abs(values[x_name]["mass_matrix"][i] - values[y_name]["mass_matrix"][i])
            res.mass_matrix_delta[pair] = d.tolist()


# ------------------------------------------------------------------ many robots --
def versions() -> dict[str, str]:
    """Versions of everything that can change a result."""
    import importlib.metadata as md

    from . import __version__

    out = {"mtr_dyn": __version__, "python": platform.python_version(), "numpy": np.__version__}
    for dist, key in (
        ("pin", "pinocchio"),
        ("mujoco", "mujoco"),
        ("example-robot-data", "example-robot-data"),
        ("example-robot-data-loaders", "example-robot-data-loaders"),
    ):
        try:
            out[key] = md.version(dist)
        except md.PackageNotFoundError:
            out[key] = "not installed"
    return out


def standard_sources(names: Sequence[str] | None = None) -> list[RobotSource]:
    """Sources for robots of example-robot-data (all that have a URDF by default)."""
    from .io.registry import robot_record, standard_robots

    records = [robot_record(n) for n in names] if names else list(standard_robots())
    out = []
    for r in records:
        if r.urdf_path is None:
            out.append(
                RobotSource(
                    r.name,
                    str(r.sdf_path),
                    r.free_flyer,
                    None,
                    False,
                    "example-robot-data",
                    ("SDF only: no URDF to read",),
                )
            )
            continue
        out.append(
            RobotSource(
                r.name,
                str(r.urdf_path),
                r.free_flyer,
                str(r.srdf_path) if r.srdf_path else None,
                r.has_rotor_parameters,
                "example-robot-data",
                tuple(r.notes),
            )
        )
    return out


def textbook_sources(directory: str | Path) -> list[RobotSource]:
    """The textbook DH arms written out as URDF files in ``directory``."""
    from .atomic import write_text_atomic
    from .io.dh import to_urdf
    from .io.textbook import textbook_arms

    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for name, robot in textbook_arms().items():
        path = d / f"{name}.urdf"
        write_text_atomic(path, to_urdf(robot))
        out.append(RobotSource(f"textbook/{name}", str(path), False, None, False, "textbook DH"))
    return out


def _worker(args: tuple[RobotSource, int, int, bool]) -> dict[str, Any]:
    src, samples, seed, fix = args
    try:
        return check_robot(src, samples, seed, fix).to_json()
    except Exception as exc:  # noqa: BLE001 - one robot's crash must not lose the run
        return RobotResult(
            src.name, src.source, 0, 0, "error", f"internal error: {type(exc).__name__}: {exc}"
        ).to_json()


#: How often (s) the pool's waiting loop looks at the interrupt flag.
POLL_SECONDS = 0.1


def run_checks(
    sources: Sequence[RobotSource],
    samples: int,
    seed: int,
    *,
    jobs: int = 1,
    fix_inertias: bool = True,
    progress: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Check many robots, in ``jobs`` worker processes; results in the sources' order.

    ``progress`` is called with each robot's result as soon as it is finished (in the
    order they finish). A worker that dies (segfault, out of memory) turns its robot
    into an error row. Ctrl-C (SIGINT) stops the workers and raises
    :class:`KeyboardInterrupt` here, once, from this function's own code.
    """
    tasks = [(s, samples, seed, fix_inertias) for s in sources]
    results: list[dict[str, Any] | None] = [None] * len(tasks)

    def done(i: int, row: dict[str, Any]) -> None:
        results[i] = row
        if progress:
            progress(row)

    if jobs <= 1 or len(tasks) <= 1:
        for i, t in enumerate(tasks):
            done(i, _worker(t))
        return [r for r in results if r is not None]
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    lost = _run_pool(tasks, jobs, ctx, done)
    # A dead worker breaks the whole pool: rerun each lost robot alone, so that only
    # the one that kills its process becomes an error row.
    for i in sorted(lost):
        done(i, _worker_isolated(tasks[i], ctx))
    return [r for r in results if r is not None]


def _run_pool(
    tasks: list[tuple[RobotSource, int, int, bool]],
    jobs: int,
    ctx: Any,
    done: Callable[[int, dict[str, Any]], None],
) -> list[int]:
    """Run ``tasks`` on ``jobs`` spawned workers; returns the indices whose worker died.

    SIGINT reaches the whole process group. The workers ignore it (the disposition is
    inherited through spawn's exec), and the parent only sets a flag, so that no
    KeyboardInterrupt lands inside the executor's locks (that left it hung or raised
    "release unlocked lock"); the loop then stops the workers and raises.
    """
    import concurrent.futures as cf
    import signal
    import threading

    interrupted = threading.Event()
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if in_main else None
    lost: list[int] = []
    pool = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_ignore_sigint)
    try:
        if in_main:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # the spawned workers inherit this
        futs = {pool.submit(_worker, t): i for i, t in enumerate(tasks)}
        if in_main:
            signal.signal(signal.SIGINT, lambda *_: interrupted.set())
        pending = set(futs)
        while pending:
            finished, pending = cf.wait(pending, POLL_SECONDS, cf.FIRST_COMPLETED)
            if interrupted.is_set():
                raise KeyboardInterrupt
            for fut in finished:
                try:
                    row = fut.result()
                except Exception:  # noqa: BLE001 - BrokenProcessPool: a worker died
                    lost.append(futs[fut])
                    continue
                done(futs[fut], row)
    except BaseException:
        _stop_pool(pool)
        raise
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)
    pool.shutdown(wait=True)
    return lost


def _ignore_sigint() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_pool(pool: Any) -> None:
    """Cancel what has not started, end the running workers, and wait for them."""
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        proc.terminate()
    for proc in processes:
        proc.join(timeout=10)
    pool.shutdown(wait=True)


def _worker_isolated(task: tuple[RobotSource, int, int, bool], ctx: Any) -> dict[str, Any]:
    import concurrent.futures as cf

    with cf.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        try:
            return pool.submit(_worker, task).result()
        except Exception as exc:  # noqa: BLE001 - the worker process died
            return RobotResult(
                task[0].name,
                task[0].source,
                0,
                0,
                "error",
                f"worker process died: {type(exc).__name__}: {exc}",
            ).to_json()


def results_document(
    robots: list[dict[str, Any]], seed: int, samples: int, command: str = ""
) -> dict[str, Any]:
    """The JSON document: versions, seed, samples, tolerances, robots."""
    import datetime

    return {
        "versions": versions(),
        "seed": seed,
        "samples": samples,
        "tolerances": TOLERANCES,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": command,
        "robots": robots,
    }


__all__ = [
    "PAIRS",
    "QUANTITIES",
    "TOLERANCES",
    "Comparison",
    "FindingRecord",
    "RobotResult",
    "RobotSource",
    "check_robot",
    "results_document",
    "run_checks",
    "sample_states",
    "standard_sources",
    "textbook_sources",
    "versions",
]
