"""One plain state's D (mtr_dyn.compiled.single_state's compiled entry) has the bits of the
same
state inside a batch: both run the one composite-bodies loop of
mtr_dyn.compiled.kernels.composite
(strict IEEE, no fastmath), so a user sees the same numbers whichever way they call."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.strategies import robots, states
from hypothesis import given, settings
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.compiled import numba_switch as _env
from mtr_dyn.compiled import single_state
from mtr_dyn.compiled.kernels import composite as _numba_composite
from mtr_dyn.dynamics.fast import dispatch as fastpath

needs_numba = pytest.mark.skipif(
    not fastpath.numba_available() or _env.numba_switched_off(),
    reason="numba is not installed (extra 'fast') or MTR_DYN_NO_NUMBA switches it off",
)


def _assert_same_bits(robot: mtr_dyn.Robot, qb: np.ndarray) -> None:
    """Each row of ``qb`` alone (the single-state entry) against the batch (blocks of
    ``BLOCK`` lanes and a padded tail) and against a batch of one (the L = 1 loop)."""
    batch = mtr_dyn.mass_matrix(robot, qb)
    for s, q in enumerate(qb):
        D = single_state.mass_matrix(robot, np.ascontiguousarray(q))
        assert D is not None  # a plain state: the entry answers
        np.testing.assert_array_equal(D, batch[s])
        np.testing.assert_array_equal(D, mtr_dyn.mass_matrix(robot, q[None])[0])
        np.testing.assert_array_equal(D, mtr_dyn.mass_matrix(robot, q))  # the public call


@needs_numba
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=20)
@given(data=st.data())
def test_single_state_D_has_the_batch_bits(floating: bool, data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    qs = [data.draw(states(robot), label=f"state {i}")[0] for i in range(3)]
    _assert_same_bits(robot, np.stack(qs))


@needs_numba
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_single_state_D_has_the_batch_bits_on_standard_robots(name: str) -> None:
    pytest.importorskip("example_robot_data")
    from mtr_dyn.io.registry import load

    robot = load(name)
    # More than a block, so some states sit in a full block and some in the padded tail.
    qb = mtr_dyn.random_configuration(
        robot, np.random.default_rng(7), size=_numba_composite.BLOCK + 5
    )
    _assert_same_bits(robot, qb)
