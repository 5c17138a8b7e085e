"""Live: D(q) by composite bodies: the lecture's sum over bodies, summed over subtrees first.

The lecture writes ``D = Σ_b m_b J_vbᵀ J_vb + J_ωbᵀ 𝓘_b J_ωb`` with ``𝓘_b = R_b I_b R_bᵀ``
and the com Jacobian columns ``J_v,k(c_b) = z_k × (c_b − o_k)``, ``J_ω,k = z_k``
(revolute) or ``J_v,k = z_k``, ``J_ω,k = 0`` (prismatic), zero when k is not in the
support of body b (world frame; base columns: ``R e_a`` through the base origin).

**Exchange the sums.** Entry (i, j) collects the bodies whose support holds both
columns. In a tree these are the bodies beyond both joints, so the two joints lie on
one path from the root: say column i is on the root path of column j's carrier
``β_j`` (the child of its joint; ``i ∈ supp β_j``, i = j included), and the bodies
are the subtree ``b ⪰ β_j``:

    ``D_ij = Σ_{b ⪰ β_j} m_b J_v,i(c_b) · J_v,j(c_b) + z_i · 𝓘_b z_j``  (revolute i, j).

**One body per subtree (parallel axes).** Let the subtree have mass ``M = Σ m_b``,
com ``c = Σ m_b c_b / M`` and ``c_b = c + d_b`` (so ``Σ m_b d_b = 0``).
``J_v,k(c_b) = J_v,k(c) + z_k × d_b``; expanded, the terms linear in ``d_b`` vanish
under ``Σ m_b`` and the quadratic one is ``z_i · (m_b [d_b]×ᵀ [d_b]×) z_j``, so

    ``D_ij = M J_v,i(c) · J_v,j(c) + z_i · 𝓘^c z_j``,
    ``𝓘^c = Σ_{b ⪰ β_j} 𝓘_b + m_b [d_b]×ᵀ [d_b]×``  (``[d]×ᵀ[d]× = |d|² 1 − d dᵀ``):

the lecture's own formula for one body, the composite of the subtree (mass M at c,
rotational inertia 𝓘^c about c). Prismatic i or j: drop that side's angular part and
read ``z`` for its ``J_v``; the same expansion holds. Written with the force of column
j on the composite, ``F_v = M J_v,j(c)``, ``F_ω = 𝓘^c J_ω,j``, and
``(z × d) · F = z · (d × F)``:

    ``D_ij = z_i · ((c − o_i) × F_v + F_ω)`` (revolute i), ``z_i · F_v`` (prismatic i).

**Composites by one backward pass.** A subtree is its root body joined with its
children's subtrees, two parts at a time: for ``(M_1, c_1, 𝓘_1)`` and ``(M_2, c_2,
𝓘_2)`` with ``e = c_2 − c_1`` the offsets from the joint com are ``d_1 = −(M_2/M) e``
and ``d_2 = (M_1/M) e``, so

    ``M = M_1 + M_2``, ``c = c_1 + (M_2/M) e``, ``𝓘 = 𝓘_1 + 𝓘_2 + μ [e]×ᵀ[e]×``,
    ``μ = M_1 M_2 / M`` (the reduced mass; ``μ = 0`` and ``c = c_1`` when M = 0).

The masses and the ratios are fixed by the model (computed once per robot); only the
coms and the inertias change with q.

Accuracy. Every lever arm here (``c − o_i``, ``e``, ``d_b``) is a distance inside the
robot, as in the literal sum. The spatial form ``D_ij = S_iᵀ I^c S_j`` with inertias
about the world origin gives the same numbers but adds terms of size ``m |c|²`` that
cancel (the PUMA 560's d66 = 4e-5 kg m² came out 4e-14 relative off that way).

Cost per state: O(nb) combinations and O(Σ_j |supp β_j|) pairs, i.e. O(n²) on a
chain of n joints, against O(Σ_b |supp b|²) = O(n³) for the sum over bodies.
Floating base: its six columns are carried by the root (the composite of the whole
robot); ball joints: three revolute columns carried by the ball's child.

:func:`mtr_dyn.dynamics.fast.dispatch.mass_matrix_chunk` with ``literal=True`` keeps the literal
sum as the reference; a property test holds the two equal to round-off.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import kernel_path
from mtr_dyn.compiled.packing import composites, packed, tree
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import cross
from mtr_dyn.model.state import configuration, result

Array = NDArray[np.float64]


def numpy_batch(robot: Robot, q: Array) -> Array:
    """``D`` (B, nv, nv) of a validated batch by composites, in numpy (any joints)."""
    kin = forward_kinematics_batch(robot, q)
    tr, cp = tree(robot), composites(robot)
    B, n, off = q.shape[0], robot.nv, robot.base_nv
    inertia = np.stack([b.inertia for b in robot.bodies])
    Ic = kin.R @ inertia[None] @ np.swapaxes(kin.R, -1, -2)  # 𝓘_b about c_b
    cc = kin.com.copy()
    for b in range(len(robot.bodies) - 1, 0, -1):
        p = tr.parent[b]
        e = cc[:, b] - cc[:, p]
        cc[:, p] += cp.weight[b] * e
        # μ [e]×ᵀ[e]× = μ (|e|² 1 − e eᵀ)
        Ic[:, p] += Ic[:, b] + cp.reduced[b] * (
            np.einsum("bc,bc->b", e, e)[:, None, None] * np.eye(3) - e[:, :, None] * e[:, None, :]
        )
    z = np.empty((B, n, 3))
    o = np.empty((B, n, 3))
    if robot.floating_base:
        z[:, 0:3] = np.swapaxes(kin.R[:, 0], 1, 2)  # row a: R e_a
        z[:, 3:6] = z[:, 0:3]
        o[:, 0:6] = kin.p[:, 0][:, None, :]
    z[:, off:] = kin.z
    o[:, off:] = kin.o
    rev = tr.revolute[None, :, None]
    c = cc[:, tr.carrier]  # (B, nv, 3): com of the subtree beyond column j
    m = cp.mass[tr.carrier][None, :, None]
    Fv = m * np.where(rev, cross(z, c - o), z)
    Fw = np.where(rev, (Ic[:, tr.carrier] @ z[..., None])[..., 0], 0.0)
    i, j = cp.pair_i, cp.pair_j
    n_o = cross(c[:, j] - o[:, i], Fv[:, j]) + Fw[:, j]  # (c − o_i) × F_v + F_ω
    val = np.einsum("bpc,bpc->bp", z[:, i], np.where(rev[:, i], n_o, Fv[:, j]))
    D = np.zeros((B, n, n))
    D[:, j, i] = val
    D[:, i, j] = val
    idx = np.arange(n)
    D[:, idx, idx] += robot.armature
    return D


def numpy_chunk(robot: Robot, q: Array, out: Array | None = None) -> Array:
    """:func:`numpy_batch` in passes of at most ``max_states`` states (bounded work
    memory), written into ``out`` when given."""
    step = composites(robot).max_states
    if out is None and q.shape[0] <= step:
        return numpy_batch(robot, q)
    if out is None:
        out = np.empty((q.shape[0], robot.nv, robot.nv))
    for i in range(0, q.shape[0], step):
        out[i : i + step] = numpy_batch(robot, q[i : i + step])
    return out


_KERNELS: list = []  # [mtr_dyn.compiled.kernels.composite] once imported (numba is optional)


def compiled_batch(robot: Robot, q: Array, out: Array | None = None) -> Array:
    """``D`` (B, nv, nv) of a validated batch by the compiled loop (1-dof joints only).

    ``out``: a zeroed, C-contiguous (B, nv, nv) array to write into.
    """
    if not _KERNELS:
        from mtr_dyn.compiled.kernels import composite as _numba_composite

        _KERNELS.append(_numba_composite)
    kernels = _KERNELS[0]
    if out is None:
        # Zeroed: the loop writes only the pairs on one root path (the others are 0).
        out = np.zeros((q.shape[0], robot.nv, robot.nv))
    # Fewer states than a block: one state at a time (the same arithmetic, so the
    # same bits, without computing a padded block).
    if q.shape[0] >= kernels.BLOCK:
        kernel = kernels.composite_mass_matrix_blocks
    else:
        kernel = kernels.composite_mass_matrix_states
    kernel(np.ascontiguousarray(q, dtype=float), *packed(robot).composite_args, out)
    return out


def mass_matrix_composite(robot: Robot, q: object, *, numba: bool | None = None) -> Array:
    """``D(q)`` (nv, nv) [kg m², kg], or (B, nv, nv), by composite bodies.

    ``D_ij = M J_v,i(c)ᵀ J_v,j(c) + J_ω,iᵀ 𝓘^c J_ω,j`` with (M, c, 𝓘^c) the subtree
    beyond the deeper joint (module docstring), plus the armature: what
    :func:`mtr_dyn.mass_matrix` computes. ``numba``: as :mod:`mtr_dyn.dynamics.fast.dispatch`
    (the compiled loop for robots without ball joints when numba imports).
    """
    qb, single = configuration(robot, q)
    if kernel_path(robot, numba):
        D = compiled_batch(robot, qb)
    else:
        D = numpy_batch(robot, qb)
    return result(D, single, "mass_matrix_composite", robot, q=qb)
