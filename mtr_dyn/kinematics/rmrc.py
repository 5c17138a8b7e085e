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

from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.forward import forward_kinematics_batch, frame_pose_batch
from mtr_dyn.kinematics.jacobian import point_jacobian_batch
from mtr_dyn.kinematics.pseudoinverse import DEFAULT_RTOL
from mtr_dyn.model.configuration import integrate
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import (
    ROTATION_TOL,
    as_rotation,
    log_map,
    matrix_from_axis_angle,
    matrix_from_quaternion,
    quaternion_from_matrix,
    rotation_error,
)
from mtr_dyn.model.state import configuration, finite_result, real_array, real_scalar

Array = NDArray[np.float64]

# Adaptive damping switches on below this smallest singular value (m or rad per
# unit rate): a fraction of the arm scale of the lecture's robots (~1 m).
SINGULAR_THRESHOLD = 0.05

# A target rotation orthonormal to this (a few ulps: any float64 product of
# rotations) is used as given; a larger deviation (float32, text) is projected.
_ROUND_OFF = 16 * float(np.finfo(float).eps)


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
    """``δx = [p_d − p; rotvec(R_d Rᵀ)]`` (6,) in world axes (m, rad).

    Both are poses already (``T_target`` checked by :func:`as_pose`); the log map
    is applied without re-checking its argument at every step.
    """
    return np.concatenate(
        [T_target[:3, 3] - T[:3, 3], log_map(T_target[:3, :3] @ T[:3, :3].T)]
    )


def as_pose(T: object, name: str = "T_target") -> Array:
    """A homogeneous transform (4, 4): a proper rotation block (within ``ROTATION_TOL``,
    then projected exactly onto SO(3), as the base quaternion is renormalised) and
    the last row (0, 0, 0, 1) within ``ROTATION_TOL``; StateError otherwise."""
    T_d = real_array(T, name)
    if T_d.shape != (4, 4):
        raise StateError(f"{name} must be a 4x4 transform, got shape {T_d.shape}")
    if np.max(np.abs(T_d[3] - (0.0, 0.0, 0.0, 1.0))) > ROTATION_TOL:
        raise StateError(f"{name} has last row {T_d[3].tolist()}; expected [0, 0, 0, 1]")
    R = as_rotation(T_d[:3, :3], f"the rotation block of {name}")
    out = np.eye(4)
    out[:3, 3] = T_d[:3, 3]
    out[:3, :3] = R
    if rotation_error(R)[0] > _ROUND_OFF:  # nearest rotation (polar factor; det +1 checked)
        U, _, Vt = np.linalg.svd(R)
        out[:3, :3] = U @ Vt
    return out


def _parameter(value: object, name: str, *, positive: bool) -> float:
    x = real_scalar(value, name)
    if x < 0 or (positive and x == 0):
        raise StateError(f"{name} = {x!r}; expected a number {'>' if positive else '>='} 0")
    return x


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
    if robot.has_ball:  # quaternion steps for the balls (the base as above)
        joints = integrate(robot, q, np.concatenate([np.zeros(robot.base_nv), dv[robot.base_nv :]]))
        out[robot.base_nq :] = joints[robot.base_nq :]
    else:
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

    Raises:
        StateError: a bad q0 or parameter, or a ``T_target`` that is not a pose
            (see :func:`as_pose`: a reflection, 0 or 2 I as rotation block, a last
            row other than (0, 0, 0, 1)).
        UnknownNameError: ``link`` is not a link of the robot.
    """
    qb, single = configuration(robot, q0, "q0")
    if not single:
        raise StateError("solve_ik takes one start configuration (nq,), not a batch")
    T_d = as_pose(T_target)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int | np.integer) or max_steps < 0:
        raise StateError(f"max_steps = {max_steps!r}; expected an integer >= 0")
    tol_pos = _parameter(tol_pos, "tol_pos", positive=False)
    tol_rot = _parameter(tol_rot, "tol_rot", positive=False)
    step_limit = _parameter(step_limit, "step_limit", positive=True)
    damping = _parameter(damping, "damping", positive=False)
    singular_threshold = _parameter(singular_threshold, "singular_threshold", positive=True)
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
    finite_result(np.concatenate([q, [e_pos, e_rot]]), "solve_ik", robot, q0=qb[0], T_target=T_d)
    return IKResult(q, converged, steps, e_pos, e_rot)
