"""Fault injection: the textbook mistakes, each put into our side of the cross-check.

A validation suite is only worth what it can catch. Each :class:`Fault` below
reproduces one mistake people really make in these formulas (or in the maps to
the engines) and says where it is observable; :func:`run_fault_injection` runs the
cross-check of :mod:`mtr_dyn.validation` with the fault in place (with every
reference engine the check loads), one fault at a time, and reports which quantity and
pair caught it and by how many orders of magnitude above the tolerance, and, per
reference engine, whether the pair mtr_dyn~engine caught it.

A fault is a function from :class:`~mtr_dyn.validation.implementations.Implementations`
(what the check compares) to Implementations with one member wrapped; the check
receives it as ``implementations=``, and nothing of the library is replaced at run
time. Faults wrap only members that stay stable while the library's internals change
(no private function of :mod:`mtr_dyn.dynamics.euler_lagrange` is touched):

* **model faults** wrap ``load_source_model``, altering the
  :class:`~mtr_dyn.model.robot.Robot` the check loads (``robot.replace(...)``): gravity
  sign, armature, inertia about the origin, inertial rpy ignored, a forest's trees
  chained into one; or hand our MJCF reader a mistaken quaternion order. Every formula
  of the library then sees the faulty model.
* **formula faults** wrap ``evaluate_ours``, replacing the quantities the
  mistake corrupts by a small re-implementation of the lecture's formula with the
  mistake in it (below: :func:`lecture_mass_gravity`, which gives the library's
  values to round-off when no mistake is asked for), and re-derive from them every
  quantity that depends on them (``b = C q̇ + g``, ``τ = D a + b``,
  ``a = D⁻¹(τ − b)``, ``K = ½ vᵀ D v``).
* the **derivative fault** (issue 14) takes ours' ∂τ/∂q apart with
  ``derivatives.inverse_dynamics_derivative_terms`` and drops the ∂D/∂q · q̈ term,
  re-deriving ∂q̈/∂q = −D⁻¹ ∂τ/∂q from it.
* **convention faults** replace one map of ``conventions`` (continuous angles, joint
  matching by name), which the reference loaders hand to the engine adapters.
* the **pseudo-inverse** is not one of the cross-checked quantities: it gets its own
  comparison, ``J⁺`` from the ``pinv`` member (:func:`mtr_dyn.kinematics.pseudoinverse.pinv`)
  of our Jacobian against ``numpy.linalg.pinv`` of Pinocchio's (:func:`pinv_comparison`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mtr_dyn import validation as cc
from mtr_dyn.engines.base import ENGINES
from mtr_dyn.model.robot import DEFAULT_GRAVITY
from mtr_dyn.validation import quantities, sources
from mtr_dyn.validation.faults.mistakes import (
    Mistake,
    ball_axes_in_parent_frame,
    christoffel_slip,
    conventions_fault,
    cos_sin_from_acos,
    dD_term_dropped,
    formula_fault,
    index_by_position,
    inertia_about_origin,
    inertial_rpy_ignored,
    lecture_mass_gravity,
    mesh_inertia_about_origin,
    mesh_refquat_dropped,
    mjcf_mesh_fault,
    mjcf_quat_xyzw,
    model_fault,
    next_joint_axes,
    ours_fault,
    pinv_fault,
    quaternion_wxyz,
    trees_chained,
)
from mtr_dyn.validation.implementations import DEFAULT, Implementations

Array = NDArray[np.float64]

# Safety factor of the pseudo-inverse comparison: for a full-rank J perturbed by
# ΔJ, ‖ΔJ⁺‖/‖J⁺‖ ≤ μ cond(J) ‖ΔJ‖/‖J‖ with μ ≤ 3 (Wedin), and our J agrees with the
# engine's within TOLERANCES["jacobian"]; so J⁺ must agree within 3·cond(J)·that.
PINV_MU = 3.0


@dataclass(frozen=True)
class Fault:
    """One injected mistake.

    Attributes:
        name: short identifier.
        description: the mistake, in the lecture's notation.
        robots: robots of the CI subset where the mistake is observable.
        quantities: the cross-checked quantities the mistake corrupts (one of them must
            fail for the fault to count as caught by its quantity).
        apply: the mistake put in place: Implementations -> Implementations with the
            member it concerns wrapped (see :meth:`implementations`).
    """

    name: str
    description: str
    robots: tuple[str, ...]
    quantities: tuple[str, ...]
    apply: Mistake

    def implementations(self, base: Implementations = DEFAULT) -> Implementations:
        """``base`` with this mistake in place. From :data:`DEFAULT`, the record carries
        the recipe that rebuilds it by the fault's name in a worker process."""
        if base is DEFAULT:
            return faulty_implementations(self.name)
        return self.apply(base)


