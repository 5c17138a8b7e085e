"""validation/compare.py: the relative, norm-wise comparison and its laws, on hand-made
arrays (the tolerance the check names, the floor, per-sample tolerances)."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.validation.compare import REL_FLOOR_FRACTION, compare, pair_tolerance
from mtr_dyn.validation.results import TOLERANCES


def test_relative_error_is_the_difference_over_the_larger_norm() -> None:
    x = np.array([[3.0, 4.0], [1.0, 0.0]])  # norms 5 and 1
    y = np.array([[3.0, 4.0 + 1e-12], [1.0 + 2e-12, 0.0]])
    c = compare("gravity", "a~b", x, y)
    assert c.quantity == "gravity" and c.pair == "a~b"
    assert c.rel_per_sample[0] == pytest.approx(1e-12 / 5, rel=1e-3)
    # Sample 1's norm (1) is above the floor 1e-3 * 5: its own scale.
    assert c.rel_per_sample[1] == pytest.approx(2e-12 / (1 + 2e-12), rel=1e-3)
    assert c.max_rel == max(c.rel_per_sample) and c.worst_sample == 1
    assert c.max_abs == pytest.approx(2e-12, rel=1e-3)
    assert c.passed and c.tolerance == TOLERANCES["gravity"]


def test_symmetric_and_invariant_under_a_common_scale() -> None:
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(4, 3, 3)), rng.normal(size=(4, 3, 3))
    a, b = compare("mass_matrix", "p", x, y), compare("mass_matrix", "p", y, x)
    np.testing.assert_allclose(a.rel_per_sample, b.rel_per_sample)
    s = compare("mass_matrix", "p", 1e6 * x, 1e6 * y)
    np.testing.assert_allclose(s.rel_per_sample, a.rel_per_sample, rtol=1e-12)


def test_a_sample_near_zero_is_judged_against_the_floor() -> None:
    # Sample 0 is zero by symmetry but carries round-off 1e-15; sample 1 has scale 1.
    x = np.array([[0.0], [1.0]])
    y = np.array([[1e-15], [1.0]])
    c = compare("gravity", "p", x, y)
    assert c.rel_per_sample[0] == pytest.approx(1e-15 / REL_FLOOR_FRACTION)
    assert c.passed
    # The robot's own scale floor makes it smaller still.
    c2 = compare("gravity", "p", x[:1], y[:1], scale_floor=10.0)
    assert c2.rel_per_sample[0] == pytest.approx(1e-16)


def test_a_difference_above_the_tolerance_fails_at_its_sample() -> None:
    x = np.ones((3, 2))
    y = x.copy()
    y[2, 0] += 1e-6
    c = compare("gravity", "p", x, y)
    assert not c.passed and c.worst_sample == 2
    # A per-sample tolerance wide enough passes it; the reported tolerance is the widest.
    c2 = compare("gravity", "p", x, y, tol=np.array([1e-10, 1e-10, 1e-5]))
    assert c2.passed and c2.tolerance == 1e-5


def test_pair_tolerance_is_the_default_unless_a_solve_or_fd_widens_it() -> None:
    assert pair_tolerance("mass_matrix", False, np.array([1e-3]), 1) is None
    wide = np.array([1e-8, 1e-7])
    np.testing.assert_array_equal(pair_tolerance("forward_dynamics", False, wide, 2), wide)
