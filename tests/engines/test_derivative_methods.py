"""``mtr_dyn.engines.derivative_methods``: the four method names, and MuJoCo's step and
tolerance checked against the error analysis their comments give, on functions whose
derivatives are known (joint angles enter the dynamics through sin and cos)."""

from __future__ import annotations

import numpy as np

from mtr_dyn.engines import derivative_methods as dm

U = float(np.finfo(float).eps)


def test_the_methods_are_four_distinct_names() -> None:
    assert len(set(dm.METHODS)) == 4
    assert dm.NONE in dm.METHODS and dm.ANALYTICAL in dm.METHODS


def test_the_step_is_near_the_optimum_of_a_centred_difference() -> None:
    """Error h²/6 + u/h is smallest at h = (3u)^(1/3) ≈ 8.7e-6."""
    optimum = (3 * U) ** (1 / 3)
    assert 0.5 * optimum < dm.MUJOCO_FD_STEP < 2 * optimum


def test_centred_differences_of_sin_cos_sums_at_the_step_meet_the_tolerance() -> None:
    """f(q) = Σ a_k sin(q_k + φ_k) + gravity-like offset c (|f| up to 100 |f′|, the
    comment's c0): the relative error of the centred difference is below the bound
    h²/6 + 100 u/h, itself far below MUJOCO_FD_RTOL."""
    h = dm.MUJOCO_FD_STEP
    bound = h * h / 6 + 100 * U / h
    assert bound < 1e-8 < dm.MUJOCO_FD_RTOL
    rng = np.random.default_rng(0)
    for _ in range(50):
        a, phi, q = rng.uniform(0.5, 2.0, 3), rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
        c = rng.uniform(-50.0, 50.0)

        def f(x: np.ndarray) -> float:
            return float(np.sum(a * np.sin(x + phi)) + c)  # noqa: B023

        exact = a * np.cos(q + phi)
        fd = np.array([(f(q + h * e) - f(q - h * e)) / (2 * h) for e in np.eye(3)])
        assert np.linalg.norm(fd - exact) / np.linalg.norm(exact) < 10 * bound