# What a mistake in D, C q̇, g or ∂τ/∂q corrupts: the fault groups of the table.
_DYN = quantities.fault_group("mass_matrix")
_BIAS = quantities.fault_group("coriolis")
_GRAV = quantities.fault_group("gravity")
_DERIV = quantities.fault_group("inverse_dynamics_derivatives")

FAULTS: tuple[Fault, ...] = (
    Fault(
        "christoffel_index_slip",
        "ERRATA 1: first Christoffel term ∂d_kj/∂q_j instead of ∂d_kj/∂q_i",
        ("panda",),
        _BIAS,
        ours_fault(christoffel_slip),
    ),
    Fault(
        "dD_term_dropped",
        "∂D term of ∂τ/∂q dropped: ∂τ/∂q = ∂(C q̇)/∂q + ∂g/∂q without ∂D/∂q · q̈ "
        "(and ∂q̈/∂q = −D⁻¹ ∂τ/∂q from it)",
        ("panda",),
        _DERIV,
        ours_fault(dD_term_dropped),
    ),
    Fault(
        "pinv_transposed_svd",
        "ERRATA 2: J⁺ = Uᵀ Σ⁺ V instead of V Σ⁺ Uᵀ (square J: the shapes fit)",
        ("ur5",),
        ("pseudo_inverse",),
        pinv_fault,
    ),
    Fault(
        "inertia_not_rotated",
        "D with the body-frame I_i where R_i I_i R_iᵀ (world frame) belongs",
        ("panda",),
        _DYN,
        formula_fault(rotate_inertia=False),
    ),
    Fault(
        "inertia_about_origin",
        "inertia about the link frame origin used as if about the com "
        "(I_c + m(|c|²1 − ccᵀ))",
        ("panda",),
        _DYN + ("coriolis",),
        model_fault(inertia_about_origin),
    ),
    Fault(
        "inertial_rpy_ignored",
        "<inertial><origin rpy> dropped: the tensor left in its own axes",
        ("tiago_pro",),
        _DYN + ("coriolis",),
        model_fault(inertial_rpy_ignored),
    ),
    Fault(
        "gravity_sign",
        "gravity vector +9.81 ẑ instead of −9.81 ẑ",
        ("panda",),
        _GRAV,
        model_fault(lambda r: r.replace(gravity=-np.asarray(r.gravity))),
    ),
    Fault(
        "z_i_for_z_im1",
        "Jacobian column of joint i built from z_i, o_i (the next joint's axis and origin) "
        "where z_{i-1}, o_{i-1} (the joint's own) belong; D and g built from those columns",
        ("panda",),
        ("jacobian",) + _DYN + ("gravity",),
        formula_fault(kinematics=next_joint_axes),
    ),
    Fault(
        "quaternion_wxyz",
        "free-flyer quaternion read as (w, x, y, z) where q stores (x, y, z, w)",
        ("solo12",),
        ("jacobian", "gravity", "potential_energy"),
        quaternion_wxyz,
    ),
    Fault(
        "base_velocity_world",
        "free-flyer linear velocity taken as ṗ_world instead of Rᵀ ṗ (base frame) "
        "in the Jacobian columns, hence in D and g",
        ("solo12",),
        ("jacobian", "gravity") + _DYN,
        formula_fault(base_linear_world=True),
    ),
    Fault(
        "armature_ignored",
        "SRDF rotor inertia (armature I_rotor n²) left off the diagonal of D",
        ("talos_arm",),
        _DYN,
        model_fault(lambda r: r.replace(armature=np.zeros(r.nv))),
    ),
    Fault(
        "continuous_from_cos",
        "continuous joint angle read as acos(cos θ) instead of atan2(sin θ, cos θ) "
        "in the map to Pinocchio's (cos, sin)",
        ("double_pendulum_continuous",),
        ("gravity", "jacobian", "potential_energy", "bias_forces"),
        conventions_fault("cos_sin_from_angle", cos_sin_from_acos),
    ),
    Fault(
        "joints_by_position",
        "engine joints matched to ours by position instead of by name",
        ("a1",),
        ("mass_matrix", "gravity", "jacobian"),
        conventions_fault("index_by_name", index_by_position),
    ),
    Fault(
        "mjcf_quat_xyzw",
        "an MJCF quat read as (x, y, z, w) where MuJoCo writes (w, x, y, z), in our "
        "MJCF reader (body frames and inertial axes)",
        ("mtr_dyn/spherical_pendulums",),
        ("mass_matrix", "gravity", "jacobian"),
        mjcf_quat_xyzw,
    ),
    Fault(
        "forest_trees_chained",
        "a forest (several trees under the fixed world) read as one tree: each tree hung "
        "from the previous tree's root body, so that D couples the trees",
        ("dm_control/ball_in_cup",),
        _DYN + ("gravity", "jacobian"),
        model_fault(trees_chained),
    ),
    Fault(
        "loader_root_rotation_ignored",
        "the as-loaded model rebuilt without the rotation human's loader gives its "
        "free-flyer placement (gravity left in the URDF's axes)",
        ("human (as loaded)",),
        _GRAV,
        model_fault(lambda robot: robot.replace(gravity=np.array(DEFAULT_GRAVITY))),
    ),
)


