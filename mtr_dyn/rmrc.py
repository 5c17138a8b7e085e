"""Inverse kinematics by resolved-motion rate control (Whitney 1972; REMINDER 4).

Iterate ``δθ = J⁺ δx`` with the pose error (world frame)

    ``δx = [p_d − p; rotvec(R_d Rᵀ)]``

where ``rotvec`` is the axis-angle log map: a difference of Euler angles is not a
rotation error and does not converge in general (ERRATA 9). ``J`` is the geometric
Jacobian of the link origin (linear rows, then angular, world axes), so δx and J
match. Near singularities the step uses damped least squares with adaptive damping
(Nakamura & Hanafusa 1986; Maciejewski & Klein 1988)
``λ² = (1 − (σ_min/ε)²) λ_max² · min(1, |δx|)`` when ``σ_min < ε``, else 0 (the
factor ``min(1, |δx|)`` lets the damping fade out as the error vanishes, so the last
steps are undamped Gauss-Newton and converge fast), applied through the
SVD ``δθ = Σ σ_i/(σ_i² + λ²) v_i u_iᵀ δx``; and every step is scaled so that
``max |δθ_i| <= step_limit``.

Floating base: all nv dofs are solved for; the base is integrated on its manifold
with the quasi-velocity step ``(δv_lin, δω)`` (base frame): ``p ← p + R δv_lin``,
``R ← R exp([δω]×)`` (quaternion rebuilt from R).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import StateError
from .jacobian import point_jacobian_batch
from .kinematics import forward_kinematics_batch, frame_pose_batch
from .model import Robot
from .pseudoinverse import DEFAULT_RTOL
from .rotations import (
    matrix_from_axis_angle,
    matrix_from_quaternion,
    quaternion_from_matrix,
    rotation_vector_from_matrix,
)
from .state import configuration

Array = NDArray[np.float64]

# Adaptive damping switches on below this smallest singular value (m or rad per
# unit rate): a fraction of the arm scale of the lecture's robots (~1 m).
SINGULAR_THRESHOLD = 0.05


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`solve_ik`: q (nq,), whether both tolerances were met, the
    number of steps taken, and the final errors (m, rad)."""

    q: Array
    converged: bool
    steps: int
    position_error: float
    rotation_error: float


def pose_error(T: Array, T_target: Array) -> Array:
    """``δx = [p_d − p; rotvec(R_d Rᵀ)]`` (6,) in world axes (m, rad)."""
    return np.concatenate(
        [T_target[:3, 3] - T[:3, 3], rotation_vector_from_matrix(T_target[:3, :3] @ T[:3, :3].T)]
    )


def _integrate(robot: Robot, q: Array, dv: Array) -> Array:
    out = q.copy()
    if robot.floating_base:
        R = matrix_from_quaternion(q[3:7])
        out[0:3] = q[0:3] + R @ dv[0:3]
        w = dv[3:6]
        angle = float(np.linalg.norm(w))
        if angle > 0.0:
            R = R @ matrix_from_axis_angle(w / angle, angle)
        out[3:7] = quaternion_from_matrix(R)
    out[robot.base_nq :] = q[robot.base_nq :] + dv[robot.base_nv :]
    return out


def solve_ik(
    robot: Robot,
    q0: object,
    link: str,
    T_target: object,
    *,
    max_steps: int = 200,
    tol_pos: float = 1e-9,
    tol_rot: float = 1e-9,
    step_limit: float = 0.2,
    damping: float = 0.05,
    singular_threshold: float = SINGULAR_THRESHOLD,
) -> IKResult:
    """Move ``link``'s frame to ``T_target`` (4, 4), starting from ``q0`` (nq,).

    Args:
        robot: the model (fixed or floating base).
        q0: start configuration (nq,).
        link: a link name.
        T_target: desired ``T_world_link``.
        max_steps: iteration budget.
        tol_pos, tol_rot: convergence tolerances on ``|p_d − p|`` (m) and on the
            rotation angle of ``R_d Rᵀ`` (rad).
        step_limit: largest ``|δθ_i|`` per step (rad or m; base entries included).
        damping: λ_max of the adaptive damping.
        singular_threshold: ε of the adaptive damping.

    Joint limits are not enforced. An arm with fewer than 6 dofs converges (in the
    least-squares sense) only to poses it can reach, e.g. poses from its own FK.
    """
    qb, single = configuration(robot, q0)
    if not single:
        raise StateError("solve_ik takes one start configuration (nq,), not a batch")
    T_d = np.asarray(T_target, dtype=float)
    if T_d.shape != (4, 4) or not np.all(np.isfinite(T_d)):
        raise StateError(f"T_target must be a finite 4x4 transform, got shape {T_d.shape}")
    if not (max_steps >= 0 and step_limit > 0 and damping >= 0 and singular_threshold > 0):
        raise StateError("need max_steps >= 0, step_limit > 0, damping >= 0, threshold > 0")
    frame = robot.frame(link)
    q = qb[0]
    steps = 0
    while True:
        kin = forward_kinematics_batch(robot, q[None])
        T = frame_pose_batch(robot, kin, link)[0]
        dx = pose_error(T, T_d)
        e_pos, e_rot = float(np.linalg.norm(dx[:3])), float(np.linalg.norm(dx[3:]))
        if (e_pos <= tol_pos and e_rot <= tol_rot) or steps >= max_steps:
            break
        J = point_jacobian_batch(robot, kin, frame.body, T[None, :3, 3])[0]
        U, s, Vt = np.linalg.svd(J, full_matrices=False)
        s_min = s[-1] if J.shape[0] <= J.shape[1] else 0.0
        lam2 = 0.0
        if s_min < singular_threshold:
            lam2 = (1.0 - (s_min / singular_threshold) ** 2) * damping**2
            lam2 *= min(1.0, float(np.linalg.norm(dx)))  # fades out near the solution
        keep = s > DEFAULT_RTOL * s[0]
        gain = np.where(keep, s / np.where(keep, s**2 + lam2, 1.0), 0.0)
        dq = Vt.T @ (gain * (U.T @ dx))
        biggest = float(np.max(np.abs(dq))) if dq.size else 0.0
        if biggest > step_limit:
            dq *= step_limit / biggest
        q = _integrate(robot, q, dq)
        steps += 1
    converged = e_pos <= tol_pos and e_rot <= tol_rot
    return IKResult(q, converged, steps, e_pos, e_rot)
