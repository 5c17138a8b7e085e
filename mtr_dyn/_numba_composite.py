"""Compiled per-state loop of :mod:`mtr_dyn.composite_inertia` (numba).

Forward kinematics (:func:`mtr_dyn._numba_kernels._forward`), the twists ``S_k``,
the spatial inertias about the world origin summed into composites by one backward
pass, then ``D_ij = S_i · (I^c_βj S_j)`` over each column's support (lower triangle
by increasing supports, mirrored). 1-dof joints and a floating base; strict IEEE
arithmetic; arrays C-contiguous float64 / int64. Imported lazily (extra ``fast``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._numba_kernels import _FAST, _forward, _twists, _world_inertia


@njit(cache=True, nogil=True, fastmath=_FAST)
def composite_mass_matrix_batch(
    q, floating, jpar, jrev, jC, jp, jPa, jaxis, mass, com_local, inertia, parent, carrier,
    sup, nsup, col_rev, armature, out,
):  # fmt: skip
    """``out[s] = D(q_s)`` (B, nv, nv) by composite inertias (module docstring)."""
    B = q.shape[0]
    nb = com_local.shape[0]
    nv = col_rev.shape[0]
    R = np.empty((nb, 3, 3))
    p = np.empty((nb, 3))
    com = np.empty((nb, 3))
    z = np.empty((nv, 3))
    o = np.empty((nv, 3))
    Apose = np.empty((3, 4))
    S = np.empty((nv, 6))
    Iw = np.empty((3, 3))
    Ic = np.empty((nb, 6, 6))
    F = np.empty(6)
    for s in range(B):
        _forward(q[s], floating, jpar, jrev, jC, jp, jPa, jaxis, com_local, Apose, R, p, com, z, o)
        _twists(z, o, col_rev, S)
        # I_b about the origin: [[𝓘 + m(|c|² 1 − c cᵀ), m [c]×], [−m [c]×, m 1]].
        for b in range(nb):
            _world_inertia(R, b, inertia, Iw)
            m = mass[b]
            c0, c1, c2 = com[b, 0], com[b, 1], com[b, 2]
            cc = c0 * c0 + c1 * c1 + c2 * c2
            I = Ic[b]
            for r in range(3):
                for cidx in range(3):
                    I[r, cidx] = Iw[r, cidx] - m * com[b, r] * com[b, cidx]
                    I[3 + r, 3 + cidx] = 0.0
                I[r, r] += m * cc
                I[3 + r, 3 + r] = m
            I[0, 3], I[0, 4], I[0, 5] = 0.0, -m * c2, m * c1
            I[1, 3], I[1, 4], I[1, 5] = m * c2, 0.0, -m * c0
            I[2, 3], I[2, 4], I[2, 5] = -m * c1, m * c0, 0.0
            for r in range(3):
                for cidx in range(3):
                    I[3 + r, cidx] = I[cidx, 3 + r]
        for b in range(nb - 1, 0, -1):
            pb = parent[b]
            for r in range(6):
                for cidx in range(6):
                    Ic[pb, r, cidx] += Ic[b, r, cidx]
        D = out[s]
        for j in range(nv):
            b = carrier[j]
            I = Ic[b]
            for r in range(6):
                x = 0.0
                for cidx in range(6):
                    x += I[r, cidx] * S[j, cidx]
                F[r] = x
            for t in range(nsup[b]):
                i = sup[b, t]
                if i > j:
                    break
                x = 0.0
                for r in range(6):
                    x += S[i, r] * F[r]
                D[i, j] = x
                D[j, i] = x
            D[j, j] += armature[j]
