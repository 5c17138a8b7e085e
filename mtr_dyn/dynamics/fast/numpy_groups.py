"""Reference and live: the numpy path of D, g, C q̇ + g and τ, by groups of bodies.

The literal D (the lecture's ``D = Σ m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω``, the reference the
composite-bodies D is held to), g and the bias of validated chunks, in numpy, when the
compiled kernels are not used (:mod:`mtr_dyn.dynamics.fast.dispatch` chooses). Same
mathematics as :mod:`mtr_dyn.dynamics.euler_lagrange` (its docstring has the formulas);
only the arithmetic is arranged differently:

* **Columns.** Every entry ``k`` of v has a world axis ``z_k`` and origin ``o_k``
  (base entries: ``R e_a`` through the base origin, prismatic for the linear ones,
  revolute for the angular ones), so a link Jacobian column at the com ``c_b`` is
  ``[z_k × (c_b − o_k); z_k]`` (revolute) or ``[z_k; 0]`` (prismatic), and zero
  when k is not in the support of body b.
* **Groups** (numpy path of the literal D, g and the bias; the kernels loop over
  bodies). Bodies are split
  into groups; a group keeps the union of its bodies' supports as its columns, so
  its stacked Jacobian ``U`` (6 rows per body, world frame) is dense but for the
  zeros of the support pattern. With ``V = M U`` (``M = diag(m I₃, R I Rᵀ)`` per
  body) ``Σ_b J_bᵀ M_b J_b = Uᵀ V``: one batched matrix product per group, i.e. the
  lecture's ``D = Σ m J_vᵀ J_v + J_ωᵀ R I Rᵀ J_ω`` summed by BLAS. Fewer, larger
  groups pay fewer numpy calls but multiply more zeros, so the plan starts from one
  group per branch (the depth-first order cut after each leaf) and merges
  neighbouring groups while a cost model gains. Neighbours in depth-first order
  share the most columns, and the columns of a merged range are counted in O(1)
  (``Σ`` leaf depths ``− Σ`` depths of consecutive leaves' common ancestors), so
  the plan costs O(n log n) (a heap of neighbour pairs) plus the size of the support
  pattern itself. A long branch is cut so that no group exceeds
  ``grouping._GROUP_ENTRIES_MAX`` bodies × columns (:mod:`mtr_dyn.dynamics.fast.grouping`).
* **Bias without the (n, n, n) tensor.** Contracting the Christoffel symbols
  with q̇ twice gives the identity ``Σ_ij c_ijk q̇_i q̇_j = (Ḋ q̇ − ½ ∂(q̇ᵀ D q̇)/∂q)_k``.
  With ``D = Σ_b J_bᵀ M_b J_b``, the rules ``∂(J_v q̇)/∂q_k = J̇_v,k`` (a velocity
  is the time derivative of a position) and ``∂ω/∂q_k = J̇_ω,k + z_k × ω`` (from
  ``∂z_i/∂q_k = z_k × z_i`` for k ≤ i), and ``∂(R I Rᵀ)/∂q_k = [z_k]× 𝓘 − 𝓘 [z_k]×``,
  the ``z_k · (ω × 𝓘 ω)`` terms cancel and what is left is

      ``C q̇ = Σ_b J_vbᵀ m_b J̇_vb q̇ + J_ωbᵀ (𝓘_b J̇_ωb q̇ + ω_b × 𝓘_b ω_b)``,

  with the column derivatives of the module docstring of :mod:`mtr_dyn.dynamics.euler_lagrange`
  written as time derivatives: ``J̇_ω,k = ż_k = ω_β × z_k`` (β: the body carrying
  axis k), ``J̇_v,k = ż_k × (c_b − o_k) + z_k × (ċ_b − ȯ_k)`` (revolute) or ``ż_k``
  (prismatic). For a floating base the base columns move with the base, and
  the same expression is the Christoffel term minus the Boltzmann-Hamel term
  (both sides are the true bias; checked against the tensor path and
  Newton-Euler in the tests and in ``benchmarks/bench_dynamics.py --check``).
  ``g(q) = −Σ m_b J_vbᵀ g`` is the same sum with the com accelerations replaced by
  ``−g``, so ``C q̇ + g`` comes from one pass, and ``τ = D q̈ + C q̇ + g`` adds
  ``J q̈`` to ``J̇ q̇`` (``D q̈ = Σ J_bᵀ M_b J_b q̈`` without forming D).

Layout: batch first, chunks of :data:`NUMPY_CHUNK` states (they fit in cache), no
Python loop over states; Python loops run over joints (forward kinematics) and
over groups only. The plan (groups, masks, scatter indices) is built once per
model and kept by the robot's layout (:mod:`mtr_dyn.compiled.packing`, whose
``packed`` part, the one packing of the model, is all the kernels read).

Ball joints. A ball joint's three entries of v are three revolute columns about
its child frame's axes (:mod:`mtr_dyn.kinematics.forward`); the axes turn with the child,
so their rates use the child's ω (``col_body`` is the child for a ball column, the
parent for a 1-dof one: the same rate, since a 1-dof axis is fixed in both). In
``J̇ q̇`` alone the parent's ω would do as well, as the difference ``Σ_a (w × z_a) v_a``
is ``w × w = 0`` with ``w = R_child ω_rel``; the child's ω gives ``J̇`` itself. The
formula ``C q̇ = Σ J_bᵀ (M_b J̇_b q̇ + ...)`` is the virtual-work form of Newton-Euler,
valid for quasi-velocities, so it carries the Boltzmann-Hamel term of
:mod:`mtr_dyn.dynamics.euler_lagrange` without writing it. The compiled kernels handle 1-dof
joints only: a robot with ball joints always takes the numpy path, whatever
``numba`` says (tests/model/test_ball_joints.py checks both paths agree with the tensor
formulas and with Pinocchio).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.dynamics.fast.numpy_plan import (
    Frame,
    Plan,
    cross3,
    frame,
    jacobians,
    passes,
    plan,
    scatter,
    scatter_vec,
)
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross

Array = NDArray[np.float64]

#: States per chunk of the numpy path: large enough to amortise numpy's per-call
#: cost, small enough for the per-group work arrays (tens of kB per state on a
#: 38-dof tree) to stay in cache. Peak memory is a few hundred MB at most, whatever
#: the batch size: a model whose groups need more per state is evaluated in passes
#: of fewer states (``compiled.packing.WORK_BYTES_MAX``), down to one state.
NUMPY_CHUNK = 512


def mass_matrix_literal(robot: Robot, q: Array, out: Array | None = None) -> Array:
    """The literal ``D = Σ_b J_bᵀ M_b J_b`` (B, nv, nv) of a validated chunk, by groups
    (armature on the diagonal); ``out``: a C-contiguous (B, nv, nv) array to write into.
    A chunk larger than the plan's ``max_states`` is evaluated in passes."""
    pl = plan(robot)
    if out is not None or q.shape[0] > pl.max_states:
        if out is None:
            out = np.empty((q.shape[0], pl.nv, pl.nv))
        for i in range(0, q.shape[0], pl.max_states):
            out[i : i + pl.max_states] = _numpy_mass_matrix(robot, pl, q[i : i + pl.max_states])
        return out
    return _numpy_mass_matrix(robot, pl, q)


