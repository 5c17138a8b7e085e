"""Live: the compiled Newton-Euler path: ``C q̇ + g``, τ and q̈ of validated batches.

* ``τ = D q̈ + C q̇ + g`` (and its parts) by the lecture's recursive Newton-Euler,
  O(n) per state (:mod:`mtr_dyn.compiled.kernels.rnea`);
  :func:`mtr_dyn.dynamics.fast.dispatch.bias_chunk`
  and :func:`mtr_dyn.dynamics.newton_euler.newton_euler` call :func:`bias`.
* ``q̈ = D⁻¹ (τ − C q̇ − g)``: per chunk of states, D from the mass-matrix kernel
  that :func:`mtr_dyn.dynamics.fast.dispatch.mass_matrix_chunk` dispatches to, the bias by
  Newton-Euler, then Featherstone's tree Cholesky ``D = Lᵀ L`` with its two
  triangular solves (``Σ depth² / 2`` per state instead of ``n³/6``, no general
  solve; :func:`mtr_dyn.compiled.kernels.rnea.tree_ltl`).

Only for robots the kernels handle (1-dof joints, optional floating base) and only
when numba imports; the callers fall back to the numpy formulas otherwise. Each
state is computed on its own, so a split of the batch over threads
(:mod:`mtr_dyn.compiled.threads`) gives bit-identical results.
"""

from __future__ import annotations

from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.numba_switch import kernel_path
from mtr_dyn.compiled.packing import packed
from mtr_dyn.compiled.threads import run_over_states
from mtr_dyn.dynamics import composite_inertia
from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]

#: Bytes of D held per chunk of :func:`forward_dynamics` (D is computed, factored and
#: dropped chunk by chunk): small enough to stay in the L2 cache, large enough that
#: the two kernel calls per chunk cost little (≈ 10 µs against ≥ 64 states).
FD_CHUNK_BYTES = 512 * 1024
FD_CHUNK_MIN = 64

_KERNELS: list[ModuleType] = []


def _kernels() -> ModuleType:
    """:mod:`mtr_dyn.compiled.kernels.rnea`, imported on first use (it needs numba)."""
    if not _KERNELS:
        from mtr_dyn.compiled.kernels import rnea as _numba_rnea

        _KERNELS.append(_numba_rnea)
    return _KERNELS[0]


def _c(x: Array) -> Array:
    return np.ascontiguousarray(x, dtype=np.float64)


def bias(
    robot: Robot,
    q: Array,
    v: Array | None,
    a: Array | None,
    *,
    gravity: bool = True,
    threads: int | None = None,
) -> Array:
    """``C q̇ (+ g) (+ D a)`` (B, nv) [N, N m] by Newton-Euler; ``v`` or ``a`` None drops
    those terms (``v`` and ``a`` None: g). Validated batches (B, nq), (B, nv)."""
    k = _kernels()
    pk = packed(robot)
    B = q.shape[0]
    out = np.empty((B, robot.nv))
    zero = _zero_row(robot.nv)  # never indexed past row 0 when its flag is off
    q, vv, aa = _c(q), zero if v is None else _c(v), zero if a is None else _c(a)
    g = pk.gravity if gravity else _NO_GRAVITY
    uv, ua = v is not None, a is not None
    if threads is None or threads == 1:  # the one-state path: no closure, no pool
        k.rnea_batch(q, vv, aa, uv, ua, g, pk.fb, pk.ib, out)
        return out

    def run(s: slice) -> None:
        vs = vv[s] if uv else vv
        as_ = aa[s] if ua else aa
        k.rnea_batch(q[s], vs, as_, uv, ua, g, pk.fb, pk.ib, out[s])

    run_over_states(run, B, threads)
    return out


# Shared zeros the kernels only read. Not flagged read-only: numba types a read-only
# array differently and would compile (and cache) a second specialisation.
_NO_GRAVITY = np.zeros(3)
_ZEROS: dict[int, Array] = {}


