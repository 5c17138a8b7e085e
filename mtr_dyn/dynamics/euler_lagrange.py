"""Live: Euler-Lagrange dynamics, the lecture's way: D(q), Christoffel symbols, C(q, q̇), g(q).

``D(q) q̈ + C(q, q̇) q̇ + g(q) = τ`` (lecture "Euler-Lagrange Equation of a Robot").

* ``D(q) = Σ_i m_i J_vciᵀ J_vci + J_ωiᵀ R_i I_i R_iᵀ J_ωi`` plus the joint armature on
  the diagonal (rotor inertia reflected through the gear, kg m² or kg).
* ``P(q) = −Σ_i m_i gᵀ r_ci`` with ``g`` the gravity *vector* of the model (world
  frame, default (0, 0, −9.81) m/s²). The lecture writes ``P = Σ gᵀ r_ci m_i`` with
  ``g`` pointing *up*; both give P = m·9.81·height. ``g(q) = ∂P/∂q = −Σ m_i J_vciᵀ g``.
* Christoffel symbols ``c_ijk = ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j − ∂d_ij/∂q_k)`` and
  ``C_kj = Σ_i c_ijk q̇_i`` (Spong, Hutchinson & Vidyasagar; ERRATA 1: the notes
  print the first term as ∂d_kj/∂q_j, which breaks the skew symmetry of Ḋ − 2C).
  ∂D/∂q_k is exact, from the derivatives of the Jacobian columns (no finite
  differences anywhere):

  - joint k revolute and an ancestor of (or equal to) column i's joint:
    the whole column turns with z_k: ``∂J_i/∂q_k = z_k × J_i`` (both halves);
  - column i's joint a strict ancestor of k: only the point moves:
    ``∂J_vi/∂q_k = z_i × J_vk`` (revolute i), 0 (prismatic i);
  - prismatic k before i: nothing turns, 0;
  - ``∂(R I Rᵀ)/∂q_k = [z_k]× 𝓘 − 𝓘 [z_k]×`` for revolute k in the body's support.

Floating base (Boltzmann-Hamel). The base velocity ``(Rᵀ ṗ, ω_b)`` is a
quasi-velocity: the directions ``X_a`` it measures (left-invariant fields of
SE(3)) do not commute, ``[X_ξ, X_η] = X_[ξ,η]`` with the se(3) bracket
``[(v1, ω1), (v2, ω2)] = (ω1 × v2 − ω2 × v1, ω1 × ω2)``. D does not depend on the
base pose in these coordinates (a rigid motion of the whole robot leaves the
kinetic energy unchanged), so every ∂D along a base direction is 0. Hamel's
equations ``d/dt ∂T/∂v − ad*_v (∂T/∂v) − X(L) = τ`` add, for the base rows, the
term ``−ad*_{v_b} p_b`` with ``p_b = (D v)_base = (p_lin, p_ang)`` and
``ad*_{(v, ω)} (p_lin, p_ang) = (p_lin × ω, p_lin × v + p_ang × ω)``. As a matrix
this is ``H(p_b) v_b`` with ``H(p) = [[0, [p_lin]×], [[p_lin]×, [p_ang]×]]``, which is
skew-symmetric, so ``C = C_Christoffel − H(p_b)`` keeps ``Ḋ − 2C`` skew and
``C q̇`` is the true bias. (Check against Newton-Euler: ``m(v̇ + ω × v) = f`` for a
single body.)

Ball joints (Boltzmann-Hamel at a joint of the tree). A ball joint's q is a unit
quaternion and its v the angular velocity ω of the child relative to the parent, in
the child frame: ``Ṙ_rel = R_rel [ω]×``. Like the base's ω it is a quasi-velocity:
its three directions ``X_a`` (``R_rel → R_rel exp(ε [e_a]×)``, left-invariant fields
of SO(3)) satisfy ``[X_a, X_b] = X_{e_a × e_b}``, the so(3) half of the bracket
above, and commute with every other joint's direction (each joint has its own
coordinates). In the formulas, ``∂/∂q_k`` along a ball dof means the derivative
along ``X_a``, i.e. the tangent-space derivative of the quaternion
``d/dε f(quat ⊗ (e_a ε/2, 1))`` (what :func:`mtr_dyn.model.configuration.integrate` steps
along), not a partial derivative in the quaternion's four components.

* Which terms of ∂D/∂q need it. Along ``X_a`` the subtree of the ball turns about
  ``z_a = R_child e_a`` through ``o_j``, exactly as under a revolute joint with that
  axis, so every rule above holds with k the ball column a, with one exception: the
  ball's own three axes are fixed in the child, so they all turn with each other,
  ``∂z_b/∂X_a = z_a × z_b`` for every pair a, b of the same ball (the ordering rule
  "k ≤ i" would give 0 for b before a). Hence for columns i and k of one ball,
  ``∂J_i/∂q_k = z_k × J_i`` (both halves, the linear one by the Jacobi identity
  ``(z_k × z_i) × d + z_i × (z_k × d) = z_k × (z_i × d)``). D is not invariant
  along ``X_a`` (the rest of the tree stays), unlike along the base directions.
* The Hamel term. Hamel's equations for L = ½ vᵀ D v − P are the Euler-Lagrange
  equations with ∂ read as the ``X`` derivatives (these give the Christoffel part
  C_Christoffel, and ``g = X(P)``) plus ``−ad*_v p`` over the non-commuting
  directions. For a ball's block that is ``−(p_ball × ω) = ω × p_ball`` with
  ``p_ball = (D v)_ball``, the subtree's angular momentum about ``o_j`` in the
  child frame: Euler's ``𝓘 ω̇ + ω × 𝓘 ω``. As a matrix, ``H`` gets the block
  ``[p_ball]×`` (skew) at the ball's rows and columns, so ``C = C_Christoffel − H``
  keeps ``Ḋ − 2C`` skew, with ``Ḋ = Σ_i v_i X_i D`` the rate along the true motion.
* g needs no Hamel term: ``g_k = X_k(P) = −Σ_i m_i gᵀ J_vci,k`` since the com moves
  by ``J_vci`` along ``X_k``; the same holds for the kinetic energy ``½ vᵀ D v``.

Shapes: a single state gives unbatched results; (B, n) inputs give (B, ...).
Units: SI (kg, m, s, rad, N, N m).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled import single_state
from mtr_dyn.compiled.threads import run_over_states, thread_count
from mtr_dyn.dynamics.christoffel_tensor import (  # noqa: F401  (re-exported: the tests' reference D)
    body_columns,
    coriolis_from,
    hamel,
    has_hamel,
    mass_matrix_derivatives_from_columns,
    mass_matrix_from_columns,
)
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.dynamics.fast import rnea_path
from mtr_dyn.dynamics.fast.spd_solve import spd_solve
from mtr_dyn.errors import SingularMassMatrixError
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import (
    check_result_bytes,
    configuration,
    finite_result,
    matching,
    result,
)

Array = NDArray[np.float64]

# Chunk size target for the (B, n, n, n) derivative tensors: keeps peak memory
# bounded whatever B is.
_CHUNK_BYTES = 64 * 1024 * 1024


def chunks(B: int, per_state_bytes: int) -> Iterator[slice]:
    """Slices of at most ~_CHUNK_BYTES of work each; one empty slice when B = 0, so
    that every caller gets an empty result of the right shape from its own code."""
    step = max(1, _CHUNK_BYTES // max(per_state_bytes, 1))
    if B == 0:
        yield slice(0, 0)
    for start in range(0, B, step):
        yield slice(start, min(B, start + step))


def _fast_map(
    robot: Robot, qb: Array, fn: Callable[[slice], Array], width: int, threads: object = None
) -> Array:
    """``fn`` over chunks of :func:`fastpath.chunk_size` states, written into one
    preallocated output (B, width) (peak memory: the output plus one chunk's work
    arrays per thread), the batch split over ``threads`` (:mod:`mtr_dyn.compiled.threads`).
    B = 0 gives (0, width) without calling ``fn`` (the numpy chunks reshape with -1,
    which an empty chunk cannot do)."""
    B, step = qb.shape[0], fastpath.chunk_size(robot)
    if B == 0:
        return np.zeros((0, width))
    if B <= step and thread_count(threads) == 1:
        return fn(slice(0, B))
    out = np.empty((B, width))

    def part(s: slice) -> None:
        for i in range(s.start, s.stop, step):
            stop = min(s.stop, i + step)
            out[i:stop] = fn(slice(i, stop))

    run_over_states(part, B, threads)
    return out


def mass_matrix_batch(robot: Robot, qb: Array, threads: object = None) -> Array:
    B, step = qb.shape[0], fastpath.chunk_size(robot)
    # Chunks write straight into one output: peak memory is D plus one chunk's work.
    out = np.zeros((B, robot.nv, robot.nv))

    def part(s: slice) -> None:
        for i in range(s.start, s.stop, step):
            stop = min(s.stop, i + step)
            fastpath.mass_matrix_chunk(robot, qb[i:stop], out=out[i:stop])

    if thread_count(threads) == 1:
        part(slice(0, B))
    else:
        run_over_states(part, B, threads)
    return out


def _derivatives_batch(robot: Robot, qb: Array) -> Array:
    parts = []
    for s in chunks(qb.shape[0], 8 * 4 * robot.nv**3):
        cols = body_columns(robot, forward_kinematics_batch(robot, qb[s]))
        parts.append(mass_matrix_derivatives_from_columns(robot, cols, qb[s].shape[0]))
    return np.concatenate(parts, axis=0)


def bias_batch(
    robot: Robot,
    qb: Array,
    vb: Array,
    ab: Array | None = None,
    *,
    gravity: bool = True,
    threads: object = None,
) -> Array:
    def chunk(s: slice) -> Array:
        return fastpath.bias_chunk(
            robot, qb[s], vb[s], None if ab is None else ab[s], gravity=gravity
        )

    return _fast_map(robot, qb, chunk, robot.nv, threads)


# ---------------------------------------------------------------- public API --
def mass_matrix(robot: Robot, q: object, *, threads: int | None = None) -> Array:
    """Joint-space inertia ``D(q)`` (nv, nv) [kg m², kg], or (B, nv, nv).

    ``D = Σ m_i J_vciᵀ J_vci + J_ωiᵀ R_i I_i R_iᵀ J_ωi + diag(armature)``, evaluated by
    composite bodies (:mod:`mtr_dyn.dynamics.composite_inertia`): the sum over bodies summed
    over subtrees first, ``D_ij = M J_v,i(c)ᵀ J_v,j(c) + J_ω,iᵀ 𝓘^c J_ω,j`` with
    (M, c, 𝓘^c) the mass, world com and rotational inertia about it of the subtree
    beyond the deeper of the two joints; O(n²) per state on a chain. The literal
    sum term by term stays the reference (``fastpath.mass_matrix_chunk(...,
    literal=True)``).
    ``threads``: split a batch over this many threads (0: every core; None or 1: the
    calling thread); the results are bit-identical for every value.
    """
    if (D := single_state.mass_matrix(robot, q)) is not None:  # one plain state
        return D
    qb, single = configuration(robot, q)
    return result(mass_matrix_batch(robot, qb, threads), single, "mass_matrix", robot, q=qb)


def mass_matrix_derivatives(robot: Robot, q: object) -> Array:
    """``∂D/∂q_k`` stacked as (nv, nv, nv) ``[k, i, j]`` (or batched), exact.

    For a floating base the base entries are derivatives along the base-frame
    directions ``X_a``, which are zero (D is invariant under rigid motions).

    Raises:
        StateError: the result (B nv³ float64) would exceed MAX_RESULT_BYTES.
    """
    qb, single = configuration(robot, q)
    check_result_bytes(robot, qb.shape[0], 3, "mass_matrix_derivatives")
    dD = _derivatives_batch(robot, qb)
    return result(dD, single, "mass_matrix_derivatives", robot, q=qb)


def christoffel(robot: Robot, q: object) -> Array:
    """Christoffel symbols ``c[i, j, k] = ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j − ∂d_ij/∂q_k)``.

    Shape (nv, nv, nv) (or batched). ERRATA 1 fixes the notes' first term. For a
    floating base these are the symbols along the quasi-velocity directions; the
    Boltzmann-Hamel term is not a Christoffel symbol (see :func:`coriolis_matrix`).

    Raises:
        StateError: the result (B nv³ float64) would exceed MAX_RESULT_BYTES.
    """
    qb, single = configuration(robot, q)
    check_result_bytes(robot, qb.shape[0], 3, "christoffel")
    dD = _derivatives_batch(robot, qb)
    # dD[..., i, k, j] = ∂_i d_kj
    t1 = np.swapaxes(dD, -1, -2)  # [i, j, k] <- ∂_i d_kj  (d symmetric: ∂_i d_jk)
    t2 = np.moveaxis(dD, -3, -2)  # [i, j, k] <- ∂_j d_ik
    t3 = np.moveaxis(dD, -3, -1)  # [i, j, k] <- ∂_k d_ij
    return result(0.5 * (t1 + t2 - t3), single, "christoffel", robot, q=qb)


def coriolis_matrix(robot: Robot, q: object, qd: object) -> Array:
    """``C(q, q̇)`` (nv, nv) with ``C_kj = Σ_i c_ijk q̇_i`` (minus the Hamel term ``H``).

    Satisfies ``Ḋ − 2C`` skew-symmetric and gives the true Coriolis/centrifugal
    force ``C q̇`` (N, N m) for fixed and floating bases. With the kernels, each state
    by the compiled ``C = ½ (Ḋ + N − Nᵀ)``, ``N_jk = ∂_k (D q̇)_j``
    (:mod:`mtr_dyn.compiled.kernels.coriolis`); else by the Christoffel tensor
    (:func:`coriolis_matrix_tensor`). The two agree to round-off.
    """
    if (C := single_state.coriolis_matrix(robot, q, qd)) is not None:  # one plain state
        return C
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    C = single_state.coriolis_matrix_batch(robot, qb, vb)  # compiled, per state
    if C is None:
        C = coriolis_matrix_tensor(robot, qb, vb)
    return result(C, single, "coriolis_matrix", robot, q=qb, qd=vb)


def coriolis_matrix_tensor(robot: Robot, qb: Array, vb: Array) -> Array:
    """:func:`coriolis_matrix` of validated batches by the lecture's route, the
    Christoffel symbols of the exact (B, nv, nv, nv) ``∂D/∂q`` contracted with q̇ (the
    reference of the compiled entry; the path of ball joints and of no numba)."""
    parts = []
    for s in chunks(qb.shape[0], 8 * 5 * robot.nv**3):
        cols, B = body_columns(robot, forward_kinematics_batch(robot, qb[s])), len(qb[s])
        C = coriolis_from(mass_matrix_derivatives_from_columns(robot, cols, B), vb[s])
        if has_hamel(robot):
            C -= hamel(robot, mass_matrix_from_columns(robot, cols, B), vb[s])
        parts.append(C)
    return np.concatenate(parts, axis=0)


def mass_matrix_rate(robot: Robot, q: object, qd: object) -> Array:
    """``Ḋ = Σ_k ∂D/∂q_k q̇_k`` (nv, nv), exact (base directions contribute 0)."""
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    Ddot = np.einsum("bkij,bk->bij", _derivatives_batch(robot, qb), vb)
    return result(Ddot, single, "mass_matrix_rate", robot, q=qb, qd=vb)


def gravity_vector(robot: Robot, q: object, *, threads: int | None = None) -> Array:
    """``g(q) = ∂P/∂q = −Σ_i m_i J_vciᵀ g`` (nv,) [N, N m]; base rows in the base frame.
    ``threads``: split a batch over this many threads (0: every core; None or 1: the
    calling thread); the results are bit-identical for every value.
    """
    qb, single = configuration(robot, q)
    g = _fast_map(robot, qb, lambda s: fastpath.gravity_chunk(robot, qb[s]), robot.nv, threads)
    return result(g, single, "gravity_vector", robot, q=qb)


def coriolis_forces(
    robot: Robot, q: object, qd: object, *, threads: int | None = None
) -> Array:
    """``C(q, q̇) q̇`` (nv,) [N, N m]: Coriolis and centrifugal forces only.

    Evaluated without the (nv, nv, nv) tensor as ``Ḋ q̇ − ½ ∂(q̇ᵀ D q̇)/∂q``, the
    Christoffel contraction, by link Jacobians and their rates (see
    :mod:`mtr_dyn.dynamics.fast.dispatch`); equal to ``coriolis_matrix(q, qd) @ qd``.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    c = bias_batch(robot, qb, vb, gravity=False, threads=threads)
    return result(c, single, "coriolis_forces", robot, q=qb, qd=vb)


