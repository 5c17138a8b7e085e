"""``threads=`` of the batched dynamics functions (issue 15): the batch is split over
threads (:mod:`mtr_dyn.compiled.threads`), and every state is computed on its own, so
two threads give the bits of one, on the compiled path and on the numpy path."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.ball_robots import ball_tree

import mtr_dyn
from mtr_dyn.compiled import threads as batch_threads
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import rnea_path

#: Big enough to be split in two (the split keeps at least this many states per thread),
#: and not a multiple of the compiled D loop's block of states.
B = 2 * batch_threads.MIN_STATES_PER_THREAD + 7

FUNCTIONS = {
    "mass_matrix": lambda r, q, v, a, **k: mtr_dyn.mass_matrix(r, q, **k),
    "gravity_vector": lambda r, q, v, a, **k: mtr_dyn.gravity_vector(r, q, **k),
    "coriolis_forces": lambda r, q, v, a, **k: mtr_dyn.coriolis_forces(r, q, v, **k),
    "bias_forces": lambda r, q, v, a, **k: mtr_dyn.bias_forces(r, q, v, **k),
    "inverse_dynamics": lambda r, q, v, a, **k: mtr_dyn.inverse_dynamics(r, q, v, a, **k),
    "forward_dynamics": lambda r, q, v, a, **k: mtr_dyn.forward_dynamics(r, q, v, a, **k),
    "kinetic_energy": lambda r, q, v, a, **k: mtr_dyn.kinetic_energy(r, q, v, **k),
}

ROBOTS = {
    # 1-dof joints and a floating base: the compiled kernels (when numba imports).
    "tree": ("revolute", "prismatic", "revolute", "revolute"),
    # A ball joint: always the numpy path.
    "ball": ("ball", "revolute", "prismatic"),
}


@pytest.mark.parametrize("path", ["default", "numpy"])
@pytest.mark.parametrize("kinds", ROBOTS.values(), ids=ROBOTS.keys())
@pytest.mark.parametrize("name", FUNCTIONS)
def test_two_threads_give_the_bits_of_one(
    name: str, kinds: tuple, path: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    if path == "numpy":
        monkeypatch.setenv("MTR_DYN_NO_NUMBA", "1")
    robot = ball_tree(3, kinds=kinds, floating_base=True)
    rng = np.random.default_rng(0)
    q = mtr_dyn.random_configuration(robot, rng, size=B)
    v, a = rng.normal(size=(2, B, robot.nv))
    splits = []

    def spy(fn, n, threads=None):  # noqa: ANN001, ANN202
        splits.append((n, threads))
        return batch_threads.run_over_states(fn, n, threads)

    # forward_dynamics splits in rnea_path on the kernel path, in dynamics otherwise.
    for module in (dyn, rnea_path):
        monkeypatch.setattr(module, "run_over_states", spy)
    f = FUNCTIONS[name]
    one = f(robot, q, v, a, threads=1)
    two = f(robot, q, v, a, threads=2)
    assert (B, 2) in splits  # the batch was handed to the split, on two threads
    assert np.array_equal(one, two)
    assert np.array_equal(one, f(robot, q, v, a))  # the default: one thread


def test_threads_must_be_a_count() -> None:
    robot = ball_tree(3, kinds=ROBOTS["tree"])
    q = mtr_dyn.random_configuration(robot, np.random.default_rng(0), size=3)
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="threads"):
            mtr_dyn.mass_matrix(robot, q, threads=bad)
