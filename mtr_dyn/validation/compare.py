"""Comparing a pair of implementations: relative norm-wise errors, floors, tolerances.

Relative error of a pair (x, y) at one sample: ``‖x − y‖ / max(‖x‖, ‖y‖, floor)``
with the Frobenius norm for matrices and the 2-norm for vectors; ``floor`` is
``REL_FLOOR_FRACTION`` times the largest norm of that quantity over all samples, so
that a sample where the quantity is nearly zero (gravity on a horizontal link) is
judged against the robot's scale and not against its own round-off. What cannot be
compared (not finite, zero by construction, an engine missing) goes to the result's
``not_compared`` list, never into agreement.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation import quantities
from mtr_dyn.validation.results import (
    DYNAMIC_QUANTITIES,
    IMPLEMENTATIONS,
    QUANTITIES,
    TOLERANCES,
    Comparison,
    FindingRecord,
    RobotResult,
    pairs_of,
)

# Fraction of the largest norm over the samples used as the denominator floor.
REL_FLOOR_FRACTION = 1e-3
# Forward dynamics solves with M: its round-off is about cond(M) · eps; an error
# below COND_SAFETY · cond(M) · eps is explained by conditioning alone.
COND_SAFETY = 10.0
EPS = float(np.finfo(float).eps)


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
    accelerations: 1 rad/s²; ∂g/∂q: ``m |g| L`` per rad; ∂τ/∂(q, q̇): as the forces
    (per rad, per rad/s); the forward-dynamics derivatives none (∂q̈/∂τ = D⁻¹ is never
    zero, and its scale is 1/D's, which a floor from ‖D‖ would misjudge); Jacobians:
    ``max(L, 1)``; energies: ``‖M‖·(1 rad/s)²`` and ``m |g| L``. Each quantity's
    scale and its reason are in its record (:data:`.quantities.TABLE`).
    """
    M_norm = float(np.max(np.linalg.norm(M.reshape(len(M), -1), axis=1), initial=0.0))
    kin = forward_kinematics_batch(robot, q[:1])
    reach = float(np.max(np.linalg.norm(kin.com[0] - kin.p[0, 0], axis=1), initial=0.0))
    mg_l = robot.mass * float(np.linalg.norm(robot.gravity)) * reach
    # The scales of ``quantities.SCALES``; each quantity names its own (its ``floor``).
    scales = {
        "inertia": M_norm,
        "force": max(M_norm, mg_l),
        "gravity_moment": mg_l,
        "unit": 1.0,
        "none": 0.0,
        "reach": max(reach, 1.0),
    }
    return {r.name: REL_FLOOR_FRACTION * scales[r.floor] for r in quantities.TABLE}


def forward_dynamics_tolerance(res: RobotResult, M: np.ndarray) -> np.ndarray:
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


#: How far from parallel (or perpendicular) a joint axis may be, in rad, and still be
#: read as the structure the file states: axes and rpy written as exact numbers compose
#: to ~1e-16 rad; a real tilt is 1e-6 rad and more. (A quantity skipped for its
#: structure is skipped only where every value is also zero, see STRUCTURAL_ZERO_RTOL.)
STRUCTURE_ANGLE_TOL = 1e-9
#: Largest value, against the quantity's natural scale (``quantity_floors`` / the floor
#: fraction), still read as the zero that the structure implies: round-off of a sum of
#: nv terms is ~nv·eps (1e-14 for 60 dofs); a real term a model gives is 1e-6 and above.
STRUCTURAL_ZERO_RTOL = 1e-10


def _world_axes(robot: Robot) -> list[np.ndarray]:
    """Each joint's axis in the root frame at q = 0 (the joint frame's rotation by the
    placements of its supporting joints; bodies are listed parents first)."""
    R = [np.eye(3) for _ in robot.bodies]
    axes = []
    for j in robot.joints:
        Rj = R[j.parent] @ j.placement[:3, :3]
        axes.append(Rj @ j.axis)
        R[j.child] = Rj
    return axes


def constant_mass_matrix(robot: Robot) -> str | None:
    """Why D(q) is the same at every q (so C ≡ 0 and Ḋ ≡ 0), or None.

    On a fixed base, bodies on different branches do not couple, a translation moves no
    axis and no inertia of what it carries, and one rotation about a fixed axis carries
    a rigid subtree whose inertia about that axis is constant. So D is constant when no
    joint is a ball and every revolute joint has no moving joint above or below it.
    (Anything else, e.g. a rotation above a translation, makes D depend on q.)
    """
    if robot.floating_base or not robot.joints or any(j.is_ball for j in robot.joints):
        return None
    n = len(robot.joints)
    related = [set(robot.support(j.parent)) for j in robot.joints]  # strict ancestors
    for k in range(n):  # descendants: k is an ancestor of them
        for d in range(n):
            if k in related[d]:
                related[k].add(d)
    for k, j in enumerate(robot.joints):
        if j.is_revolute and related[k]:
            return None
    kinds = sorted({"revolute" if j.is_revolute else "prismatic" for j in robot.joints})
    return (
        "zero by structure: D is constant (a fixed base whose moving joints are "
        + " and ".join(kinds)
        + " joints on independent branches, no rotation above or below another joint)"
    )