#: Faults observable only on robots with ball joints. No URDF of the standard set
#: has one, so they are not in :data:`FAULTS` (whose robots come from
#: ``validation.standard_sources``); tests/validation/faults/test_ball_faults.py checks them against
#: Pinocchio on hand-built trees. To put one in the report's table, give it the
#: name of a standard source with ball joints (an MJCF model) in ``robots`` and
#: append it to FAULTS.
BALL_FAULTS: tuple[Fault, ...] = (
    Fault(
        "ball_velocity_parent_frame",
        "ball-joint angular velocity taken in the parent (joint) frame, columns "
        "R_parent P e_a, where Pinocchio's and MuJoCo's child frame R_child e_a belongs; "
        "the Jacobians, D and g built from those columns",
        (),
        ("jacobian",) + _DYN + ("gravity",),
        formula_fault(kinematics=ball_axes_in_parent_frame),
    ),
)


#: Faults in our reading of mesh inertia (issue 21), observable only on an MJCF model
#: whose moving bodies take their inertia from meshes. Of the default report's models
#: only dm_control/dog has one, its largest row; they are kept out of :data:`FAULTS`
#: (each fault checks its robots again) and tests/validation/faults/test_mesh_faults.py
#: shows each caught by the cross-check against MuJoCo on a small mesh model. Give one
#: ``robots`` and append it to FAULTS to put it in the report's table.
MESH_FAULTS: tuple[Fault, ...] = (
    Fault(
        "mesh_inertia_about_origin",
        "a mesh's inertia taken about the mesh origin instead of its centroid "
        "(I_c + V(|c|²1 − ccᵀ) per unit density, the centre kept)",
        (),
        _DYN + ("coriolis",),
        mjcf_mesh_fault(mesh_inertia_about_origin),
    ),
    Fault(
        "mesh_refquat_dropped",
        "a <mesh refquat> dropped: the solid left turned in its geom frame (centre and "
        "axes with it)",
        (),
        _DYN + ("coriolis", "gravity"),
        mjcf_mesh_fault(mesh_refquat_dropped),
    ),
)


