"""Random O(1) matrices of any rank with bounded conditioning, for the tests of the
pseudo-inverses and the singularity measures."""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from helpers.strategies import bounded

#: The largest condition number (on the nonzero part) of a drawn matrix.
COND_MAX = 1e3


def condition(A: np.ndarray) -> float:
    """σ_max / σ_min over the singular values above 1e-9 σ_max (1 for a zero matrix)."""
    s = np.linalg.svd(A, compute_uv=False)
    nz = s[s > 1e-9 * max(s[0], 1e-300)] if s.size else s
    return float(nz[0] / nz[-1]) if nz.size else 1.0


@st.composite
def matrices(draw, full_rank=False):  # noqa: ANN001, ANN201
    """(m, n) with m, n in 1..7, rank r <= min(m, n) (a product X Y), entries in ±1."""
    m, n = draw(st.integers(1, 7)), draw(st.integers(1, 7))
    r = min(m, n) if full_rank else draw(st.integers(0, min(m, n)))
    X = np.array(draw(st.lists(bounded(-1, 1), min_size=m * r, max_size=m * r))).reshape(m, r)
    Y = np.array(draw(st.lists(bounded(-1, 1), min_size=r * n, max_size=r * n))).reshape(r, n)
    A = X @ Y if r else np.zeros((m, n))
    s = np.linalg.svd(A, compute_uv=False)
    nz = s[s > 1e-9 * max(s[0], 1e-300)]
    # O(1) scale (σ_max >= 0.1) and bounded conditioning on the nonzero part.
    assume(nz.size == r and (r == 0 or (nz[0] >= 0.1 and nz[0] / nz[-1] < COND_MAX)))
    return A
