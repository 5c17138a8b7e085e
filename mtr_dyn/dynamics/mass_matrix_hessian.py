"""Live: second derivatives of D and the lecture's route to ∂(C q̇)/∂q (issue 14).

``∂²D``. :mod:`mtr_dyn.dynamics.euler_lagrange` writes every first derivative of a body's columns
as a fixed mask times a cross product (``z`` a column's world axis, ``F[k, i]``: k
revolute and an ancestor of, equal to, or in the same ball as i; ``S[k, i]``: i
revolute and a strict ancestor of k, not the same ball):

* ``∂_k z_i = F[k, i] z_k × z_i``, ``∂_k J_ωi = F[k, i] z_k × J_ωi``,
* ``∂_k J_vi = F[k, i] z_k × J_vi + S[k, i] z_i × J_vk``,
* ``∂_k 𝓘 = [z_k]× 𝓘 − 𝓘 [z_k]×`` (k revolute), 𝓘 = R I Rᵀ about the com.

The masks do not depend on q, so the second derivatives are these formulas
differentiated once more by the product rule, with the first derivatives inserted:

* ``∂_l ∂_k J_vi = F[k, i] (∂_l z_k × J_vi + z_k × ∂_l J_vi)
  + S[k, i] (∂_l z_i × J_vk + z_i × ∂_l J_vk)``, likewise ``J_ωi`` (F part only);
* ``∂_l ∂_k 𝓘 = [∂_l z_k]× 𝓘 − 𝓘 [∂_l z_k]× + [z_k]× ∂_l 𝓘 − ∂_l 𝓘 [z_k]×``;
* per body, ``d_ij = m J_vi·J_vj + J_ωi·𝓘 J_ωj``, so with
  ``P_ij = m (∂_l∂_k J_vi·J_vj + ∂_k J_vi·∂_l J_vj) + ∂_l∂_k J_ωi·𝓘 J_ωj
  + ∂_k J_ωi·𝓘 ∂_l J_ωj + ∂_k J_ωi·∂_l 𝓘 J_ωj + ∂_l J_ωi·∂_k 𝓘 J_ωj``
  (both 𝓘 derivatives are symmetric): ``∂_l ∂_k d_ij = P_ij + P_ji + J_ωi·∂_l∂_k 𝓘 J_ωj``.

Tangent space and order. ``∂_k`` is the derivative along the direction ``X_k`` that v
measures (:func:`mtr_dyn.model.configuration.integrate`), and ``[k, l, i, j]`` is
``X_l (X_k d_ij)``: the derivative along ``X_l`` of the function ``∂D/∂q_k``, i.e.
``d/dε mass_matrix_derivatives(integrate(q, ε e_l))[k]`` at ε = 0. Where the
directions commute (1-dof joints, different joints, the base against joints) this
is symmetric in k and l. A ball's directions do not commute: with
``X_a f(R) = d/dε f(R exp(ε [e_a]×))``, the second-order term of
``R exp(ε A) exp(δ B)`` minus that of ``R exp(δ B) exp(ε A)`` is ``εδ R (AB − BA)``,
and ``[[e_a]×, [e_b]×] = [e_a × e_b]×``, so ``X_a X_b − X_b X_a = X_{e_a × e_b}`` and

    ``∂²D[k, l] − ∂²D[l, k] = X_l X_k D − X_k X_l D = Σ_c (e_l × e_k)_c ∂D/∂q_c``

for k, l two dofs of one ball (c over its three dofs). Base directions: D does not
depend on the base pose, and joint directions commute with base ones, so every
entry with k or l a base dof is 0.

``∂(C q̇)/∂q``. ``(C q̇)_i = Σ_jk c_jki q̇_j q̇_k − (H(p) q̇)_i`` with
``Σ_jk c_jki q̇_j q̇_k = Σ_jk q̇_j q̇_k (∂_j d_ik − ½ ∂_i d_jk)`` and the
Boltzmann-Hamel term ``H(p) q̇``, p = D q̇ at the base and ball rows
(:func:`mtr_dyn.dynamics.euler_lagrange.hamel`; bilinear in p and q̇). Along ``X_l`` at fixed q̇:

    ``∂(C q̇)_i/∂q_l = Σ_jk q̇_j q̇_k (∂²D[j, l, i, k] − ½ ∂²D[i, l, j, k]) − (H(∂_l D q̇) q̇)_i``,

the order of ∂² being the one above (the inner derivative is the Christoffel one).

``∂(C q̇)/∂q̇``. The symbols are symmetric in j, k, so the Christoffel part gives
``2 C_Chr``; the Hamel part ``H(D q̇) q̇`` gives ``H(p) e_m + H(D e_m) q̇`` in column
m. With ``C = C_Chr − H(p)`` (:func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix`):

    ``∂(C q̇)/∂q̇ = 2 C + H(p) − [H(D e_m) q̇]_m``,  which is ``2 C`` on a fixed base
    without ball joints.

Memory: ∂²D has nv⁴ entries per state; batches are chunked. A call of
:func:`mass_matrix_second_derivatives` whose result (B nv⁴ float64) would exceed
:data:`MAX_RESULT_BYTES` is refused (StateError), as is
:func:`coriolis_force_derivatives` when one state's nv⁴ work array would.
Units: ∂²D in kg m²/rad² (revolute pairs; kg m/rad, kg for prismatic ones),
∂(C q̇)/∂q in N m/rad (N/m, ...), ∂(C q̇)/∂q̇ in N m s/rad (N s/m, ...).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.dynamics.christoffel_tensor import (
    BodyColumns,
    body_columns,
    coriolis_from,
    hamel,
    has_hamel,
    mass_matrix_derivatives_from_columns,
    mass_matrix_from_columns,
)
from mtr_dyn.dynamics.euler_lagrange import chunks
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross, skew
from mtr_dyn.model.state import (  # noqa: F401  (MAX_RESULT_BYTES: re-exported)
    MAX_RESULT_BYTES,
    check_result_bytes,
    configuration,
    matching,
    result,
)

Array = NDArray[np.float64]

# Work arrays per state and chunk, in units of nv⁴ float64: the result chunk, one
# body's scattered term and the contraction in coriolis_force_derivatives.
_WORK_NV4 = 4


def _masks(bc: BodyColumns) -> tuple[Array, Array, Array]:
    """``(kk, F, S)``: the joint columns (derivative directions) and the rule masks
    (nk, nb) of :mod:`mtr_dyn.dynamics.euler_lagrange`
    (``christoffel_tensor.mass_matrix_derivatives_from_columns``)."""
    order = np.arange(bc.cols.size)
    kk = np.nonzero(bc.is_joint)[0]
    same_ball = bc.ball[kk][:, None] & (bc.joint[kk][:, None] == bc.joint[None, :])
    F = ((order[kk][:, None] <= order[None, :]) | same_ball) & bc.revolute[kk][:, None]
    S = (order[None, :] < order[kk][:, None]) & bc.revolute[None, :] & ~same_ball
    return kk, F, S


def _commute(Z: Array, Iw: Array) -> Array:
    """``[z]× 𝓘 − 𝓘 [z]×`` for Z (..., 3), 𝓘 broadcast to (..., 3, 3)."""
    Zx = skew(Z)
    return Zx @ Iw - Iw @ Zx


def _body_second_derivatives(bc: BodyColumns, kk: Array, F: Array, S: Array) -> Array:
    """``t[b, k, l, i, j] = X_l X_k d_ij`` of one body (B, nk, nk, nb, nb)."""
    z, Jv, Jw, Iw = bc.axes, bc.Jv, bc.Jw, bc.inertia_world
    Ff, Sf = F.astype(float), S.astype(float)
    rev = bc.revolute[kk].astype(float)
    zk, Jvk = z[:, kk], Jv[:, kk]  # (B, nk, 3)
    # First derivatives along X_l (l in kk), of every column i: (B, nl, nb, 3).
    dz = Ff[None, :, :, None] * cross(zk[:, :, None], z[:, None])
    dJw = Ff[None, :, :, None] * cross(zk[:, :, None], Jw[:, None])
    dJv = Ff[None, :, :, None] * cross(zk[:, :, None], Jv[:, None]) + Sf[None, :, :, None] * cross(
        z[:, None], Jvk[:, :, None]
    )
    dI = rev[None, :, None, None] * _commute(zk, Iw[:, None])  # (B, nl, 3, 3)
    dz_k, dJv_k = dz[:, :, kk], dJv[:, :, kk]  # [b, l, k]: ∂_l z_k, ∂_l J_vk
    # Second derivatives [b, k, l, i] = X_l of the first-derivative rule of (k, i).
    F4, S4 = Ff[None, :, None, :, None], Sf[None, :, None, :, None]
    dz_lk = np.swapaxes(dz_k, 1, 2)[:, :, :, None, :]  # [b, k, l, ·] ∂_l z_k
    ddJw = F4 * (cross(dz_lk, Jw[:, None, None]) + cross(zk[:, :, None, None], dJw[:, None]))
    ddJv = F4 * (
        cross(dz_lk, Jv[:, None, None]) + cross(zk[:, :, None, None], dJv[:, None])
    ) + S4 * (
        cross(dz[:, None], Jvk[:, :, None, None])
        + cross(z[:, None, None], np.swapaxes(dJv_k, 1, 2)[:, :, :, None, :])
    )
    dI_l = dI[:, None]  # [b, ·, l]
    ddI = rev[None, :, None, None, None] * (
        _commute(np.swapaxes(dz_k, 1, 2), Iw[:, None, None])
        + skew(zk)[:, :, None] @ dI_l
        - dI_l @ skew(zk)[:, :, None]
    )  # (B, nk, nl, 3, 3)
    IJw = np.einsum("bcd,bjd->bjc", Iw, Jw)  # 𝓘 J_ωj  (B, nb, 3)
    dIJw = np.einsum("blcd,bjd->bljc", dI, Jw)  # ∂_l 𝓘 J_ωj  (B, nl, nb, 3)
    P = bc.mass * np.einsum("bklic,bjc->bklij", ddJv, Jv)
    P += bc.mass * np.einsum("bkic,bljc->bklij", dJv, dJv)
    P += np.einsum("bklic,bjc->bklij", ddJw, IJw)
    P += np.einsum("bkic,bljc->bklij", dJw, np.einsum("bcd,bljd->bljc", Iw, dJw))
    P += np.einsum("bkic,bljc->bklij", dJw, dIJw)
    P += np.einsum("blic,bkjc->bklij", dJw, dIJw)
    t = P + np.swapaxes(P, 3, 4)
    t += np.einsum("bic,bklcd,bjd->bklij", Jw, ddI, Jw)
    return t


def _second_derivatives(robot: Robot, columns: list[BodyColumns], B: int) -> Array:
    """``[b, k, l, i, j] = X_l X_k d_ij`` (B, nv, nv, nv, nv), exact (module docstring)."""
    n = robot.nv
    out = np.zeros((B, n, n, n, n))
    for bc in columns:
        if bc.cols.size == 0 or not np.any(bc.is_joint):
            continue
        kk, F, S = _masks(bc)
        t = _body_second_derivatives(bc, kk, F, S)
        c, ck = bc.cols, bc.cols[kk]
        out[
            :,
            ck[:, None, None, None],
            ck[None, :, None, None],
            c[None, None, :, None],
            c[None, None, None, :],
        ] += t
    return out


def _check_size(robot: Robot, B: int, function: str) -> None:
    """Refuse a result of more than MAX_RESULT_BYTES (B nv⁴ float64), naming the size."""
    check_result_bytes(robot, B, 4, function)


def _per_state_bytes(robot: Robot) -> int:
    return 8 * _WORK_NV4 * robot.nv**4


def mass_matrix_second_derivatives(robot: Robot, q: object) -> Array:
    """``[k, l, i, j] = ∂/∂q_l (∂d_ij/∂q_k)`` (nv, nv, nv, nv), or (B, ...); exact.

    Derived by the column rules of ∂D/∂q differentiated once more (module docstring).
    Tangent space: the outer derivative is along ``integrate(q, ε e_l)`` of the inner
    ``∂D/∂q_k``; symmetric in k, l except between the dofs of one ball joint, where
    ``[k, l] − [l, k] = Σ_c (e_l × e_k)_c ∂D/∂q_c``. Zero where k or l is a base dof.

    Raises:
        StateError: the result would exceed MAX_RESULT_BYTES (B nv⁴ float64).
    """
    qb, single = configuration(robot, q)
    _check_size(robot, qb.shape[0], "mass_matrix_second_derivatives")
    parts = []
    for s in chunks(qb.shape[0], _per_state_bytes(robot)):
        cols = body_columns(robot, forward_kinematics_batch(robot, qb[s]))
        parts.append(_second_derivatives(robot, cols, qb[s].shape[0]))
    return result(
        np.concatenate(parts, axis=0), single, "mass_matrix_second_derivatives", robot, q=qb
    )


def _hamel_of_rows(robot: Robot, M: Array, x: Array) -> Array:
    """``H(M[:, a] x[:, a])`` (B, A, nv, nv) for M (B, A, nv, nv) and x (B, A, nv)."""
    B, A, n = M.shape[0], M.shape[1], robot.nv
    H = hamel(robot, M.reshape(B * A, n, n), x.reshape(B * A, n))
    return H.reshape(B, A, n, n)


def _coriolis_q_chunk(robot: Robot, qb: Array, vb: Array) -> Array:
    B, n = qb.shape[0], robot.nv
    cols = body_columns(robot, forward_kinematics_batch(robot, qb))
    d2D = _second_derivatives(robot, cols, B)
    # Σ_jk v_j v_k (∂²D[j, l, i, k] − ½ ∂²D[i, l, j, k])
    dc = np.einsum("bjlik,bj,bk->bil", d2D, vb, vb)
    dc -= 0.5 * np.einsum("biljk,bj,bk->bil", d2D, vb, vb)
    if has_hamel(robot):
        dD = mass_matrix_derivatives_from_columns(robot, cols, B)  # [b, l, i, j]
        vl = np.broadcast_to(vb[:, None, :], (B, n, n))
        H = _hamel_of_rows(robot, dD, vl)  # [b, l] = H(∂_l D v)
        dc -= np.einsum("blij,bj->bil", H, vb)
    return dc


def coriolis_force_derivatives(robot: Robot, q: object, qd: object) -> Array:
    """``[i, l] = ∂(C(q, q̇) q̇)_i/∂q_l`` (nv, nv) or (B, nv, nv), at fixed q̇; exact.

    The lecture's route: Christoffel symbols of ∂D, differentiated by ∂²D
    (:func:`mass_matrix_second_derivatives`), minus ``H(∂_l D q̇) q̇`` for a floating
    base or ball joints (module docstring). Tangent space as the contract: column l
    is ``d/dε (C q̇)(integrate(q, ε e_l), q̇)`` at ε = 0. Cost O(nv⁴) per state: a
    reference for the fast recursions, not a fast path.

    Raises:
        StateError: one state's ∂²D work array (nv⁴ float64) would exceed
            MAX_RESULT_BYTES (batches are chunked, so B does not matter).
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    _check_size(robot, 1, "coriolis_force_derivatives")  # chunks hold one state or more
    parts = [
        _coriolis_q_chunk(robot, qb[s], vb[s])
        for s in chunks(qb.shape[0], _per_state_bytes(robot))
    ]
    out = np.concatenate(parts, axis=0)
    return result(out, single, "coriolis_force_derivatives", robot, q=qb, qd=vb)


