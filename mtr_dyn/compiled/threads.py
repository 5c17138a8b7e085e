"""A batch of states split over threads, for the compiled kernels (``nogil``).

Each state of a batch is computed on its own (no sum runs across states), so the
split changes which thread computes a state and never its arithmetic: results are
bit-identical for every ``threads``. The kernels release the GIL, so the threads run
on separate cores; the numpy path holds it for most of its work and gains little.
"""

from __future__ import annotations

import os
from collections.abc import Callable

#: Fewer states than this per thread are run on the calling thread: starting a pool
#: costs ~0.1 ms, the time of ~100 panda states.
MIN_STATES_PER_THREAD = 256


def thread_count(threads: object) -> int:
    """``threads`` as a count: None or 1 is one thread, 0 means every core
    (``os.cpu_count()``); anything else but a positive integer is a ValueError."""
    if threads is None:
        return 1
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 0:
        raise ValueError(
            f"threads must be a non-negative integer (0: all cores), got {threads!r}"
        )
    return threads if threads > 0 else (os.cpu_count() or 1)


def state_slices(B: int, parts: int) -> list[slice]:
    """``parts`` contiguous slices covering ``range(B)``, sizes differing by at most 1."""
    parts = max(1, min(parts, B))
    base, extra = divmod(B, parts)
    out, start = [], 0
    for k in range(parts):
        stop = start + base + (1 if k < extra else 0)
        out.append(slice(start, stop))
        start = stop
    return out


def run_over_states(fn: Callable[[slice], None], B: int, threads: object = None) -> None:
    """Call ``fn(s)`` on slices covering ``range(B)``, on up to ``threads`` threads.

    ``fn`` writes its slice of a preallocated output; an exception in any slice is
    raised here after every thread has stopped.
    """
    n = min(thread_count(threads), max(1, B // MIN_STATES_PER_THREAD))
    if n <= 1:
        fn(slice(0, B))
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=n, thread_name_prefix="mtr_dyn") as pool:
        for f in [pool.submit(fn, s) for s in state_slices(B, n)]:
            f.result()