def zero_gravity_structure(robot: Robot) -> str | None:
    """Why g(q) = 0 at every q though the robot has mass and gravity, or None.

    On a fixed base, a rotation about the vertical keeps every axis's angle to gravity:
    with every revolute axis parallel to gravity (its moment a·(r × m g) = 0) and every
    prismatic axis perpendicular to it (a·m g = 0), no joint ever feels gravity.
    """
    if robot.floating_base or not robot.joints or any(j.is_ball for j in robot.joints):
        return None
    g = np.asarray(robot.gravity, dtype=float)
    if not np.any(g):
        return None
    g_hat = g / np.linalg.norm(g)
    for j, a in zip(robot.joints, _world_axes(robot), strict=True):
        cos = abs(float(a @ g_hat)) / max(float(np.linalg.norm(a)), 1e-300)
        off = np.arccos(min(cos, 1.0)) if j.is_revolute else np.arcsin(min(cos, 1.0))
        if off > STRUCTURE_ANGLE_TOL:
            return None
    return (
        "zero by structure: every revolute axis is parallel to gravity and every "
        "prismatic axis perpendicular to it, on a fixed base"
    )


def trivially_zero(robot: Robot) -> dict[str, str]:
    """Quantities that are zero by construction or by structure of the model, with the
    reason ("zero by construction: ..." or "zero by structure: ...").

    No moving mass, inertia or armature: D = 0, so C q̇, T, τ are 0 (and q̈ undefined).
    No moving mass, or no gravity: g = 0 and P = 0. A constant D
    (:func:`constant_mass_matrix`): C q̇ = 0. Axes that never feel gravity
    (:func:`zero_gravity_structure`): g = 0 and ∂g/∂q = 0.
    """
    start = 0 if robot.floating_base else 1
    moving = robot.bodies[start:]
    mass = sum(b.mass for b in moving)
    inertia = any(np.any(b.inertia) for b in moving) or bool(np.any(robot.armature))
    out: dict[str, str] = {}
    if mass == 0.0 and not inertia:
        why = "zero by construction: no moving body has mass, inertia or armature"
        out.update(dict.fromkeys(DYNAMIC_QUANTITIES, why))
        return out
    if mass == 0.0 or not np.any(robot.gravity):
        why = "zero by construction: " + ("no moving mass" if mass == 0.0 else "no gravity")
        out.update(dict.fromkeys(quantities.GRAVITATIONAL_NAMES, why))
    elif (why := zero_gravity_structure(robot)) is not None:
        out.update({"gravity": why, "gravity_derivatives": why})
    if (why := constant_mass_matrix(robot)) is not None:
        out["coriolis"] = why
    return out


def _is_zero(x: np.ndarray, quantity: str, reason: str, floors: Mapping[str, float]) -> bool:
    """Whether ``x`` is the zero ``reason`` says: exactly, for a zero by construction;
    within STRUCTURAL_ZERO_RTOL of the quantity's natural scale, for a zero by
    structure (an engine's round-off on it is no agreement, a real value is compared)."""
    if not reason.startswith("zero by structure"):
        return not np.any(x)
    scale = floors.get(quantity, 0.0) / REL_FLOOR_FRACTION
    return bool(np.max(np.abs(x), initial=0.0) <= STRUCTURAL_ZERO_RTOL * scale)


def _finite_differences() -> str:
    """The ``derivative_method`` of a finite-difference engine (read when an engine
    reports a method: the module comes with the engines' derivatives)."""
    from mtr_dyn.engines import derivative_methods

    return str(derivative_methods.FINITE_DIFFERENCES)


def finite_difference_rtol() -> float:
    """``MUJOCO_FD_RTOL``: the engines' named tolerance of finite-difference
    derivatives (derived there from the step and the robot's scale)."""
    from mtr_dyn.engines import derivative_methods

    return float(derivative_methods.MUJOCO_FD_RTOL)


def finite_difference_step() -> float:
    """``MUJOCO_FD_STEP``: the step of the engines' finite differences."""
    from mtr_dyn.engines import derivative_methods

    return float(derivative_methods.MUJOCO_FD_STEP)


def finite_difference_pairs(methods: Mapping[str, str], pairs: Sequence[str]) -> list[str]:
    """The ``pairs`` with an implementation whose ``derivative_method`` (``methods``:
    implementation -> method) is finite differences."""
    others = {m for n, m in methods.items() if n != "mtr_dyn"}
    if not others:
        return []
    fd = {n for n, m in methods.items() if m == _finite_differences()}
    return [p for p in pairs if fd & set(p.split("~"))]


# Largest tolerance a finite-difference comparison may have: a dropped or transposed
# term gives 1e-2 and more (the engines' measurement next to MUJOCO_FD_RTOL); above
# 1e-3 the comparison could no longer tell such a slip from the differences' own error.
FD_MAX_RTOL = 1e-3


def _fd_too_coarse(quantity: str, tol: float) -> str:
    return (
        f"the finite-difference reference's {quantity} is too coarse here: cond(D)·eps/step "
        f"reaches {tol:.1e} (above {FD_MAX_RTOL:.0e}), which no longer tells a formula "
        "slip from the differences' error"
    )


