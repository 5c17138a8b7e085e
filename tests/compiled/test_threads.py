"""The batch split over threads: cover every state once, and refuse bad counts."""

import threading

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.compiled.threads import (
    MIN_STATES_PER_THREAD,
    run_over_states,
    state_slices,
    thread_count,
)


@given(st.integers(0, 5000), st.integers(1, 16))
def test_slices_cover_every_state_once(B, parts):
    slices = state_slices(B, parts)
    covered = np.concatenate([np.arange(B)[s] for s in slices]) if slices else np.array([])
    assert covered.tolist() == list(range(B))
    sizes = [s.stop - s.start for s in slices]
    assert max(sizes) - min(sizes) <= 1


def test_threads_are_used_and_each_slice_written_once():
    B = 4 * MIN_STATES_PER_THREAD
    out = np.zeros(B)
    names = set()
    # All four slices must be in flight at once, or the barrier times out.
    barrier = threading.Barrier(4, timeout=10)

    def fn(s):
        names.add(threading.current_thread().name)
        barrier.wait()
        out[s] += 1.0

    run_over_states(fn, B, threads=4)
    assert np.all(out == 1.0)
    assert len(names) == 4 and all(n.startswith("mtr_dyn") for n in names)


def test_small_batches_stay_on_the_calling_thread():
    seen = []
    run_over_states(lambda s: seen.append((threading.current_thread(), s)), 10, threads=8)
    assert seen == [(threading.current_thread(), slice(0, 10))]


def test_an_error_in_a_thread_is_raised():
    def fn(s):
        if s.start > 0:
            raise RuntimeError("slice failed")

    with pytest.raises(RuntimeError, match="slice failed"):
        run_over_states(fn, 4 * MIN_STATES_PER_THREAD, threads=2)


@pytest.mark.parametrize("bad", [-1, 1.5, "2", True])
def test_bad_thread_counts_are_refused(bad):
    with pytest.raises(ValueError, match="threads must be"):
        thread_count(bad)


def test_zero_means_every_core():
    assert thread_count(0) >= 1 and thread_count(None) == 1 and thread_count(3) == 3
