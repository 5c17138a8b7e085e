"""MuJoCo's finite-difference derivatives of the dynamics, in our layout and tangent space.

What MuJoCo gives, measured with mujoco 4.0.1 (tests/engines/test_engine_derivatives.py):

* ``mjd_inverseFD`` differentiates ``qfrc_inverse`` by FORWARD differences only, and its
  outputs are TRANSPOSED: ``DfDq[k, i] = ∂f_i/∂x_k``. A call with step ``−h`` gives the
  backward difference, so the mean of the ``+h`` and ``−h`` calls is the centred one
  (``(f(x+h) − f(x−h)) / 2h``, exactly what a centred loop computes).
* ``mjd_transitionFD`` (``flg_centered=1``) gives ``A = ∂x_next/∂x`` (not transposed)
  for ``x = (δqpos, qvel)``. With the Euler integrator ``qvel' = qvel + h qacc``, so
  ``∂qacc/∂qpos = A[vel, pos] / h`` and ``∂qacc/∂qvel = (A[vel, vel] − I) / h``. Both
  calls run with ``h = 1`` (no 1/h amplification of round-off), the Euler integrator
  (``mjd_inverseFD`` refuses RK4), no noslip iterations (refused too) and
  ``mjDSBL_EULERDAMP``; the adapter's models disable the damper, and then (measured) no
  implicit damping enters A either.
* ``∂q̈/∂τ = M⁻¹``: the adapter's models have no actuators (``nu = 0``, actuation
  disabled), so ``B`` is empty; M⁻¹ comes from ``mj_solveM`` (MuJoCo's LDLᵀ, exact).
* Gravity derivatives: ``∂qfrc_inverse/∂q`` at ``qvel = qacc = 0``.

Our coordinates (see :mod:`~mtr_dyn.engines.conventions.derivatives`): ``τ_ours = S τ_mj``,
``qvel = Sᵀ v``, ``qacc = Sᵀ (a − a0(v))``, ``a_ours = S qacc + a0``, with S depending on the
base rotation. MuJoCo's tangent ``δ_mj = Sᵀ δ``. Hence, for τ (and likewise q̈):
``∂τ/∂δ = S J_q Sᵀ + [dS_k τ_mj + S J_v dS_kᵀ v + S J_a dS_kᵀ (a − a0)]_k`` and
``∂τ/∂v = S J_v Sᵀ − S J_a Sᵀ ∂a0/∂v``. Ball joints: identity blocks of S and
``mj_integratePos`` rotates them in the child frame as ours: no extra term.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.conventions import derivatives as cd
from mtr_dyn.engines.derivative_methods import MUJOCO_FD_STEP


@contextmanager
def _fd_options(model: Any) -> Iterator[None]:
    """The options both FD calls need, restored afterwards: the Euler integrator (RK4
    makes ``mjd_inverseFD`` refuse; implicit integrators change what the transition
    means), no noslip iterations (refused too), ``mjDSBL_EULERDAMP`` (no implicit
    damping) and ``h = 1`` (``qvel' = qvel + qacc``: no 1/h amplification)."""
    mujoco = require("mujoco")
    opt = model.opt
    saved = (opt.timestep, opt.integrator, opt.disableflags, opt.noslip_iterations)
    opt.timestep = 1.0
    opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    opt.noslip_iterations = 0
    try:
        yield
    finally:
        opt.timestep, opt.integrator, opt.disableflags, opt.noslip_iterations = saved


def _inverse_fd(robot: Any, step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centred ``(J_q, J_v, J_a)`` of ``qfrc_inverse`` at the state in ``robot.data``,
    MuJoCo coordinates, ``[row i, column k] = ∂f_i/∂x_k``."""
    mujoco = require("mujoco")
    m, d = robot.model, robot.data
    saved = (d.qpos.copy(), d.qvel.copy(), d.qacc.copy())
    sums = [np.zeros((m.nv, m.nv)) for _ in range(3)]
    with _fd_options(m):
        for h in (step, -step):
            d.qpos[:], d.qvel[:], d.qacc[:] = saved
            out = [np.zeros((m.nv, m.nv)) for _ in range(3)]
            mujoco.mjd_inverseFD(m, d, h, 0, *out, None, None, None, None)
            for s, o in zip(sums, out, strict=True):
                s += o
    d.qpos[:], d.qvel[:], d.qacc[:] = saved
    return tuple(0.5 * s.T for s in sums)


def _mass_inverse(robot: Any) -> np.ndarray:
    """``M_mj⁻¹`` from MuJoCo's factorisation at the state in ``robot.data``."""
    mujoco = require("mujoco")
    nv = robot.model.nv
    out = np.zeros((nv, nv))
    mujoco.mj_solveM(robot.model, robot.data, out, np.eye(nv))
    return 0.5 * (out + out.T)  # M⁻¹ is symmetric; the solve rounds each column apart


def _transition_fd(robot: Any, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Centred ``(∂qacc/∂qpos, ∂qacc/∂qvel)`` from ``mjd_transitionFD`` (Euler, h = 1)."""
    mujoco = require("mujoco")
    m, d = robot.model, robot.data
    nv = m.nv
    A = np.zeros((2 * nv + m.na, 2 * nv + m.na))
    with _fd_options(m):
        mujoco.mjd_transitionFD(m, d, step, 1, A, None, None, None)
    return A[nv:2 * nv, 0:nv], A[nv:2 * nv, nv:2 * nv] - np.eye(nv)


def _ours_from_mj(S, dS, J_q, J_x: list[tuple[np.ndarray, np.ndarray]], f_mj):
    """``∂f_ours/∂δ``: ``S J_q Sᵀ + [dS_k f_mj + Σ S J_x dS_kᵀ x]_k`` (module doc), each
    MuJoCo input ``Sᵀ x`` given by its Jacobian ``J_x`` and ``x`` in our coordinates."""
    out = S @ J_q @ S.T + cd.map_through_tangents(dS, f_mj)
    for J, x in J_x:
        out += S @ J @ cd.input_map_tangents(dS, x)
    return out


def gravity_derivatives(robot: Any, q) -> np.ndarray:
    """``∂g/∂q`` (tangent space, ours), nv x nv, by centred ``mjd_inverseFD``."""
    S, _ = robot._forward(q)
    robot.data.qacc[:] = 0.0
    J_q, _, _ = _inverse_fd(robot, MUJOCO_FD_STEP)
    mujoco = require("mujoco")
    mujoco.mj_inverse(robot.model, robot.data)
    g_mj = np.array(robot.data.qfrc_inverse)
    return _ours_from_mj(S, cd.mj_velocity_map_tangents(q, robot.layout), J_q, [], g_mj)


def inverse_dynamics_derivatives(robot: Any, q, v, a) -> tuple[np.ndarray, np.ndarray]:
    """``(∂τ/∂q, ∂τ/∂v)`` (ours), by centred ``mjd_inverseFD`` and the chain rule."""
    mujoco = require("mujoco")
    S, a0 = robot._forward(q, v)
    robot.data.qacc[:] = cv.mj_qacc_from_ours(a, S, a0)
    J_q, J_v, J_a = _inverse_fd(robot, MUJOCO_FD_STEP)
    mujoco.mj_inverse(robot.model, robot.data)
    tau_mj = np.array(robot.data.qfrc_inverse)
    dS = cd.mj_velocity_map_tangents(q, robot.layout)
    dtau_dq = _ours_from_mj(S, dS, J_q, [(J_v, v), (J_a, np.asarray(a) - a0)], tau_mj)
    A0 = cd.velocity_product_jacobian(v, robot.floating_base)
    dtau_dv = S @ J_v @ S.T - S @ J_a @ S.T @ A0
    return dtau_dq, dtau_dv


def forward_dynamics_derivatives(robot: Any, q, v, tau) -> tuple[np.ndarray, ...]:
    """``(∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ)`` (ours), by centred ``mjd_transitionFD``, M⁻¹ by
    ``mj_solveM``, and the chain rule."""
    S = cv.mj_velocity_map(q, robot.layout)
    tau_mj = cv.mj_force_from_ours(tau, S)
    S, _ = robot._forward(q, v, qfrc_applied=tau_mj)
    qacc = np.array(robot.data.qacc)
    Minv = _mass_inverse(robot)
    A_q, A_v = _transition_fd(robot, MUJOCO_FD_STEP)
    dS = cd.mj_velocity_map_tangents(q, robot.layout)
    dqdd_dq = _ours_from_mj(S, dS, A_q, [(A_v, v), (Minv, tau)], qacc)
    A0 = cd.velocity_product_jacobian(v, robot.floating_base)
    return dqdd_dq, S @ A_v @ S.T + A0, S @ Minv @ S.T