def _zero_row(nv: int) -> Array:
    """A (1, nv) row of zeros, shared (the kernels only read it)."""
    z = _ZEROS.get(nv)
    if z is None:
        z = _ZEROS.setdefault(nv, np.zeros((1, nv)))
    return z


def forward_dynamics(
    robot: Robot, q: Array, v: Array, tau: Array, *, threads: int | None = None
) -> tuple[Array, bool]:
    """``(q̈, ok)``: ``q̈ = D⁻¹ (τ − C q̇ − g)`` (B, nv) [rad/s², m/s²] for validated
    batches; ``ok`` False when some D is not positive definite or a value is not
    finite (the caller then reruns its reference path for the error it names).

    Per chunk of states (D stays in cache): D by the composite-bodies kernel
    (:func:`mtr_dyn.dynamics.composite_inertia.compiled_batch`), ``τ − C q̇ − g`` by the
    Newton-Euler kernel, then the tree Cholesky solve in place.
    Two compiled calls rather than one fused loop: the fused loop compiled the
    Newton-Euler recursion a second time (6.4 s more on a cold cache, loaded 2-core
    machine) and gave the same bits at the same speed (panda 8.25 against 8.17 µs,
    talos 26.8 against 25.8 µs per state, interleaved)."""
    k = _kernels()
    pk = packed(robot)
    B, nv = q.shape[0], robot.nv
    q, v, tau = _c(q), _c(v), _c(tau)
    g, fb, ib, ncs, colsup = pk.gravity, pk.fb, pk.ib, pk.ncs, pk.colsup
    zero = _zero_row(nv)
    out = np.empty((B, nv))
    step = max(FD_CHUNK_MIN, FD_CHUNK_BYTES // (8 * nv * nv))
    bad = []

    def run(s: slice) -> None:
        D = np.empty((min(step, s.stop - s.start), nv, nv))
        ok = np.empty(D.shape[0], dtype=np.int64)
        for i in range(s.start, s.stop, step):
            e = min(i + step, s.stop)
            Dc, okc, x = D[: e - i], ok[: e - i], out[i:e]
            Dc.fill(0.0)  # compiled_batch's out= contract: zeroed
            composite_inertia.compiled_batch(robot, q[i:e], Dc)
            k.rnea_batch(q[i:e], v[i:e], zero, True, False, g, fb, ib, x)
            np.subtract(tau[i:e], x, out=x)
            k.tree_cholesky_solve_batch(Dc, x, ncs, colsup, okc)
            if not okc.all():
                bad.append(i)

    run_over_states(run, B, threads)
    return out, not bad and bool(np.isfinite(out).all())


def tree_cholesky_solve(robot: Robot, D: Array, X: Array) -> tuple[Array, bool]:
    """``(D⁻¹ X, ok)`` for D (B, nv, nv) of ``robot``'s tree sparsity, X (B, nv), by the
    tree Cholesky (D is only read); ``ok`` False if some D is not positive definite."""
    pk = packed(robot)
    ncs, colsup = pk.ncs, pk.colsup
    Xw = np.array(X, dtype=np.float64, order="C", copy=True)
    ok = np.empty(D.shape[0], dtype=np.int64)
    _kernels().tree_cholesky_solve_batch(_c(D), Xw, ncs, colsup, ok)
    return Xw, bool(ok.all())


def forward_dynamics_or_none(
    robot: Robot, q: Array, v: Array, tau: Array, *, threads: int | None = None
) -> Array | None:
    """:func:`forward_dynamics` when the kernels handle ``robot`` and it succeeded, else
    None (numpy path, or a D that is not positive definite or a non-finite value: the
    caller's reference path then raises the error that names the cause)."""
    if q.shape[0] == 0 or robot.nv == 0 or not kernel_path(robot, None):
        return None
    qdd, ok = forward_dynamics(robot, q, v, tau, threads=threads)
    return qdd if ok else None