def coriolis_force_velocity_derivatives(robot: Robot, q: object, qd: object) -> Array:
    """``[i, m] = ∂(C(q, q̇) q̇)_i/∂q̇_m`` (nv, nv) or (B, nv, nv); exact.

    ``2 C + H(p) − [H(D e_m) q̇]_m`` with ``C``
    :func:`mtr_dyn.dynamics.euler_lagrange.coriolis_matrix`,
    ``p = D q̇`` (module docstring); ``2 C`` for a fixed base without ball joints.
    """
    n = robot.nv
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    parts = []
    for s in chunks(qb.shape[0], 8 * 5 * n**3):
        B = qb[s].shape[0]
        cols = body_columns(robot, forward_kinematics_batch(robot, qb[s]))
        dcdv = 2.0 * coriolis_from(mass_matrix_derivatives_from_columns(robot, cols, B), vb[s])
        if has_hamel(robot):
            D = mass_matrix_from_columns(robot, cols, B)
            dcdv -= hamel(robot, D, vb[s])  # 2 C_Chr − H(p)
            eye = np.broadcast_to(np.eye(n), (B, n, n))
            Hm = _hamel_of_rows(robot, np.broadcast_to(D[:, None], (B, n, n, n)), eye)
            dcdv -= np.einsum("bmij,bj->bim", Hm, vb[s])
        parts.append(dcdv)
    out = np.concatenate(parts, axis=0)
    return result(out, single, "coriolis_force_velocity_derivatives", robot, q=qb, qd=vb)