def _unavailable_reason(res: RobotResult, quantity: str, pair: str) -> str:
    """Why a pair whose implementations both gave values lacks ``quantity``."""
    got = [res.quantities_unavailable.get(n, {}).get(quantity) for n in pair.split("~")]
    reasons = [r for r in got if r]
    return "; ".join(dict.fromkeys(reasons)) or f"{pair}: {quantity} not evaluated"


def compare_all(
    res: RobotResult,
    robot: Robot,
    values: dict[str, dict[str, np.ndarray]],
    q: np.ndarray,
    implementations: Sequence[str] = IMPLEMENTATIONS,
) -> None:
    """Every quantity of every pair of the selected ``implementations``; what cannot be
    compared goes to ``not_compared`` (a pair with an implementation that gave no
    values: with ``res.engines_absent``'s reason; an implementation that was not
    selected is not listed)."""
    fd_tol = conds = None
    floors: dict[str, float] = {}
    selected = pairs_of(implementations)
    res.finite_difference_pairs = finite_difference_pairs(res.derivative_methods, selected)
    fd_pairs = set(res.finite_difference_pairs)
    if "mtr_dyn" in values:
        floors = quantity_floors(robot, q, values["mtr_dyn"]["mass_matrix"])
        fd_tol = forward_dynamics_tolerance(res, values["mtr_dyn"]["mass_matrix"])
        conds = np.linalg.cond(values["mtr_dyn"]["mass_matrix"])
    massless = [f.body for f in robot.findings if f.kind == "massless_moving_body"]
    trivial = trivially_zero(robot)
    for pair in selected:
        x_name, y_name = pair.split("~")
        missing = [n for n in (x_name, y_name) if n not in values]
        why_missing = "; ".join(
            res.engines_absent.get(n) or f"{n} gave no values" for n in missing
        )
        for quantity in QUANTITIES:
            if missing:
                _skip(res, quantity, pair, why_missing)
                continue
            if quantity not in values[x_name] or quantity not in values[y_name]:
                _skip(res, quantity, pair, _unavailable_reason(res, quantity, pair))
                continue
            x, y = values[x_name][quantity], values[y_name][quantity]
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
                bad = [n for n, arr in ((x_name, x), (y_name, y)) if not np.all(np.isfinite(arr))]
                why = f"; M is singular: moving bodies without mass {massless}" if massless else ""
                _skip(res, quantity, pair, f"{', '.join(bad)} gave non-finite values{why}")
                continue
            if (
                quantity in trivial
                and _is_zero(x, quantity, trivial[quantity], floors)
                and _is_zero(y, quantity, trivial[quantity], floors)
            ):
                # 0 = 0 where the model has nothing that could make it nonzero is not
                # agreement, nor is round-off on a zero its structure implies. (A zero
                # of a state, e.g. gravity on a horizontal planar arm, is compared: a
                # wrong axis or sign would show; so is a nonzero value where the
                # structure says zero.)
                _skip(res, quantity, pair, trivial[quantity])
                continue
            tol = pair_tolerance(quantity, pair in fd_pairs, fd_tol, len(x), conds)
            if pair in fd_pairs and tol is not None and np.max(tol) > FD_MAX_RTOL:
                _skip(res, quantity, pair, _fd_too_coarse(quantity, float(np.max(tol))))
                continue
            res.comparisons.append(compare(quantity, pair, x, y, tol, floors.get(quantity, 0.0)))


def pair_tolerance(
    quantity: str,
    finite_difference: bool,
    cond_tol: np.ndarray | None,
    n: int,
    conds: np.ndarray | None = None,
) -> np.ndarray | None:
    """Per-sample tolerance of one pair, or None for ``TOLERANCES[quantity]``.

    Forward dynamics and its derivatives (∂q̈/∂τ = D⁻¹) solve with D: ``cond_tol``
    (:func:`forward_dynamics_tolerance`). A derivative compared with a
    finite-difference reference: at least :func:`finite_difference_rtol`; its
    forward-dynamics derivatives differentiate a q̈ that carries up to cond(D)·eps
    relative error, amplified by 1/h in the difference (the derivation next to
    ``MUJOCO_FD_RTOL``), so also at least ``cond(D)·eps / MUJOCO_FD_STEP`` per sample
    (``conds``: cond(D) per sample).
    """
    record = quantities.BY_NAME[quantity]
    tol = cond_tol if record.solves_with_mass_matrix else None
    if finite_difference and record.derivative:
        base = np.full(n, TOLERANCES[quantity]) if tol is None else np.asarray(tol)
        tol = np.maximum(base, finite_difference_rtol())
        if record.solves_with_mass_matrix and conds is not None:
            amplified = np.asarray(conds) * EPS / finite_difference_step()
            tol = np.maximum(tol, np.where(np.isfinite(amplified), amplified, tol))
    return tol


def _skip(res: RobotResult, quantity: str, pair: str, reason: str) -> None:
    res.not_compared.append({"quantity": quantity, "pair": pair, "reason": reason})