# ------------------------------------------------------------ the extra check --
def faulty_implementations(name: str) -> Implementations:
    """:data:`DEFAULT` with the fault ``name`` (of :data:`FAULTS`, :data:`BALL_FAULTS` or
    :data:`MESH_FAULTS`) in place; how a worker process re-creates a fault's record (its
    ``recipe``)."""
    fault = {f.name: f for f in (*FAULTS, *BALL_FAULTS, *MESH_FAULTS)}[name]
    return fault.apply(DEFAULT).with_recipe(faulty_implementations, name)


def pinv_comparison(
    src: cc.RobotSource, samples: int, seed: int, implementations: Implementations = DEFAULT
) -> cc.Comparison:
    """``J⁺`` of our tool Jacobian (the ``pinv`` of ``implementations``, by default
    ``mtr_dyn.kinematics.pseudoinverse.pinv``) against ``numpy.linalg.pinv`` of
    Pinocchio's, at the check's states.

    Tool: the last link of :func:`mtr_dyn.validation.jacobian_links`. Per-sample
    tolerance ``PINV_MU · cond(J) · TOLERANCES["jacobian"]`` (see ``PINV_MU``). A J⁺
    of the wrong shape is a failed comparison with infinite error.
    """
    from mtr_dyn.engines import load_pinocchio
    from mtr_dyn.kinematics.jacobian import geometric_jacobian

    robot = implementations.load_source_model(src)
    q, _, _ = cc.sample_states(robot, samples, cc.robot_seed(seed, src.name))
    link = cc.jacobian_links(robot)[-1]
    pin = load_pinocchio(
        src.urdf_path, floating_base=src.floating_base, joint_names=robot.joint_names
    )
    J_ours = np.asarray(geometric_jacobian(robot, q, link))
    J_pin = np.array([pin.jacobian(qi, link) for qi in q])
    ref = np.linalg.pinv(J_pin)
    tol = PINV_MU * np.linalg.cond(J_pin) * cc.TOLERANCES["jacobian"]
    try:
        ours = np.asarray(implementations.pinv(J_ours))
        if ours.shape != ref.shape:
            raise ValueError(f"J⁺ has shape {ours.shape[1:]}, expected {ref.shape[1:]}")
    except ValueError:
        n = len(q)
        return cc.Comparison(
            "pseudo_inverse", "mtr_dyn~pinocchio", math.inf, math.inf,
            float(np.max(tol)), False, 0, [math.inf] * n,
        )
    comp = cc.compare("jacobian", "mtr_dyn~pinocchio", ours, ref, tol)
    return dataclasses.replace(comp, quantity="pseudo_inverse")


# ---------------------------------------------------------------- running --
#: The reference engines of the per-reference columns, where ``results`` does not name
#: them yet (``validation.results.REFERENCE_ENGINES`` of issue 12).
REFERENCES: tuple[str, ...] = tuple(rec.name for rec in ENGINES)


def _reference_engines() -> tuple[str, ...]:
    from mtr_dyn.validation import results

    return tuple(getattr(results, "REFERENCE_ENGINES", REFERENCES))


def _orders(c: cc.Comparison) -> float | None:
    """log10(max_rel / tolerance) of a comparison (None: exactly equal values)."""
    if not math.isfinite(c.max_rel):
        return math.inf
    if c.max_rel <= 0:
        return None
    return math.log10(c.max_rel / c.tolerance)


