"""D(q) by composite inertias: the lecture's sum over bodies, summed over subtrees.

The lecture writes ``D = Σ_b m_b J_vbᵀ J_vb + J_ωbᵀ R_b I_b R_bᵀ J_ωb``. With the
Jacobian columns as twists at the world origin, ``S_k = (z_k, o_k × z_k)`` (revolute)
or ``(0, z_k)`` (prismatic), and ``I_b`` the spatial inertia of body b about the world
origin (:mod:`mtr_dyn.spatial_derivatives`), each term is ``J_bᵀ M_b J_b = S_bᵀ I_b S_b``
(a change of reference point moves the twists and the inertia by the same
transform, which cancels), so

    ``D_ij = Σ_{b : i, j ∈ supp b} S_iᵀ I_b S_j``.

Exchange the sums. Columns i and j are both in the support of b exactly when b lies
beyond both joints; in a tree the two joints are then on one path from the root, say
joint i's carrier body ``β_i`` at or before ``β_j`` (``i ∈ supp β_j``), and the bodies
beyond both are the subtree of ``β_j``. All ``I_b`` are in one frame, so they add:

    ``D_ij = S_iᵀ I^c_{β_j} S_j``,  ``I^c_b = Σ_{b' ⪰ b} I_b'`` (one backward pass),

for ``i ∈ supp β_j`` (and ``D_ji = D_ij``), plus the armature on the diagonal. This
is the composite-rigid-body form: O(nb) inertia sums and O(Σ_j |supp β_j|) six-vector
products per state, against O(Σ_b |supp b|²) for the sum over bodies, so on a
chain of n joints O(n²) instead of O(n³). Floating base and ball joints: their
columns are carried by the root or the ball's child, and the formula holds as is.

:func:`mtr_dyn.dynamics.mass_matrix` (the literal sum) stays the reference; a property
test holds the two equal to round-off.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import fastpath
from .kinematics import forward_kinematics_batch
from .model import Robot
from .spatial_derivatives import _columns, _inertias, _tree
from .state import configuration, result

Array = NDArray[np.float64]


def _numpy_batch(robot: Robot, q: Array) -> Array:
    kin = forward_kinematics_batch(robot, q)
    tree = _tree(robot)
    S = _columns(robot, kin)  # (B, n, 6)
    Ic = _inertias(robot, kin)  # (B, nb, 6, 6), summed into composites below
    for b in range(len(robot.bodies) - 1, 0, -1):
        Ic[:, tree.parent[b]] += Ic[:, b]
    F = np.einsum("bkij,bkj->bki", Ic[:, tree.carrier], S)  # I^c_βj S_j
    G = np.einsum("bic,bjc->bij", S, F)  # S_i · I^c_βj S_j
    mask = tree.moves_axis  # [i, j]: i ∈ supp β_j
    D = np.where(mask, G, np.where(mask.T, np.swapaxes(G, 1, 2), 0.0))
    idx = np.arange(robot.nv)
    D[:, idx, idx] += robot.armature
    return D


def _compiled_batch(robot: Robot, q: Array) -> Array:
    from . import _numba_composite as kernels

    pk, tree = fastpath.packed(robot), _tree(robot)
    # Zeroed: the loop writes only the pairs on one root path (the others are 0).
    out = np.zeros((q.shape[0], robot.nv, robot.nv))
    kernels.composite_mass_matrix_batch(
        np.ascontiguousarray(q, dtype=float), pk.floating, pk.jpar, pk.jrev, pk.jC, pk.jp,
        pk.jPa, pk.jaxis, pk.mass, pk.com, pk.inertia, tree.parent, tree.carrier, pk.sup,
        pk.nsup, pk.col_rev, pk.armature, out,
    )  # fmt: skip
    return out


def mass_matrix_composite(robot: Robot, q: object, *, numba: bool | None = None) -> Array:
    """``D(q)`` (nv, nv) [kg m², kg], or (B, nv, nv), by composite inertias.

    ``D_ij = S_iᵀ I^c_{β_j} S_j`` for ``i ∈ supp β_j`` (module docstring), world-frame
    twists and inertias about the world origin, plus the armature. Equal to
    :func:`mtr_dyn.mass_matrix` to round-off. ``numba``: as :mod:`mtr_dyn.fastpath`
    (the compiled loop for robots without ball joints when numba imports).
    """
    qb, single = configuration(robot, q)
    if fastpath._kernel_path(robot, numba):
        D = _compiled_batch(robot, qb)
    else:
        D = _numpy_batch(robot, qb)
    return result(D, single, "mass_matrix_composite", robot, q=qb)
