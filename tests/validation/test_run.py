"""The interrupted pool never leaves its manager thread waiting on a partial message.

Two CI runs hung after SIGINT with the executor's manager thread in ``recv``: a
worker ended while it sent a result, and the rest of the message never came. This
rebuilds that state on purpose (a message header that promises more bytes than
follow) and checks that ``_stop_pool`` ends the thread.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import struct
import time
from concurrent.futures import ProcessPoolExecutor

from mtr_dyn.validation.run import _stop_pool

#: The manager thread ends within milliseconds once it sees EOF; 5 s is slack for a
#: loaded CI machine, far below the 30 s after which the CLI test calls it a hang.
STOP_SECONDS = 5.0


def test_stop_pool_ends_a_manager_thread_stuck_in_a_partial_message() -> None:
    pool = ProcessPoolExecutor(max_workers=1, mp_context=mp.get_context("spawn"))
    fut = pool.submit(time.sleep, 60)
    while not pool._processes:  # the worker starts on the first submit
        time.sleep(0.01)
    manager = pool._executor_manager_thread
    writer = pool._result_queue._writer
    # A 1000-byte message of which 10 bytes arrive: the thread's recv waits for 990.
    os.write(writer.fileno(), struct.pack("!i", 1000) + b"x" * 10)
    time.sleep(0.2)
    start = time.perf_counter()
    _stop_pool(pool)
    took = time.perf_counter() - start
    stuck = manager.is_alive()
    if stuck and not writer.closed:  # free the thread so that pytest can still exit
        writer.close()
    assert not stuck, "the manager thread still waits for the rest of the message"
    assert took < STOP_SECONDS, f"_stop_pool took {took:.1f} s"
    assert fut.done()
