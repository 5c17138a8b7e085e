"""Live: exact derivatives of the dynamics, from the lecture's quantities (issue 14).

* :func:`gravity_derivatives`: ∂g/∂q by the column rules (below).
* :func:`inverse_dynamics_derivatives`: ∂τ/∂q and ∂τ/∂q̇ of ``τ = D q̈ + C q̇ + g``,
  by differentiating the Jacobian columns as rigid motions
  (:mod:`mtr_dyn.dynamics.rnea_derivatives` derives it); its three terms
  ``∂D/∂q · q̈ + ∂(C q̇)/∂q + ∂g/∂q`` come apart by
  :func:`inverse_dynamics_derivative_terms`.
* :func:`forward_dynamics_derivatives`: from ``D(q) q̈ + h(q, q̇) = τ`` at the forward
  dynamics' q̈, ``∂q̈/∂q = −D⁻¹ ∂τ/∂q``, ``∂q̈/∂q̇ = −D⁻¹ ∂τ/∂q̇``, ``∂q̈/∂τ = D⁻¹``.

No finite differences anywhere in the library.

∂(C q̇)/∂q̇ (the velocity derivative of τ). On a fixed base with 1-dof joints
``(C q̇)_k = Σ_ij c_ijk q̇_i q̇_j`` with ``c_ijk = c_jik``, so ``∂(C q̇)/∂q̇ = 2C``.
With quasi-velocities (floating base, ball joints) :mod:`mtr_dyn.dynamics.euler_lagrange` writes
``C v = C_Chr(v) v − H(p) v`` with ``p = D v`` and the Boltzmann-Hamel block
``H(p) v = ad*_v p`` (base: ``(p_lin × ω, p_lin × v_lin + p_ang × ω)``; ball:
``p × ω``). ``C_Chr v`` is still quadratic through symmetric symbols (``2 C_Chr``);
``H(p(v)) v`` is bilinear in v and p = D v, so its derivative is ``H(p)`` (v varied,
p held) plus ``K = (∂(ad*_v p)/∂p) D`` (p varied through D v) with, in the base
rows, ``∂(ad*_v p)/∂p = [[−[ω]×, 0], [−[v_lin]×, −[ω]×]]`` and, in a ball's rows,
``−[ω]×``. With ``C = C_Chr − H`` (:func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix`):

    ``∂(C q̇)/∂q̇ = 2 C_Chr − H − K = 2C + H(p) − K``,

which the tests check against :func:`inverse_dynamics_derivatives`.

Gravity: ``g(q) = ∂P/∂q = −Σ_i m_i J_vciᵀ g``
(:func:`mtr_dyn.dynamics.euler_lagrange.gravity_vector`),
so ``∂g/∂q_k = −Σ_i m_i (∂J_vci/∂q_k)ᵀ g`` with ``g`` the world gravity vector
(m/s²) and the com Jacobian columns ``J_vci`` in the world frame. The column
derivatives are exact, by the same rules :mod:`mtr_dyn.dynamics.euler_lagrange` uses for ∂D/∂q
(``z`` a column's world axis, ``c`` the com, ``o`` a joint's origin):

* k revolute and k an ancestor of (or equal to) column i's joint: the whole column
  turns with ``z_k``: ``∂J_vi/∂q_k = z_k × J_vi``;
* column i's joint a strict ancestor of k: only the com moves, by ``J_vk``:
  ``∂J_vi/∂q_k = z_i × J_vk`` (revolute i), 0 (prismatic i);
* prismatic k before i: nothing turns, 0.

Tangent space (floating base, ball joints), as Pinocchio's
``computeGeneralizedGravityDerivatives``: column k of the result is
``d/dε g(integrate(q, ε e_k))`` at ε = 0, the derivative along the direction ``X_k``
that v measures (:func:`mtr_dyn.model.configuration.integrate`), not a partial derivative
in the quaternion's components. Along those directions the rules above still hold:

* base translation ``X_a`` (a = 0..2): every com moves by ``R e_a`` and no axis
  turns, so every column derivative is 0;
* base rotation ``X_a`` (a = 3..5): the whole robot turns about ``z_a = R e_a``
  through the base origin, so every column turns: ``z_a × J_vi``, the base's own
  six columns included (they form one group, like the three columns of a ball:
  ``R e_b`` and ``(R e_b) × (c − p)`` both turn with ``z_a``, by the Jacobi identity);
* a ball's three columns turn with each other: ``∂J_vi/∂q_k = z_k × J_vi`` for
  i, k of the same ball (``z = R_child e_a``).

The result is not symmetric where directions do not commute (base rotation, balls):
``X_k X_i P ≠ X_i X_k P``. For fixed-base 1-dof joints it is the Hessian of P.

Units: ``G[i, k] = ∂g_i/∂q_k``, N m/rad (revolute row and column), N/rad, N m/m,
N/m (prismatic), with base rows and columns in the base frame (linear then angular).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.packing import tree
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.euler_lagrange import chunks
from mtr_dyn.dynamics.fast.spd_solve import spd_solve
from mtr_dyn.dynamics.rnea_derivatives import inverse_dynamics_derivatives_batch
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross
from mtr_dyn.model.state import configuration, finite_result, matching, result

Array = NDArray[np.float64]


@dataclass(frozen=True)
class _Columns:
    """Per-robot constants: which v columns are in which body's support.

    Attributes:
        support: (nb, nv) ``support[b, i]``: column i moves body b (the base's six
            columns move every body of a floating robot).
        first: (nv, nv) ``first[k, i]``: the rule ``z_k × J_vi`` applies: k revolute
            and an ancestor of (or equal to) column i, or in i's group.
        second: (nv, nv) ``second[k, i]``: the rule ``z_i × J_vk`` applies: i revolute
            and a strict ancestor of k, not in k's group.
        revolute: (nv,) True where the column rotates (base ω, revolute, ball).
    """

    support: Array
    first: Array
    second: Array
    revolute: Array


def _columns(robot: Robot) -> _Columns:
    n, off = robot.nv, robot.base_nv
    support = tree(robot).support  # cached per robot (its layout)
    body = np.zeros(n, dtype=int)  # the body each column moves first (base: the root)
    group = np.full(n, -1, dtype=int)  # columns that all turn with each other
    revolute = np.zeros(n, dtype=bool)
    revolute[3:off] = True
    group[:off] = 0
    for d, j in enumerate(robot.dof_joint()):
        joint = robot.joints[j]
        body[off + d] = joint.child
        revolute[off + d] = joint.is_revolute
        if joint.is_ball:
            group[off + d] = 1 + j
    # ancestor[k, i]: column k is in the support of column i's body.
    ancestor = support[body].T
    same = (group[:, None] == group[None, :]) & (group[:, None] >= 0)
    order = np.arange(n)
    first = ancestor & ((order[:, None] <= order[None, :]) | same) & revolute[:, None]
    second = ancestor.T & (order[None, :] < order[:, None]) & revolute[None, :] & ~same
    return _Columns(support, first, second, revolute)


def _gravity_derivatives_chunk(robot: Robot, cols: _Columns, qb: Array) -> Array:
    """``G[b, i, k] = −gᵀ Σ_bodies m (∂J_vi/∂q_k)``, summed per column over subtrees.

    ``A_i = Σ_{bodies moved by i} m J_vi`` = ``z_i × (h_i − M_i o_i)`` (revolute) or
    ``M_i z_i`` (prismatic), with ``M_i``, ``h_i`` the mass and first mass moment
    of the bodies column i moves; then ``gᵀ ∂A_i/∂q_k`` is ``gᵀ (z_k × A_i)`` (first
    rule) or ``gᵀ (z_i × A_k)`` (second rule, the bodies moved by k).
    """
    kin = forward_kinematics_batch(robot, qb)
    B, n, off = qb.shape[0], robot.nv, robot.base_nv
    mass = np.array([b.mass for b in robot.bodies])
    weights = cols.support * mass[:, None]  # (nb, nv)
    M = weights.sum(axis=0)  # (nv,)
    h = np.einsum("ni,bnc->bic", weights, kin.com)  # (B, nv, 3)
    z = np.empty((B, n, 3))
    o = np.zeros((B, n, 3))
    if robot.floating_base:
        z[:, 0:3] = np.swapaxes(kin.R[:, 0], 1, 2)  # column a is R e_a
        z[:, 3:6] = z[:, 0:3]
        o[:, 3:6] = kin.p[:, 0][:, None, :]
    z[:, off:] = kin.z
    o[:, off:] = kin.o
    A = np.where(
        cols.revolute[None, :, None], cross(z, h - M[None, :, None] * o), M[None, :, None] * z
    )
    gravity = np.broadcast_to(np.asarray(robot.gravity, dtype=float), A.shape)
    gX = np.einsum("bkc,bic->bki", z, cross(A, gravity))  # gᵀ (z_k × A_i)
    dP = cols.first * gX + cols.second * np.swapaxes(gX, 1, 2)  # [k, i]
    return -np.swapaxes(dP, 1, 2)


def _gravity_derivatives_batch(robot: Robot, qb: Array) -> Array:
    cols = _columns(robot)
    per_state = 8 * 10 * robot.nv * (robot.nv + len(robot.bodies))
    parts = [
        _gravity_derivatives_chunk(robot, cols, qb[s]) for s in chunks(qb.shape[0], per_state)
    ]
    return np.concatenate(parts, axis=0)


def gravity_derivatives(robot: Robot, q: object) -> Array:
    """``G[i, k] = ∂g_i/∂q_k`` (nv, nv) [N m/rad, N/m], or (B, nv, nv); exact.

    ``∂g/∂q_k = −Σ_i m_i (∂J_vci/∂q_k)ᵀ g`` (world frame, column rules in the module
    docstring). Floating base and ball joints: column k is the tangent-space
    derivative ``d/dε g(integrate(q, ε e_k))`` at ε = 0, as Pinocchio's
    ``computeGeneralizedGravityDerivatives``; base rows and columns in the base frame.
    """
    qb, single = configuration(robot, q)
    return result(_gravity_derivatives_batch(robot, qb), single, "gravity_derivatives", robot, q=qb)


def _per_state_bytes(robot: Robot) -> int:
    """Work memory of one state in the recursion: ~12 (nb, nv, 6) arrays."""
    return 8 * 12 * 6 * robot.nv * (len(robot.bodies) + robot.nv)


def _id_derivatives_batch(
    robot: Robot, qb: Array, vb: Array, ab: Array, gravity: bool = True
) -> tuple[Array, Array]:
    dq = np.empty((qb.shape[0], robot.nv, robot.nv))
    dv = np.empty_like(dq)
    for s in chunks(qb.shape[0], _per_state_bytes(robot)):
        dq[s], dv[s] = inverse_dynamics_derivatives_batch(
            robot, qb[s], vb[s], ab[s], gravity=gravity
        )
    return dq, dv


def inverse_dynamics_derivatives(
    robot: Robot, q: object, qd: object, qdd: object
) -> tuple[Array, Array]:
    """``(∂τ/∂q, ∂τ/∂q̇)`` of ``τ = D(q) q̈ + C(q, q̇) q̇ + g(q)``, each (nv, nv) or
    (B, nv, nv), ``[i, k] = ∂τ_i/∂x_k``; exact.

    ``∂τ/∂q = ∂D/∂q · q̈ + ∂(C q̇)/∂q + ∂g/∂q`` [N m/rad, N/m, ...] and
    ``∂τ/∂q̇ = ∂(C q̇)/∂q̇`` (= 2C on a fixed base with 1-dof joints) [N m s/rad, N s/m].
    Floating base and ball joints: column k is the tangent-space derivative along
    ``integrate(q, ε e_k)``, as Pinocchio's ``computeRNEADerivatives``; base rows and
    columns in the base frame (linear then angular), as v.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    ab = matching(robot, qdd, qb.shape[0], "qdd")
    dq, dv = _id_derivatives_batch(robot, qb, vb, ab)
    inputs = {"q": qb, "qd": vb, "qdd": ab}
    return (
        result(dq, single, "inverse_dynamics_derivatives", robot, **inputs),
        result(dv, single, "inverse_dynamics_derivatives", robot, **inputs),
    )


