"""Live: D, g, C q̇ + g and τ of batches, numpy groups or kernels; ``literal=True``: reference.

The dispatch between the numpy path (:mod:`mtr_dyn.dynamics.fast.numpy_groups`, whose
docstring derives the groups and the bias without the (n, n, n) tensor) and the compiled
kernels; the literal D (``literal=True``: the numpy groups or
:mod:`~mtr_dyn.compiled.kernels.literal`) is the reference the composite-bodies D is held
to.

* **D by composite bodies** (what :func:`mass_matrix_chunk` computes by default).
  The lecture's sum over bodies summed over subtrees first
  (:mod:`mtr_dyn.dynamics.composite_inertia` derives it): ``D_ij = M J_v,i(c)ᵀ J_v,j(c) +
  J_ω,iᵀ 𝓘^c J_ω,j`` with M, c and 𝓘^c the mass, world com and rotational inertia
  about it of the subtree beyond the deeper of the two joints, built by one backward
  pass of parallel-axis combinations: O(n²) per state on a chain, against O(n³) for
  the sum term by term. Compiled, it runs over blocks of 32 states with the states
  innermost, so that LLVM vectorises across them (:mod:`mtr_dyn.compiled.kernels.composite`).
  ``literal=True`` gives the literal sum (the numpy groups, or the per-body kernel),
  kept as the reference.

Compiled kernels (optional). When numba imports (extra ``fast``:
``pip install -e '.[fast]'``), the chunk functions hand the whole chunk to the
kernels of :mod:`mtr_dyn.compiled.kernels.composite` for D (composite bodies, a block loop
over 32 states; the literal per-body ``D = Σ_b J_bᵀ M_b J_b`` of
:mod:`mtr_dyn.compiled.kernels.literal` stays as the reference, ``literal=True``) and of
:mod:`mtr_dyn.compiled.kernels.rnea` for ``C q̇``, g and ``D q̈`` (the lecture's Newton-Euler
recursion, O(n) per state, which equals the per-body sum: both are the true inverse
dynamics), as compiled loops over states, one thread. Results agree with the numpy
path to round-off (summation order differs; tests/dynamics/fast/test_dispatch.py).
The numpy path is used when numba is missing, when the environment variable
``MTR_DYN_NO_NUMBA`` is ``1`` (or ``true``, ``yes``; read at each call), or when
a chunk function is called with ``numba=False``; ``numba=True`` insists on the
kernels (ImportError without numba). The first call in a fresh installation
compiles the kernels (≈ 3 s; then cached on disk by numba's ``cache=True``). On
the kernel path the chunk is :data:`KERNEL_CHUNK` (see :func:`chunk_size`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled import numba_switch as _env
from mtr_dyn.compiled.packing import packed
from mtr_dyn.dynamics import composite_inertia
from mtr_dyn.dynamics.fast import numpy_groups, rnea_path
from mtr_dyn.dynamics.fast.numpy_groups import NUMPY_CHUNK
from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]

#: States per chunk of the compiled kernels: their work arrays are per state (a few
#: kB), so a chunk only costs its output and one copy into the caller's array. 16,384
#: keeps a 10,000-state batch in one chunk (no copy) and bounds the extra memory of
#: a talos-sized D (11.5 kB per state) to 190 MB above the output itself.
KERNEL_CHUNK = 1 << 14


def chunk_size(robot: Robot | None = None) -> int:
    """States per call of a chunk function for callers that split a batch.

    :data:`NUMPY_CHUNK` on the numpy path, :data:`KERNEL_CHUNK` when the kernels
    are used (same rule as the chunk functions with ``numba=None``; a ``robot`` with
    ball joints always takes the numpy path); ``dynamics._fast_map`` asks this
    function for its chunk size.
    """
    return KERNEL_CHUNK if _env.kernel_path(robot, None) else NUMPY_CHUNK


# ------------------------------------------------------- compiled kernels --
#: Set to ``1`` to force the numpy path even when numba is installed.
NO_NUMBA_ENV = _env.NO_NUMBA_ENV
numba_available = _env.numba_available


def _c(x: Array) -> Array:
    return np.ascontiguousarray(x, dtype=np.float64)


def _nb_mass_matrix(
    robot: Robot, q: Array, out: Array | None = None, literal: bool = False
) -> Array:
    """D by the compiled loops: composite bodies, or the literal sum over bodies."""
    if not literal:
        return composite_inertia.compiled_batch(robot, q, out)
    from mtr_dyn.compiled.kernels import literal as k

    pk = packed(robot)
    if out is None:
        out = np.zeros((q.shape[0], robot.nv, robot.nv))  # the kernel adds into it
    k.mass_matrix_batch(_c(q), *pk.model_args, pk.armature, out)
    return out


def _nb_bias(robot: Robot, q: Array, v: Array | None, a: Array | None, gravity: bool) -> Array:
    """``C q̇ (+ g) (+ D a)`` by the O(n) Newton-Euler kernel
    (:mod:`mtr_dyn.dynamics.fast.rnea_path`;
    ``compiled.kernels.literal.bias_batch``, the per-body sum, stays as its reference in the tests);
    ``v`` or ``a`` None drops those terms."""
    return rnea_path.bias(robot, q, v, a, gravity=gravity)


def mass_matrix_chunk(
    robot: Robot,
    q: Array,
    *,
    numba: bool | None = None,
    out: Array | None = None,
    literal: bool = False,
) -> Array:
    """``D(q)`` (B, nv, nv) for a validated chunk (armature on the diagonal).

    By composite bodies (:mod:`mtr_dyn.dynamics.composite_inertia`: the lecture's sum over
    bodies summed over subtrees first, O(n²) per state on a chain); ``literal=True``
    gives the reference, the lecture's sum ``Σ_b J_bᵀ M_b J_b`` term by term (O(n³)).
    ``numba``: None picks the kernels when available (see the module docstring),
    False forces numpy, True forces the kernels. ``out``: a zeroed, C-contiguous
    (B, nv, nv) array to write into (saves a copy per chunk of a large batch).
    """
    if _env.kernel_path(robot, numba):
        return _nb_mass_matrix(robot, q, out, literal)
    if not literal:
        return composite_inertia.numpy_chunk(robot, q, out)
    return numpy_groups.mass_matrix_literal(robot, q, out)


def gravity_chunk(robot: Robot, q: Array, *, numba: bool | None = None) -> Array:
    """``g(q) = −Σ m_b J_vbᵀ g`` (B, nv) for a validated chunk (``numba``: as above)."""
    if _env.kernel_path(robot, numba):
        return _nb_bias(robot, q, None, None, True)
    return numpy_groups.gravity(robot, q)


def bias_chunk(
    robot: Robot,
    q: Array,
    v: Array,
    a: Array | None = None,
    *,
    gravity: bool = True,
    numba: bool | None = None,
) -> Array:
    """``C q̇ (+ g) (+ D q̈)`` (B, nv) for a validated chunk (see the module docstring).

    With ``a`` given the result is ``D a + C q̇ + g``: ``J a`` joins ``J̇ q̇`` and the
    armature adds ``armature · a``. ``numba``: as for :func:`mass_matrix_chunk`.
    """
    if _env.kernel_path(robot, numba):
        return _nb_bias(robot, q, v, a, gravity)
    return numpy_groups.bias(robot, q, v, a, gravity=gravity)


__all__ = [
    "KERNEL_CHUNK",
    "NUMPY_CHUNK",
    "bias_chunk",
    "chunk_size",
    "gravity_chunk",
    "mass_matrix_chunk",
]