def bias_forces(robot: Robot, q: object, qd: object, *, threads: int | None = None) -> Array:
    """``C(q, q̇) q̇ + g(q)`` (nv,) [N, N m] (Pinocchio's ``nonLinearEffects``).
    ``threads``: split a batch over this many threads (0: every core; None or 1: the
    calling thread); the results are bit-identical for every value.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    b = bias_batch(robot, qb, vb, threads=threads)
    return result(b, single, "bias_forces", robot, q=qb, qd=vb)


def inverse_dynamics(
    robot: Robot, q: object, qd: object, qdd: object, *, threads: int | None = None
) -> Array:
    """``τ = D q̈ + C q̇ + g`` (nv,) [N, N m], Euler-Lagrange form.

    ``D q̈`` is ``Σ J_bᵀ M_b (J_b q̈)`` (the same link Jacobians as D, without forming D).
    ``threads``: split a batch over this many threads (0: every core; None or 1: the
    calling thread); the results are bit-identical for every value.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    ab = matching(robot, qdd, qb.shape[0], "qdd")
    tau = bias_batch(robot, qb, vb, ab, threads=threads)
    return result(tau, single, "inverse_dynamics", robot, q=qb, qd=vb, qdd=ab)


def singular_mass_matrix(robot: Robot, D: Array) -> SingularMassMatrixError:
    """Why Cholesky failed: the dofs whose diagonal entry of D is 0 (they move no
    mass, no inertia, no armature) and the massless bodies of the robot."""
    bad_rows = [b for b in range(D.shape[0]) if not _positive_definite(D[b])]
    b = bad_rows[0] if bad_rows else 0
    row = f" (state {b} of the batch)" if D.shape[0] > 1 else ""
    empty = [robot.dof_names[i] for i in range(robot.nv) if not D[b, i, i] > 0.0]
    first = 0 if robot.floating_base else 1  # a fixed root does not move
    massless = [
        body.name
        for body in robot.bodies[first:]
        if body.mass == 0.0 and not np.any(body.inertia)
    ]
    why = (
        f"dofs {', '.join(empty)} move no mass, inertia or armature"
        if empty
        else f"D is singular at this configuration (λ_min = {np.linalg.eigvalsh(D[b])[0]:.3g})"
    )
    bodies = f"; massless bodies: {', '.join(massless)}" if massless else ""
    return SingularMassMatrixError(
        f"forward_dynamics of robot {robot.name!r}: D(q) is not positive definite{row}: "
        f"{why}{bodies}. No acceleration solves D q̈ = τ − b; give the bodies mass and "
        "inertia, or armature to the joints"
    )