def inverse_dynamics_derivative_terms(
    robot: Robot, q: object, qd: object, qdd: object
) -> tuple[Array, Array, Array]:
    """The three terms of ``∂τ/∂q``: ``(∂D/∂q · q̈, ∂(C q̇)/∂q, ∂g/∂q)``, each (nv, nv)
    or batched, ``[i, k]``; they sum to :func:`inverse_dynamics_derivatives`' first
    output (τ is linear in q̈ and in gravity, quadratic in q̇: each term is the
    derivative with the other inputs zero). ``(∂D/∂q · q̈)[i, k] = Σ_j ∂D_ij/∂q_k q̈_j``.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    ab = matching(robot, qdd, qb.shape[0], "qdd")
    zero = np.zeros_like(vb)
    inputs = {"q": qb, "qd": vb, "qdd": ab}
    terms = (
        _id_derivatives_batch(robot, qb, zero, ab, gravity=False)[0],
        _id_derivatives_batch(robot, qb, vb, zero, gravity=False)[0],
        _gravity_derivatives_batch(robot, qb),
    )
    return tuple(  # type: ignore[return-value]
        result(t, single, "inverse_dynamics_derivative_terms", robot, **inputs) for t in terms
    )


def forward_dynamics_derivatives(
    robot: Robot, q: object, qd: object, tau: object
) -> tuple[Array, Array, Array]:
    """``(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ)`` of ``q̈ = D⁻¹ (τ − C q̇ − g)``, each (nv, nv) or batched.

    Differentiating ``D(q) q̈ + C q̇ + g = τ`` at the forward dynamics' own q̈:
    ``∂q̈/∂q = −D⁻¹ ∂τ/∂q``, ``∂q̈/∂q̇ = −D⁻¹ ∂τ/∂q̇``, ``∂q̈/∂τ = D⁻¹``, with ∂τ from
    :func:`inverse_dynamics_derivatives` (same tangent space and frames). Units: 1/s²,
    1/s, and the inverse of D's (1/(kg m²), 1/kg).

    Raises:
        SingularMassMatrixError: D is not positive definite (as :func:`forward_dynamics`).
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    tb = matching(robot, tau, qb.shape[0], "tau")
    inputs = {"q": qb, "qd": vb, "tau": tb}
    # One D and one Cholesky solve against [τ − b | I]: q̈ (as forward_dynamics) and D⁻¹
    # (symmetrised, since the solve's round-off is not symmetric); then two products.
    D = finite_result(
        dyn.mass_matrix_batch(robot, qb), "forward_dynamics", robot, single, **inputs
    )
    b = finite_result(dyn.bias_batch(robot, qb, vb), "forward_dynamics", robot, single, **inputs)
    rhs = np.concatenate([(tb - b)[..., None], np.broadcast_to(np.eye(robot.nv), D.shape)], -1)
    try:
        x = spd_solve(D, rhs)
    except np.linalg.LinAlgError:
        raise dyn.singular_mass_matrix(robot, D) from None
    qdd = x[..., 0]
    Dinv = x[..., 1:]
    Dinv = 0.5 * (Dinv + np.swapaxes(Dinv, -1, -2))
    dq, dv = _id_derivatives_batch(robot, qb, vb, qdd)
    parts = (-(Dinv @ dq), -(Dinv @ dv), Dinv)
    return tuple(  # type: ignore[return-value]
        result(part, single, "forward_dynamics_derivatives", robot, **inputs) for part in parts
    )