def by_reference(
    res: cc.RobotResult, comps: Sequence[cc.Comparison], expected: Sequence[str] | None
) -> dict[str, dict[str, Any]]:
    """Per reference engine: did the pair ``mtr_dyn~<engine>`` catch the fault?

    ``state`` is "caught" (a comparison of the pair failed: the one furthest above its
    tolerance is given), "missed" (the pair compared the fault's ``expected`` quantities
    and every one passed: the closest to its tolerance is given) or "not compared" (the
    engine gave no values, or the pair compared none of ``expected``: ``reason``). The
    engines are the reference engines, then any other that a pair of ``res`` names, so
    the columns follow however many engines the check loaded.
    """
    pairs = [c.pair for c in res.comparisons] + [n["pair"] for n in res.not_compared]
    named = [n for p in pairs for n in p.split("~")]
    engines = list(_reference_engines())
    engines += [n for n in dict.fromkeys(named) if n != "mtr_dyn" and n not in engines]
    absent = dict(getattr(res, "engines_absent", None) or {})
    out: dict[str, dict[str, Any]] = {}
    for engine in engines:
        pair = f"mtr_dyn~{engine}"
        mine = [c for c in comps if c.pair == pair]
        failed = [c for c in mine if not c.passed]
        relevant = [c for c in mine if expected is None or c.quantity in expected]
        if failed or relevant:
            worst = max(failed or relevant, key=lambda c: c.max_rel / c.tolerance)
            out[engine] = {
                "state": "caught" if failed else "missed", "pair": pair,
                "quantity": worst.quantity, "max_rel": worst.max_rel,
                "tolerance": worst.tolerance, "orders_above_tolerance": _orders(worst),
            }
            continue
        skipped = [n["reason"] for n in res.not_compared if n["pair"] == pair]
        if mine:
            reason = f"{pair} compared none of the fault's quantities ({', '.join(expected or [])})"
        elif engine in absent:
            reason = absent[engine]
        elif skipped:
            reason = skipped[0]
        else:
            reason = f"{engine} was not in this run (not selected, or not installed)"
        out[engine] = {"state": "not compared", "pair": pair, "reason": reason}
    return out


def _summary(
    res: cc.RobotResult, extra: Sequence[cc.Comparison], expected: Sequence[str] | None = None
) -> dict[str, Any]:
    comps = list(res.comparisons) + list(extra)
    failed = [c for c in comps if not c.passed]
    row: dict[str, Any] = {
        "robot": res.name,
        "status": res.status,
        "error": res.error,
        "caught": bool(failed),
        "caught_by_quantity": None,
        "caught_by_pair": None,
        "max_rel": None,
        "tolerance": None,
        "orders_above_tolerance": None,
        "failed": sorted({(c.quantity, c.pair) for c in failed}),
        "engines_loaded": list(res.engines_loaded),
        "by_reference": by_reference(res, comps, expected),
        "body": named_body(res),
    }
    if failed:
        worst = max(failed, key=lambda c: c.max_rel / c.tolerance)
        row.update(
            caught_by_quantity=worst.quantity,
            caught_by_pair=worst.pair,
            max_rel=worst.max_rel,
            tolerance=worst.tolerance,
            orders_above_tolerance=(
                math.log10(worst.max_rel / worst.tolerance)
                if math.isfinite(worst.max_rel)
                else math.inf
            ),
        )
    row["failed"] = [list(x) for x in row["failed"]]
    return row


def named_body(res: cc.RobotResult) -> str | None:
    """The body the check names for a fault in ours: the first body of the top cause
    whose engine is mtr_dyn (:mod:`mtr_dyn.validation.causes`), else None."""
    return next((c["bodies"][0] for c in res.causes if c["engine"] == "mtr_dyn"), None)


#: Relative change of a body's mass, com or inertia that counts as the fault touching
#: it: the faults change a model by a mistake (a percent and more), and a model read
#: twice from the same file gives the same bits.
TOUCHED_RTOL = 1e-12


def touched_bodies(src: cc.RobotSource, implementations: Implementations) -> list[str]:
    """The bodies whose mass, com or inertia the implementations' model changes against
    the right one's (a model fault; [] for a fault elsewhere or a model that does not
    load)."""
    try:
        right = DEFAULT.load_source_model(src)
        faulty = implementations.load_source_model(src)
    except Exception:  # noqa: BLE001 - then the row's error says why
        return []
    theirs = {b.name: b for b in faulty.bodies}
    out = []
    for b in right.bodies:
        f = theirs.get(b.name)
        if f is None:
            continue
        scale = max(abs(b.mass), float(np.max(np.abs(b.inertia))), 1e-300)
        if (abs(f.mass - b.mass) > TOUCHED_RTOL * scale
                or np.max(np.abs(f.inertia - b.inertia)) > TOUCHED_RTOL * scale
                or np.max(np.abs(f.com - b.com)) > TOUCHED_RTOL * max(
                    float(np.max(np.abs(b.com))), 1e-3)):
            out.append(b.name)
    return out


