"""Exact derivatives of the dynamics, from the lecture's quantities (issue 14).

Gravity: ``g(q) = ∂P/∂q = −Σ_i m_i J_vciᵀ g`` (:func:`mtr_dyn.dynamics.gravity_vector`),
so ``∂g/∂q_k = −Σ_i m_i (∂J_vci/∂q_k)ᵀ g`` with ``g`` the world gravity vector
(m/s²) and the com Jacobian columns ``J_vci`` in the world frame. The column
derivatives are exact, by the same rules :mod:`mtr_dyn.dynamics` uses for ∂D/∂q
(``z`` a column's world axis, ``c`` the com, ``o`` a joint's origin):

* k revolute and k an ancestor of (or equal to) column i's joint: the whole column
  turns with ``z_k``: ``∂J_vi/∂q_k = z_k × J_vi``;
* column i's joint a strict ancestor of k: only the com moves, by ``J_vk``:
  ``∂J_vi/∂q_k = z_i × J_vk`` (revolute i), 0 (prismatic i);
* prismatic k before i: nothing turns, 0.

Tangent space (floating base, ball joints), as Pinocchio's
``computeGeneralizedGravityDerivatives``: column k of the result is
``d/dε g(integrate(q, ε e_k))`` at ε = 0, the derivative along the direction ``X_k``
that v measures (:func:`mtr_dyn.configuration.integrate`), not a partial derivative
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

import numpy as np
from numpy.typing import NDArray

from .dynamics import BodyColumns, _chunks, body_columns
from .kinematics import forward_kinematics_batch
from .model import Robot
from .rotations import cross
from .state import configuration, result

Array = NDArray[np.float64]


def _body_gravity_derivatives(bc: BodyColumns, gravity: Array) -> Array:
    """``−m (∂J_v/∂q)ᵀ g`` of one body over its columns: (B, n_b, n_b) ``[i, k]``."""
    nb = bc.cols.size
    order = np.arange(nb)
    base = ~bc.is_joint
    # Columns that all turn with each other: the base's six, a ball's three.
    same = (base[:, None] & base[None, :]) | (
        bc.ball[:, None] & bc.ball[None, :] & (bc.joint[:, None] == bc.joint[None, :])
    )
    k_le_i = ((order[:, None] <= order[None, :]) | same) & bc.revolute[:, None]
    i_lt_k = (order[None, :] < order[:, None]) & bc.revolute[None, :] & ~same
    # gX[k, i] = gᵀ (z_k × J_vi) = z_k · (J_vi × g)
    W = cross(bc.Jv, np.broadcast_to(gravity, bc.Jv.shape))
    gX = np.einsum("bkc,bic->bki", bc.axes, W)
    # gᵀ ∂J_vi/∂q_k, indexed [k, i]
    dP = k_le_i[None] * gX + i_lt_k[None] * np.swapaxes(gX, 1, 2)
    return -bc.mass * np.swapaxes(dP, 1, 2)


def _gravity_derivatives_batch(robot: Robot, qb: Array) -> Array:
    n = robot.nv
    gravity = np.asarray(robot.gravity, dtype=float)
    parts = []
    # Work per state: ~10 (n_b, n_b, 3) arrays per body, n_b ≤ nv.
    per_state = 8 * 30 * n * n * max(len(robot.bodies), 1)
    for s in _chunks(qb.shape[0], per_state):
        B = qb[s].shape[0]
        G = np.zeros((B, n, n))
        for bc in body_columns(robot, forward_kinematics_batch(robot, qb[s])):
            if bc.cols.size == 0 or bc.mass == 0.0:
                continue
            cols = bc.cols
            G[:, cols[:, None], cols[None, :]] += _body_gravity_derivatives(bc, gravity)
        parts.append(G)
    return np.concatenate(parts, axis=0)


def gravity_derivatives(robot: Robot, q: object) -> Array:
    """``G[i, k] = ∂g_i/∂q_k`` (nv, nv) [N m/rad, N/m], or (B, nv, nv); exact.

    ``∂g/∂q_k = −Σ_i m_i (∂J_vci/∂q_k)ᵀ g`` (world frame, column rules in the module
    docstring). Floating base and ball joints: column k is the tangent-space
    derivative ``d/dε g(integrate(q, ε e_k))`` at ε = 0, as Pinocchio's
    ``computeGeneralizedGravityDerivatives``; base rows and columns in the base frame.
    """
    qb, single = configuration(robot, q)
    return result(
        _gravity_derivatives_batch(robot, qb), single, "gravity_derivatives", robot, q=qb
    )
