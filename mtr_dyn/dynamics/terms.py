"""Live: every term of the equations of motion from one evaluation: kinematics once per state.

``D(q) q̈ + C(q, q̇) q̇ + g(q) = τ`` (lecture "Euler-Lagrange Equation of a Robot"):
the single-quantity functions of :mod:`mtr_dyn.dynamics.euler_lagrange` and
:mod:`mtr_dyn.kinematics.jacobian`
each run the forward kinematics again, like Pinocchio's ``computeAllTerms`` done once
per quantity. :func:`evaluate` runs it once per state (per chunk of states on the
numpy path) and derives every term from the same joint axes ``z_k``, origins ``o_k``
and com Jacobian columns:

* ``D = Σ_b m_b J_vbᵀ J_vb + J_ωbᵀ R_b I_b R_bᵀ J_ωb + diag(armature)``;
* ``g = −Σ_b m_b J_vbᵀ g_world``, ``C q̇`` from the exact column rates
  (:mod:`mtr_dyn.dynamics.fast.dispatch`), ``b = C q̇ + g``;
* ``τ = D a + b`` and ``q̈ = D⁻¹ (τ_in − b)`` (Cholesky), when ``a`` and ``τ_in`` are given;
* the Jacobians of every moving link frame and the energies ``K = ½ q̇ᵀ D q̇`` and
  ``P = −Σ_b m_b gᵀ c_b``.

The values equal those of the single-quantity functions to round-off (the sums run
in another order; tests/dynamics/test_terms.py). With numba the terms come from one compiled
kernel (:mod:`mtr_dyn.compiled.kernels.terms`); else (``MTR_DYN_NO_NUMBA=1``, ball joints)
from the numpy path's plan (:mod:`mtr_dyn.dynamics.fast.numpy_plan`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import kernel_path
from mtr_dyn.compiled.packing import packed
from mtr_dyn.compiled.threads import run_over_states
from mtr_dyn.dynamics.fast import numpy_groups
from mtr_dyn.dynamics.fast.numpy_plan import frame, plan
from mtr_dyn.dynamics.fast.spd_solve import spd_solve
from mtr_dyn.kinematics.jacobian import point_jacobian_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import configuration, matching, result

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Terms:
    """The terms of one evaluation, batched (B, ...) or single like the inputs.

    Attributes:
        D: (nv, nv) joint-space inertia [kg m², kg] (:func:`mtr_dyn.mass_matrix`).
        coriolis: (nv,) ``C(q, q̇) q̇`` [N, N m] (:func:`mtr_dyn.coriolis_forces`).
        gravity: (nv,) ``g(q)`` [N, N m] (:func:`mtr_dyn.gravity_vector`).
        bias: (nv,) ``C q̇ + g`` (:func:`mtr_dyn.bias_forces`).
        tau: (nv,) ``τ = D a + C q̇ + g`` (:func:`mtr_dyn.inverse_dynamics`); None
            when no ``a`` was given.
        qdd: (nv,) ``q̈ = D⁻¹ (τ_in − C q̇ − g)`` at the given ``τ_in``
            (:func:`mtr_dyn.forward_dynamics`); None when no ``tau`` was given.
        jacobians: (6 L, nv) the Jacobians of the frames of ``links`` stacked by rows,
            6 rows per link (linear then angular, world axes, at the link origin), as
            :func:`mtr_dyn.link_jacobians` gives them, reshaped.
        kinetic_energy: () ``K = ½ q̇ᵀ D q̇`` [J] (:func:`mtr_dyn.kinetic_energy`).
        potential_energy: () ``P = −Σ m_b gᵀ c_b`` [J] (:func:`mtr_dyn.potential_energy`).
        links: the L link names of ``jacobians``: every moving body's frame
            (:func:`moving_links`).
    """

    D: Array
    coriolis: Array
    gravity: Array
    bias: Array
    tau: Array | None
    qdd: Array | None
    jacobians: Array
    kinetic_energy: Array
    potential_energy: Array
    links: tuple[str, ...]


def moving_links(robot: Robot) -> tuple[str, ...]:
    """The frame of every body that moves: all bodies, but the root of a fixed base."""
    start = 0 if robot.floating_base else 1
    return tuple(body.name for body in robot.bodies[start:])


@dataclass(frozen=True)
class _Outputs:
    """Preallocated (B, ...) outputs; each slice of states writes its own rows."""

    D: Array
    gravity: Array
    coriolis: Array
    tau: Array
    jacobians: Array
    kinetic: Array
    potential: Array


def _rows(o: _Outputs, s: slice) -> _Outputs:
    """Views of the rows ``s`` of every output (``tau`` stays (0, nv) when not asked for)."""
    return _Outputs(
        D=o.D[s],
        gravity=o.gravity[s],
        coriolis=o.coriolis[s],
        tau=o.tau[s] if o.tau.shape[0] else o.tau,
        jacobians=o.jacobians[s],
        kinetic=o.kinetic[s],
        potential=o.potential[s],
    )


def _link_data(robot: Robot, links: tuple[str, ...]) -> tuple[Array, Array]:
    """(L,) body of each link frame and (L, 3) its origin in the body frame (m)."""
    frames = [robot.frame(name) for name in links]
    body = np.array([f.body for f in frames], dtype=np.int64)
    point = np.array([f.placement[:3, 3] for f in frames], dtype=float).reshape(len(frames), 3)
    return body, point


def _kernel_slice(
    robot: Robot, q: Array, v: Array, a: Array | None, links: tuple[Array, Array], o: _Outputs
) -> None:
    from mtr_dyn.compiled.kernels import terms as _numba_terms

    pk = packed(robot)
    c = np.ascontiguousarray
    _numba_terms.terms_batch(
        c(q, dtype=float),
        c(v, dtype=float),
        np.zeros((1, robot.nv)) if a is None else c(a, dtype=float),
        a is not None,
        pk.gravity,
        *pk.model_args,
        pk.col_body,
        pk.armature,
        0 if robot.floating_base else 1,
        links[0],
        links[1],
        o.D,
        o.gravity,
        o.coriolis,
        o.tau,
        o.jacobians,
        o.kinetic,
        o.potential,
    )


def _numpy_slice(
    robot: Robot, q: Array, v: Array, a: Array | None, links: tuple[Array, Array], o: _Outputs
) -> None:
    """The numpy path: per chunk one :func:`numpy_plan.frame` (one forward kinematics),
    then D, g and C q̇ from its columns, the rest from those."""
    pl = plan(robot)
    step = max(1, min(numpy_groups.NUMPY_CHUNK, pl.max_states))
    masses = pl.masses.copy()
    if not robot.floating_base:
        masses[0] = 0.0  # the fixed root's potential energy is a constant, left out
    for i in range(0, q.shape[0], step):
        s = slice(i, i + step)
        fr = frame(robot, pl, q[s])
        kin = fr.kin
        D = numpy_groups.numpy_mass_matrix_of(pl, fr)
        o.D[s] = D
        o.gravity[s] = numpy_groups.numpy_gravity_of(robot, pl, fr)
        o.coriolis[s] = numpy_groups.numpy_bias_of(robot, pl, fr, v[s], None, gravity=False)
        if a is not None:
            o.tau[s] = np.einsum("bij,bj->bi", D, a[s]) + o.coriolis[s] + o.gravity[s]
        o.kinetic[s] = 0.5 * np.einsum("bi,bij,bj->b", v[s], D, v[s])
        o.potential[s] = -np.einsum("n,bnc,c->b", masses, kin.com, robot.gravity)
        for k, (body, point) in enumerate(zip(*links, strict=True)):
            p_world = kin.p[:, body] + kin.R[:, body] @ point
            o.jacobians[s, 6 * k : 6 * k + 6] = point_jacobian_batch(robot, kin, body, p_world)


def evaluate(
    robot: Robot,
    q: object,
    v: object,
    a: object | None = None,
    tau: object | None = None,
    *,
    threads: int | None = None,
) -> Terms:
    """Every term at the states ``(q, v)`` from one forward kinematics per state.

    Args:
        robot: the model.
        q: configuration (nq,) or (B, nq).
        v: velocity (nv,) or (B, nv) [rad/s, m/s] (base: ``(Rᵀ ṗ, ω)``, base frame).
        a: acceleration for ``tau = D a + C q̇ + g``; None leaves ``Terms.tau`` None.
        tau: joint forces for ``qdd = D⁻¹ (tau − C q̇ − g)``, e.g. another source's τ
            (the cross-check's shared τ); None leaves ``Terms.qdd`` None.
        threads: split the batch over this many threads (0: every core; see
            :mod:`mtr_dyn.compiled.threads`); every count gives the same bits.

    Raises:
        SingularMassMatrixError: ``tau`` given and D not positive definite (as
            :func:`mtr_dyn.forward_dynamics`).
    """
    from mtr_dyn.dynamics.euler_lagrange import singular_mass_matrix

    qb, single = configuration(robot, q)
    B, n = qb.shape[0], robot.nv
    vb = matching(robot, v, B, "qd")
    ab = None if a is None else matching(robot, a, B, "qdd")
    tb = None if tau is None else matching(robot, tau, B, "tau")
    names = moving_links(robot)
    links = _link_data(robot, names)
    o = _Outputs(
        D=np.empty((B, n, n)),
        gravity=np.empty((B, n)),
        coriolis=np.empty((B, n)),
        tau=np.empty((B, n) if ab is not None else (0, n)),
        jacobians=np.zeros((B, 6 * len(names), n)),
        kinetic=np.empty(B),
        potential=np.empty(B),
    )
    qdd = None if tb is None else np.empty((B, n))
    fill = _kernel_slice if kernel_path(robot, None) else _numpy_slice

    def work(s: slice) -> None:
        sub = _rows(o, s)
        fill(robot, qb[s], vb[s], None if ab is None else ab[s], links, sub)
        if qdd is not None and tb is not None:
            rhs = (tb[s] - sub.coriolis - sub.gravity)[..., None]
            if np.all(np.isfinite(sub.D)) and np.all(np.isfinite(rhs)):
                qdd[s] = spd_solve(sub.D, rhs)[..., 0]
            else:  # the finiteness checks below name the input that overflowed
                qdd[s] = np.nan

    try:
        run_over_states(work, B, threads)
    except np.linalg.LinAlgError:
        raise singular_mass_matrix(robot, o.D) from None
    inputs: dict[str, Array] = {"q": qb, "qd": vb}
    if ab is not None:
        inputs["qdd"] = ab
    D = result(o.D, single, "evaluate", robot, **inputs)
    g = result(o.gravity, single, "evaluate", robot, **inputs)
    cq = result(o.coriolis, single, "evaluate", robot, **inputs)
    if tb is not None:
        qdd = result(qdd, single, "evaluate", robot, **inputs, tau=tb)  # type: ignore[arg-type]
    return Terms(
        D=D,
        coriolis=cq,
        gravity=g,
        bias=cq + g,
        tau=None if ab is None else result(o.tau, single, "evaluate", robot, **inputs),
        qdd=qdd,
        jacobians=result(o.jacobians, single, "evaluate", robot, q=qb),
        kinetic_energy=result(o.kinetic, single, "evaluate", robot, **inputs),
        potential_energy=result(o.potential, single, "evaluate", robot, q=qb),
        links=names,
    )