def _numpy_mass_matrix(robot: Robot, pl: Plan, q: Array) -> Array:
    return numpy_mass_matrix_of(pl, frame(robot, pl, q))


def numpy_mass_matrix_of(pl: Plan, fr: Frame) -> Array:
    """``D`` (B, nv, nv) of a chunk whose kinematics ``fr`` is computed (numpy path)."""
    B, n = fr.zT.shape[0], pl.nv
    D = np.zeros((B, n, n))
    for g in pl.groups:
        U, _, z = jacobians(fr, g)
        V = np.empty_like(U)
        np.multiply(U[:, :, 0:3], pl.masses[g.bodies][:, None, None], out=V[:, :, 0:3])
        # 𝓘 J_ω = (𝓘 z) masked: contiguous operands keep matmul on its fast path.
        np.multiply(fr.Iw[:, g.bodies] @ z, g.lin_s, out=V[:, :, 3:6])
        K = 6 * g.bodies.size
        Ur = U.reshape(B, K, -1)
        G = np.matmul(np.swapaxes(Ur, 1, 2), V.reshape(B, K, -1))
        if g.full:
            D += G
        else:
            scatter(D, g, G)
    idx = np.arange(n)
    D[:, idx, idx] += pl.armature
    return D


def gravity(robot: Robot, q: Array) -> Array:
    """``g(q) = −Σ m_b J_vbᵀ g`` (B, nv) of a validated chunk (in passes when large)."""
    pl = plan(robot)
    if q.shape[0] > pl.max_states:
        return np.concatenate([gravity(robot, q[s]) for s in passes(pl, q)])
    return numpy_gravity_of(robot, pl, frame(robot, pl, q))