def _check(src: cc.RobotSource, samples: int, seed: int, with_pinv: bool,
           expected: Sequence[str] | None = None,
           implementations: Implementations = DEFAULT) -> dict[str, Any]:
    res = cc.check_robot(src, samples, seed, implementations=implementations)
    # The pseudo-inverse is compared against Pinocchio built from a URDF.
    with_pinv = with_pinv and src.source not in (sources.MJCF, sources.AS_LOADED)
    extra = [pinv_comparison(src, samples, seed, implementations)] if with_pinv else []
    row = _summary(res, extra, expected)
    row["touched_bodies"] = (
        [] if implementations is DEFAULT else touched_bodies(src, implementations)
    )
    return row


def run_baseline(
    robots: Sequence[str], samples: int = 4, seed: int = 0,
    implementations: Implementations = DEFAULT,
) -> list[dict[str, Any]]:
    """The unmodified code on ``robots`` (with the pseudo-inverse comparison): every row
    must have ``caught`` False for the fault table to mean anything."""
    return [
        _check(src, samples, seed, True, implementations=implementations)
        for src in sources.sources_by_name(list(robots))
    ]


def run_fault_injection(
    robots: Sequence[str] | None = None, samples: int = 4, seed: int = 0,
    implementations: Implementations = DEFAULT,
) -> list[dict[str, Any]]:
    """Run the cross-check once per (fault, robot where it is observable).

    Args:
        robots: restrict to these robots (default: each fault's own robots). A fault
            observable on none of them gives one row with ``robot`` None and a note.
        samples: states per robot; seed: the run's seed (as for ``mtr-dyn check``).
        implementations: the right implementations each fault is put into (default the
            real ones); each run gets ``fault.implementations(implementations)``.

    Returns:
        One dict per run: ``fault``, ``description``, ``robot``, ``caught`` (some
        comparison failed), ``caught_by_quantity``/``caught_by_pair`` (the comparison
        furthest above its tolerance), ``max_rel``, ``tolerance``,
        ``orders_above_tolerance = log10(max_rel / tolerance)``, ``failed`` (every
        failing [quantity, pair]), ``expected_quantities`` and ``caught_by_expected``
        (one of the fault's own quantities failed), ``engines_loaded``,
        ``by_reference`` (one entry per reference engine: did mtr_dyn~engine catch it,
        see :func:`by_reference`), ``body`` (the body the check names for it,
        :func:`named_body`, or None) and ``touched_bodies`` (the bodies the fault
        changed in the model, :func:`touched_bodies`). This is the report's
        ``doc["fault_injection"]``.
    """
    rows: list[dict[str, Any]] = []
    for fault in FAULTS:
        names = [r for r in fault.robots if robots is None or r in robots]
        base = {"fault": fault.name, "description": fault.description,
                "expected_quantities": list(fault.quantities)}
        if not names:
            rows.append({**base, "robot": None, "caught": False,
                         "note": f"observable on {', '.join(fault.robots)}: none selected"})
            continue
        faulty = fault.implementations(implementations)
        for src in sources.sources_by_name(names):
            try:
                row = _check(src, samples, seed, "pseudo_inverse" in fault.quantities,
                             fault.quantities, faulty)
            except Exception as exc:  # noqa: BLE001 - a crash is not a catch
                row = {"robot": src.name, "caught": False,
                       "error": f"{type(exc).__name__}: {exc}"}
            failed_q = {q for q, _ in row.get("failed", [])}
            row["caught_by_expected"] = bool(failed_q & set(fault.quantities))
            rows.append({**base, **row})
    return rows


__all__ = [
    "BALL_FAULTS",
    "FAULTS",
    "MESH_FAULTS",
    "REFERENCES",
    "Fault",
    "by_reference",
    "faulty_implementations",
    "lecture_mass_gravity",
    "named_body",
    "pinv_comparison",
    "run_baseline",
    "run_fault_injection",
    "touched_bodies",
]


# The ball fault joins the table on the shipped MJCF model with ball joints.
FAULTS = FAULTS + tuple(
    dataclasses.replace(f, robots=("mtr_dyn/spherical_pendulums",)) for f in BALL_FAULTS
)
