"""Fault injection: the textbook mistakes, each put into our side of the cross-check.

A validation suite is only worth what it can catch. Each :class:`Fault` below
reproduces one mistake people really make in these formulas (or in the maps to
the engines) and says where it is observable; :func:`run_fault_injection` runs the
three-way cross-check of :mod:`mtr_dyn.validation` with the fault in place, one
fault at a time, and reports which quantity and pair caught it and by how many
orders of magnitude above the tolerance.

Faults are injected only at seams that stay stable while the library's internals
change (no private function of :mod:`mtr_dyn.dynamics` is touched):

* **model faults** alter the :class:`~mtr_dyn.model.Robot` the check loads
  (``robot.replace(...)``): gravity sign, armature, inertia about the origin,
  inertial rpy ignored. Every formula of the library then sees the faulty model.
* **formula faults** replace, in ``validation.evaluate.evaluate_ours``, the quantities the
  mistake corrupts by a small re-implementation of the lecture's formula with the
  mistake in it (below: :func:`lecture_mass_gravity`, which gives the library's
  values to round-off when no mistake is asked for), and re-derive from them every
  quantity that depends on them (``b = C q̇ + g``, ``τ = D a + b``,
  ``a = D⁻¹(τ − b)``, ``K = ½ vᵀ D v``).
* **convention faults** patch one function of :mod:`mtr_dyn.engines.conventions`
  (continuous angles, joint matching by name).
* the **pseudo-inverse** is not one of the cross-checked quantities: it gets its own
  comparison, ``J⁺`` from ``mtr_dyn.pseudoinverse.pinv`` of our Jacobian against
  ``numpy.linalg.pinv`` of Pinocchio's (:func:`pinv_comparison`).

Every patch is undone on exit, also when the check raises.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import validation as cc
from ..jacobian import point_jacobian_batch
from ..kinematics import Kinematics, forward_kinematics_batch
from ..model import DEFAULT_GRAVITY, Body, Robot
from . import evaluate, sources

Array = NDArray[np.float64]

# Safety factor of the pseudo-inverse comparison: for a full-rank J perturbed by
# ΔJ, ‖ΔJ⁺‖/‖J⁺‖ ≤ μ cond(J) ‖ΔJ‖/‖J‖ with μ ≤ 3 (Wedin), and our J agrees with the
# engine's within TOLERANCES["jacobian"]; so J⁺ must agree within 3·cond(J)·that.
PINV_MU = 3.0


# ---------------------------------------------------------------- patching --
@contextlib.contextmanager
def _patched(obj: Any, name: str, value: Any) -> Iterator[None]:
    """Set ``obj.name = value`` for the duration of the block, then restore it."""
    old = getattr(obj, name)
    setattr(obj, name, value)
    try:
        yield
    finally:
        setattr(obj, name, old)


_Patch = Callable[[], contextlib.AbstractContextManager]


def _model_fault(change: Callable[[Robot], Robot]) -> _Patch:
    """A fault that loads the right model and then alters it with ``change``."""

    def patch() -> contextlib.AbstractContextManager:
        original = sources.load_source_model

        def load(src: cc.RobotSource) -> Robot:
            return change(original(src))

        return _patched(sources, "load_source_model", load)

    return patch


def _ours_fault(
    change: Callable[[Robot, Array, Array, Array, Array, dict[str, Array]], None],
) -> Callable[[], contextlib.AbstractContextManager]:
    """A fault that edits the dict of our quantities in place after evaluate_ours."""

    def patch() -> contextlib.AbstractContextManager:
        original = evaluate.evaluate_ours

        def evaluate_faulty(
            robot: Robot, q: Array, v: Array, a: Array, tau: Array
        ) -> dict[str, Array]:
            out = original(robot, q, v, a, tau)
            change(robot, q, v, a, tau, out)
            return out

        return _patched(evaluate, "evaluate_ours", evaluate_faulty)

    return patch


# ------------------------------------------- the lecture's D and g, re-done --
def lecture_mass_gravity(
    robot: Robot,
    q: Array,
    *,
    kinematics: Callable[[Robot, Array], Kinematics] = forward_kinematics_batch,
    rotate_inertia: bool = True,
    base_linear_world: bool = False,
) -> tuple[Array, Array, Array]:
    """``D``, ``g`` and the stacked link Jacobians of a validated (B, nq) batch.

    ``D = Σ_i m_i J_vciᵀ J_vci + J_ωiᵀ 𝓘_i J_ωi + diag(armature)`` and
    ``g = −Σ_i m_i J_vciᵀ g_world`` with the com Jacobians of
    :func:`mtr_dyn.jacobian.point_jacobian_batch` (lecture REMINDER 1's columns). The
    keywords inject the mistakes: ``rotate_inertia=False`` uses the body-frame tensor
    ``I_i`` where ``𝓘_i = R_i I_i R_iᵀ`` belongs; ``base_linear_world=True`` builds the
    base's linear columns as if ``v[0:3]`` were ``ṗ_world`` (identity instead of
    ``R_world_base``); ``kinematics`` supplies the joint axes and origins (the
    ``z_{i-1}``/``z_i`` slip swaps them). With the defaults this equals the library's
    ``mass_matrix`` and ``gravity_vector`` to round-off (tested).

    Returns:
        ``D`` (B, nv, nv), ``g`` (B, nv), ``J`` (B, 6 L, nv): the Jacobians of the link
        frames of :func:`mtr_dyn.validation.jacobian_links`, stacked as the cross-check
        stacks them.
    """
    kin = kinematics(robot, q)
    B, n = q.shape[0], robot.nv
    D = np.zeros((B, n, n))
    g = np.zeros((B, n))

    def jac(body: int, point: Array) -> Array:
        J = point_jacobian_batch(robot, kin, body, point)
        if base_linear_world and robot.floating_base:
            J[:, :3, 0:3] = np.eye(3)
        return J

    for b, body in enumerate(robot.bodies):
        if b == 0 and not robot.floating_base:
            continue
        J = jac(b, kin.com[:, b])
        Jv, Jw = J[:, :3], J[:, 3:]
        R = kin.R[:, b]
        I_ = R @ body.inertia @ np.swapaxes(R, 1, 2) if rotate_inertia else body.inertia
        D += body.mass * np.swapaxes(Jv, 1, 2) @ Jv + np.swapaxes(Jw, 1, 2) @ I_ @ Jw
        g -= body.mass * np.einsum("bci,c->bi", Jv, robot.gravity)
    D += np.diag(robot.armature)
    blocks = []
    for link in cc.jacobian_links(robot):
        frame = robot.frame(link)
        Rb = kin.R[:, frame.body]
        blocks.append(jac(frame.body, kin.p[:, frame.body] + Rb @ frame.placement[:3, 3]))
    J_all = np.concatenate(blocks, axis=1) if blocks else np.zeros((B, 0, n))
    return D, g, J_all


def _rederive(out: dict[str, Array], v: Array, a: Array, tau: Array) -> None:
    """Recompute every quantity that depends on D, g or C q̇ from the (faulty) ones."""
    out["bias_forces"] = out["coriolis"] + out["gravity"]
    out["inverse_dynamics"] = np.einsum("bij,bj->bi", out["mass_matrix"], a) + out["bias_forces"]
    try:
        out["forward_dynamics"] = np.linalg.solve(
            out["mass_matrix"], (tau - out["bias_forces"])[..., None]
        )[..., 0]
    except np.linalg.LinAlgError:
        out["forward_dynamics"] = np.full_like(tau, np.nan)
    out["kinetic_energy"] = 0.5 * np.einsum("bi,bij,bj->b", v, out["mass_matrix"], v)


def _formula_fault(**mistake: Any) -> Callable[[], contextlib.AbstractContextManager]:
    """D, g and J from :func:`lecture_mass_gravity` with ``mistake``; C q̇ kept right, so
    that the catch is attributed to the mistaken formula alone."""

    def change(robot: Robot, q: Array, v: Array, a: Array, tau: Array, out: dict) -> None:
        D, g, J = lecture_mass_gravity(robot, q, **mistake)
        out["mass_matrix"], out["gravity"], out["jacobian"] = D, g, J
        _rederive(out, v, a, tau)

    return _ours_fault(change)


# -------------------------------------------------------- the faults themselves --
def _christoffel_slip(robot: Robot, q: Array, v: Array, a: Array, tau: Array, out: dict) -> None:
    """ERRATA 1: the notes' ``c_ijk = ½ (∂d_kj/∂q_j + ∂d_ki/∂q_j − ∂d_ij/∂q_k)``.

    ``C q̇`` with the slip differs from the right one only in the first term:
    ``(C_slip q̇)_k − (C q̇)_k = ½ Σ_ij (∂_j d_kj − ∂_i d_kj) q̇_i q̇_j``, added to the
    library's C q̇ (so the Boltzmann-Hamel part of a floating base is kept right).
    """
    from .. import dynamics

    dD = np.asarray(dynamics.mass_matrix_derivatives(robot, q))  # [b, k, i, j] = ∂_k d_ij
    slip = np.einsum("bjkj,bi,bj->bk", dD, v, v)  # Σ_ij ∂_j d_kj q̇_i q̇_j
    right = np.einsum("bikj,bi,bj->bk", dD, v, v)  # Σ_ij ∂_i d_kj q̇_i q̇_j
    out["coriolis"] = out["coriolis"] + 0.5 * (slip - right)
    _rederive(out, v, a, tau)


def _next_joint_axes(robot: Robot, q: Array) -> Kinematics:
    """Kinematics whose joint j carries the axis and origin of the next joint down the chain.

    In DH, joint i turns about ``z_{i-1}`` through ``o_{i-1}``; the slip uses frame i,
    i.e. the axis and origin of joint i+1 (here: the first joint whose parent is
    joint j's child body; a joint without one keeps its own).
    """
    kin = forward_kinematics_batch(robot, q)
    nxt = list(range(robot.n_joints))
    for j in range(robot.n_joints):
        child = robot.joints[j].child
        following = [k for k, jt in enumerate(robot.joints) if jt.parent == child]
        if following:
            nxt[j] = following[0]
    return Kinematics(kin.R, kin.p, kin.z[:, nxt], kin.o[:, nxt], kin.com)


def _ball_axes_in_parent_frame(robot: Robot, q: Array) -> Kinematics:
    """Kinematics whose ball-joint columns are the joint frame's axes ``R_parent P_R e_a``
    (v read as ω in the parent frame) where the child frame's ``R_child e_a`` belong.

    The two agree only while the ball's quaternion is the identity; elsewhere every
    column of the ball, hence the Jacobians below it, D and g, is turned by R(quat).
    """
    kin = forward_kinematics_batch(robot, q)
    z = kin.z.copy()
    off = robot.base_nv
    for j, joint in enumerate(robot.joints):
        if joint.is_ball:
            R_joint = kin.R[:, joint.parent] @ joint.placement[:3, :3]
            s = robot.v_index(j) - off
            z[:, s : s + 3] = np.swapaxes(R_joint, 1, 2)  # row a: the column R_joint e_a
    return Kinematics(kin.R, kin.p, z, kin.o, kin.com)


def _quaternion_wxyz() -> contextlib.AbstractContextManager:
    """Our q read with the quaternion as ``(w, x, y, z)``: every formula of ours then
    uses the rotation of ``(q[4], q[5], q[6], q[3])`` in our ``(x, y, z, w)`` order."""
    original = evaluate.evaluate_ours

    def evaluate_faulty(
        robot: Robot, q: Array, v: Array, a: Array, tau: Array
    ) -> dict[str, Array]:
        q_read = q.copy()
        if robot.floating_base:
            q_read[:, 3:7] = np.roll(q[:, 3:7], -1, axis=1)
        return original(robot, q_read, v, a, tau)

    return _patched(evaluate, "evaluate_ours", evaluate_faulty)


def _inertia_about_origin(robot: Robot) -> Robot:
    """Each body's tensor about its frame origin, used as if it were about the com:
    ``I_o = I_c + m (|c|² 1 − c cᵀ)`` (the parallel-axis step done the wrong way)."""
    bodies = []
    for b in robot.bodies:
        c = b.com
        I_o = b.inertia + b.mass * (float(c @ c) * np.eye(3) - np.outer(c, c))
        bodies.append(Body(b.name, b.mass, b.com, I_o, b.links))
    return robot.replace(bodies=tuple(bodies))


def _inertial_rpy_ignored(robot: Robot) -> Robot:
    """The URDF re-read with every ``<inertial><origin rpy>`` dropped (xyz kept)."""
    from ..io.urdf import parse_xml, read_urdf_text, robot_from_urdf_text

    path = robot.source
    root = parse_xml(read_urdf_text(path), path)
    for origin in root.findall("link/inertial/origin"):
        origin.attrib.pop("rpy", None)
    import xml.etree.ElementTree as ET

    text = ET.tostring(root, encoding="unicode")
    faulty = robot_from_urdf_text(text, robot.floating_base, file=path)
    return robot.replace(bodies=faulty.bodies)


def _cos_sin_from_acos(theta: float) -> np.ndarray:
    """The continuous joint's angle recovered from its cosine alone, ``acos(cos θ)``
    (in [0, π]: the sign is lost), then stored as (cos, sin) for Pinocchio."""
    recovered = math.acos(max(-1.0, min(1.0, math.cos(theta))))
    return np.array([math.cos(recovered), math.sin(recovered)])


def _index_by_position(ours: Sequence[str], theirs: Sequence[str]) -> np.ndarray:
    """Joints matched by position: ``theirs[k]`` taken for ``ours[k]`` whatever its name."""
    return np.arange(len(ours), dtype=int)


def _svd_pinv_transposed(J: object, rtol: float = 1e-10) -> Array:
    """The notes' ``J⁺ = Uᵀ Σ⁺ V`` (ERRATA 2), for ``J = U Σ Vᵀ``.

    Only a square J gives fitting shapes; a non-square one raises ValueError.
    """
    A = np.asarray(J, dtype=float)
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    s_inv = np.where(s > rtol * s[..., :1], 1.0 / np.where(s > 0, s, 1.0), 0.0)
    V = np.swapaxes(Vt, -1, -2)
    return np.swapaxes(U, -1, -2) @ (s_inv[..., :, None] * V)


def _conventions_patch(name: str, value: Any) -> Callable[[], contextlib.AbstractContextManager]:
    def patch() -> contextlib.AbstractContextManager:
        from ..engines import conventions

        return _patched(conventions, name, value)

    return patch


def _pinv_patch() -> contextlib.AbstractContextManager:
    from .. import pseudoinverse

    return _patched(pseudoinverse, "pinv", _svd_pinv_transposed)


@dataclass(frozen=True)
class Fault:
    """One injected mistake.

    Attributes:
        name: short identifier.
        description: the mistake, in the lecture's notation.
        robots: robots of the CI subset where the mistake is observable.
        quantities: the cross-checked quantities the mistake corrupts (one of them must
            fail for the fault to count as caught by its quantity).
        patch: a context manager factory that puts the mistake in place.
    """

    name: str
    description: str
    robots: tuple[str, ...]
    quantities: tuple[str, ...]
    patch: Callable[[], contextlib.AbstractContextManager]


def _mjcf_quat_xyzw() -> contextlib.AbstractContextManager:
    from ..io import mjcf_frames

    def wrong(q: Array) -> Array:
        return mjcf_frames_original(np.roll(np.asarray(q, dtype=float), 1))

    mjcf_frames_original = mjcf_frames.quat_wxyz_to_matrix
    return _patched(mjcf_frames, "quat_wxyz_to_matrix", wrong)


_DYN = ("mass_matrix", "inverse_dynamics", "forward_dynamics", "kinetic_energy")
_BIAS = ("coriolis", "bias_forces", "inverse_dynamics", "forward_dynamics")
_GRAV = ("gravity", "bias_forces", "inverse_dynamics", "forward_dynamics", "potential_energy")

FAULTS: tuple[Fault, ...] = (
    Fault(
        "christoffel_index_slip",
        "ERRATA 1: first Christoffel term ∂d_kj/∂q_j instead of ∂d_kj/∂q_i",
        ("panda",),
        _BIAS,
        _ours_fault(_christoffel_slip),
    ),
    Fault(
        "pinv_transposed_svd",
        "ERRATA 2: J⁺ = Uᵀ Σ⁺ V instead of V Σ⁺ Uᵀ (square J: the shapes fit)",
        ("ur5",),
        ("pseudo_inverse",),
        _pinv_patch,
    ),
    Fault(
        "inertia_not_rotated",
        "D with the body-frame I_i where R_i I_i R_iᵀ (world frame) belongs",
        ("panda",),
        _DYN,
        _formula_fault(rotate_inertia=False),
    ),
    Fault(
        "inertia_about_origin",
        "inertia about the link frame origin used as if about the com "
        "(I_c + m(|c|²1 − ccᵀ))",
        ("panda",),
        _DYN + ("coriolis",),
        _model_fault(_inertia_about_origin),
    ),
    Fault(
        "inertial_rpy_ignored",
        "<inertial><origin rpy> dropped: the tensor left in its own axes",
        ("tiago_pro",),
        _DYN + ("coriolis",),
        _model_fault(_inertial_rpy_ignored),
    ),
    Fault(
        "gravity_sign",
        "gravity vector +9.81 ẑ instead of −9.81 ẑ",
        ("panda",),
        _GRAV,
        _model_fault(lambda r: r.replace(gravity=-np.asarray(r.gravity))),
    ),
    Fault(
        "z_i_for_z_im1",
        "Jacobian column of joint i built from z_i, o_i (the next joint's axis and origin) "
        "where z_{i-1}, o_{i-1} (the joint's own) belong; D and g built from those columns",
        ("panda",),
        ("jacobian",) + _DYN + ("gravity",),
        _formula_fault(kinematics=_next_joint_axes),
    ),
    Fault(
        "quaternion_wxyz",
        "free-flyer quaternion read as (w, x, y, z) where q stores (x, y, z, w)",
        ("solo12",),
        ("jacobian", "gravity", "potential_energy"),
        _quaternion_wxyz,
    ),
    Fault(
        "base_velocity_world",
        "free-flyer linear velocity taken as ṗ_world instead of Rᵀ ṗ (base frame) "
        "in the Jacobian columns, hence in D and g",
        ("solo12",),
        ("jacobian", "gravity") + _DYN,
        _formula_fault(base_linear_world=True),
    ),
    Fault(
        "armature_ignored",
        "SRDF rotor inertia (armature I_rotor n²) left off the diagonal of D",
        ("talos_arm",),
        _DYN,
        _model_fault(lambda r: r.replace(armature=np.zeros(r.nv))),
    ),
    Fault(
        "continuous_from_cos",
        "continuous joint angle read as acos(cos θ) instead of atan2(sin θ, cos θ) "
        "in the map to Pinocchio's (cos, sin)",
        ("double_pendulum_continuous",),
        ("gravity", "jacobian", "potential_energy", "bias_forces"),
        _conventions_patch("cos_sin_from_angle", _cos_sin_from_acos),
    ),
    Fault(
        "joints_by_position",
        "engine joints matched to ours by position instead of by name",
        ("a1",),
        ("mass_matrix", "gravity", "jacobian"),
        _conventions_patch("index_by_name", _index_by_position),
    ),
    Fault(
        "mjcf_quat_xyzw",
        "an MJCF quat read as (x, y, z, w) where MuJoCo writes (w, x, y, z), in our "
        "MJCF reader (body frames and inertial axes)",
        ("mtr_dyn/spherical_pendulums",),
        ("mass_matrix", "gravity", "jacobian"),
        _mjcf_quat_xyzw,
    ),
    Fault(
        "loader_root_rotation_ignored",
        "the as-loaded model rebuilt without the rotation human's loader gives its "
        "free-flyer placement (gravity left in the URDF's axes)",
        ("human (as loaded)",),
        _GRAV,
        _model_fault(lambda robot: robot.replace(gravity=np.array(DEFAULT_GRAVITY))),
    ),
)


#: Faults observable only on robots with ball joints. No URDF of the standard set
#: has one, so they are not in :data:`FAULTS` (whose robots come from
#: ``validation.standard_sources``); tests/test_ball_faults.py checks them against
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
        _formula_fault(kinematics=_ball_axes_in_parent_frame),
    ),
)


# ------------------------------------------------------------ the extra check --
def pinv_comparison(src: cc.RobotSource, samples: int, seed: int) -> cc.Comparison:
    """``J⁺`` of our tool Jacobian (``mtr_dyn.pseudoinverse.pinv``) against
    ``numpy.linalg.pinv`` of Pinocchio's, at the check's states.

    Tool: the last link of :func:`mtr_dyn.validation.jacobian_links`. Per-sample
    tolerance ``PINV_MU · cond(J) · TOLERANCES["jacobian"]`` (see ``PINV_MU``). A J⁺
    of the wrong shape is a failed comparison with infinite error.
    """
    from .. import pseudoinverse
    from ..engines import load_pinocchio
    from ..jacobian import geometric_jacobian

    robot = cc.load_source_model(src)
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
        ours = np.asarray(pseudoinverse.pinv(J_ours))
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
def _summary(res: cc.RobotResult, extra: Sequence[cc.Comparison]) -> dict[str, Any]:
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


def _check(src: cc.RobotSource, samples: int, seed: int, with_pinv: bool) -> dict[str, Any]:
    res = cc.check_robot(src, samples, seed)
    # The pseudo-inverse is compared against Pinocchio built from a URDF.
    with_pinv = with_pinv and src.source not in (sources.MJCF, sources.AS_LOADED)
    extra = [pinv_comparison(src, samples, seed)] if with_pinv else []
    return _summary(res, extra)


def run_baseline(robots: Sequence[str], samples: int = 4, seed: int = 0) -> list[dict[str, Any]]:
    """The unmodified code on ``robots`` (with the pseudo-inverse comparison): every row
    must have ``caught`` False for the fault table to mean anything."""
    return [_check(src, samples, seed, True) for src in sources.sources_by_name(list(robots))]


def run_fault_injection(
    robots: Sequence[str] | None = None, samples: int = 4, seed: int = 0
) -> list[dict[str, Any]]:
    """Run the cross-check once per (fault, robot where it is observable).

    Args:
        robots: restrict to these robots (default: each fault's own robots). A fault
            observable on none of them gives one row with ``robot`` None and a note.
        samples: states per robot; seed: the run's seed (as for ``mtr-dyn check``).

    Returns:
        One dict per run: ``fault``, ``description``, ``robot``, ``caught`` (some
        comparison failed), ``caught_by_quantity``/``caught_by_pair`` (the comparison
        furthest above its tolerance), ``max_rel``, ``tolerance``,
        ``orders_above_tolerance = log10(max_rel / tolerance)``, ``failed`` (every
        failing [quantity, pair]), ``expected_quantities`` and ``caught_by_expected``
        (one of the fault's own quantities failed). This is the report's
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
        for src in sources.sources_by_name(names):
            with fault.patch():
                try:
                    row = _check(src, samples, seed, "pseudo_inverse" in fault.quantities)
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
    "Fault",
    "lecture_mass_gravity",
    "pinv_comparison",
    "run_baseline",
    "run_fault_injection",
]


# The ball fault joins the table on the shipped MJCF model with ball joints.
FAULTS = FAULTS + tuple(
    dataclasses.replace(f, robots=("mtr_dyn/spherical_pendulums",)) for f in BALL_FAULTS
)