def _positive_definite(D: Array) -> bool:
    try:
        np.linalg.cholesky(D)
    except np.linalg.LinAlgError:
        return False
    return True


def forward_dynamics(
    robot: Robot, q: object, qd: object, tau: object, *, threads: int | None = None
) -> Array:
    """``q̈ = D⁻¹ (τ − C q̇ − g)`` (nv,) [rad/s², m/s²] by Cholesky of D: on the kernel
    path Featherstone's tree-sparse ``D = LᵀL`` (:mod:`mtr_dyn.dynamics.fast.rnea_path`), else a
    dense batched Cholesky (:mod:`mtr_dyn.dynamics.fast.spd_solve`).

    Raises:
        SingularMassMatrixError: (a StateError and a numpy LinAlgError) when D is not
            positive definite, e.g. a massless moving body; the message names the
            dofs that move nothing and the massless bodies.

    ``threads``: D and ``C q̇ + g`` split over threads as in :func:`mass_matrix`.
    """
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    tb = matching(robot, tau, qb.shape[0], "tau")
    ins = {"q": qb, "qd": vb, "tau": tb}
    # None: the numpy path, or a failure whose cause the reference path below names.
    qdd = rnea_path.forward_dynamics_or_none(robot, qb, vb, tb, threads=threads)
    if qdd is None:
        D = mass_matrix_batch(robot, qb, threads)
        finite_result(D, "forward_dynamics", robot, single, **ins)
        b = finite_result(
            bias_batch(robot, qb, vb, threads=threads), "forward_dynamics", robot, single, **ins
        )
        try:
            qdd = spd_solve(D, (tb - b)[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise singular_mass_matrix(robot, D) from None
    return result(qdd, single, "forward_dynamics", robot, **ins)


def kinetic_energy(robot: Robot, q: object, qd: object, *, threads: int | None = None) -> Array:
    """``K = ½ q̇ᵀ D(q) q̇`` (J), armature (rotor energy) included (``threads``: D split
    over threads as in :func:`mass_matrix`)."""
    qb, single = configuration(robot, q)
    vb = matching(robot, qd, qb.shape[0], "qd")
    D = mass_matrix_batch(robot, qb, threads)
    K = 0.5 * np.einsum("bi,bij,bj->b", vb, D, vb)
    return result(K, single, "kinetic_energy", robot, q=qb, qd=vb)


def potential_energy(robot: Robot, q: object) -> Array:
    """``P = −Σ_i m_i gᵀ r_ci`` (J) over the bodies that move.

    Zero when every moving com is at the world origin. For a fixed base the root
    body's term is a constant and is left out, as Pinocchio does.
    """
    qb, single = configuration(robot, q)
    kin = forward_kinematics_batch(robot, qb)
    masses = np.array([b.mass for b in robot.bodies])
    if not robot.floating_base:
        masses[0] = 0.0
    P = -np.einsum("n,bnc,c->b", masses, kin.com, robot.gravity)
    return result(P, single, "potential_energy", robot, q=qb)