def numpy_gravity_of(robot: Robot, pl: Plan, fr: Frame) -> Array:
    """``g`` (B, nv) of a chunk whose kinematics ``fr`` is computed (numpy path)."""
    out = np.zeros((fr.zT.shape[0], pl.nv))
    for g in pl.groups:
        U, _, _ = jacobians(fr, g)
        w = -pl.masses[g.bodies][:, None] * robot.gravity  # (nG, 3)
        tau = np.einsum("bgck,gc->bk", U[:, :, 0:3], w)
        scatter_vec(out, g, tau)
    return out


def bias(
    robot: Robot, q: Array, v: Array, a: Array | None = None, *, gravity: bool = True
) -> Array:
    """``C q̇ (+ g) (+ D q̈)`` (B, nv) of a validated chunk (in passes when large); with
    ``a`` given, ``D a + C q̇ + g``."""
    pl = plan(robot)
    if q.shape[0] > pl.max_states:
        parts = [
            bias(robot, q[s], v[s], None if a is None else a[s], gravity=gravity)
            for s in passes(pl, q)
        ]
        return np.concatenate(parts)
    return numpy_bias_of(robot, pl, frame(robot, pl, q), v, a, gravity)


def numpy_bias_of(
    robot: Robot, pl: Plan, fr: Frame, v: Array, a: Array | None, gravity: bool
) -> Array:
    """:func:`bias_chunk` of a chunk whose kinematics ``fr`` is computed (numpy path)."""
    B, nb = fr.zT.shape[0], pl.nb
    kin = fr.kin
    # Body velocities from the columns: ω_b = Σ J_ω,k v_k, ċ_b = Σ J_v,k v_k.
    w = np.zeros((B, nb, 3))
    cd = np.zeros((B, nb, 3))
    Us = []
    for g in pl.groups:
        U, d, z = jacobians(fr, g)
        vel = (U @ v[:, None, g.cols, None])[..., 0]  # (B, nG, 6)
        cd[:, g.bodies] = vel[:, :, 0:3]
        w[:, g.bodies] = vel[:, :, 3:6]
        Us.append((U, d, z))
    # Column rates: ż_k = ω_β × z_k, ȯ_k = ċ_β + ω_β × (o_k − c_β).
    wb = np.swapaxes(w[:, pl.col_body], 1, 2)  # (B, 3, nv)
    zdT = cross3(wb, fr.zT, np.empty_like(fr.zT))
    rel = fr.oT - np.swapaxes(kin.com[:, pl.col_body], 1, 2)
    odT = cross3(wb, rel, np.empty_like(rel))
    odT += np.swapaxes(cd[:, pl.col_body], 1, 2)
    out = np.zeros((B, pl.nv))
    gvec = robot.gravity if gravity else np.zeros(3)
    for g, (U, d, z) in zip(pl.groups, Us, strict=True):
        zd = zdT[:, None, :, g.cols]  # (B, 1, 3, nC)
        od = odT[:, None, :, g.cols]
        rel_v = cd[:, g.bodies, :, None] - od  # ċ_b − ȯ_k
        t1 = cross3(zd, d, np.empty_like(d))
        t2 = cross3(z, rel_v, np.empty_like(d))
        Jd = np.empty_like(U)
        np.add(t1, t2, out=Jd[:, :, 0:3])
        Jd[:, :, 0:3] *= g.lin_s
        Jd[:, :, 0:3] += zd * g.pri_s
        np.multiply(zd, g.lin_s, out=Jd[:, :, 3:6])
        acc = (Jd @ v[:, None, g.cols, None])[..., 0]  # (B, nG, 6): J̇ q̇
        if a is not None:
            acc += (U @ a[:, None, g.cols, None])[..., 0]
        m = pl.masses[g.bodies]
        Iw = fr.Iw[:, g.bodies]
        wg = w[:, g.bodies]
        F = np.empty((B, g.bodies.size, 6))
        F[:, :, 0:3] = m[:, None] * (acc[:, :, 0:3] - gvec)
        Iww = (Iw @ wg[..., None])[..., 0]
        F[:, :, 3:6] = (Iw @ acc[:, :, 3:6, None])[..., 0] + cross(wg, Iww)
        K = 6 * g.bodies.size
        tau = (np.swapaxes(U.reshape(B, K, -1), 1, 2) @ F.reshape(B, K, 1))[..., 0]
        scatter_vec(out, g, tau)
    if a is not None:
        out += pl.armature * a
    return out
