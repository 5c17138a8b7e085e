"""Time per kernel of the first call in a fresh environment (issue 24: "report the
time per kernel"): numba's own compile events, recorded while ``mtr_dyn.evaluate``
runs once on panda with an empty ``NUMBA_CACHE_DIR``, then with the cache it filled.

numba reports one ``numba:compile`` START and END per dispatcher and signature; a
kernel that calls another compiles its callee inside its own interval. Each kernel's
``inclusive`` seconds are its interval, ``exclusive`` its interval less the intervals
of the compiles nested in it (what that kernel alone costs).

Run: ``python benchmarks/kernel_compile.py`` (prints one line per kernel, slowest first).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterable

#: (timestamp s, is_start, kernel name, compile key): one numba compile event.
Event = tuple[float, bool, str, object]

_RECORD = """
import json, time
from numba.core import event as ev
import numpy as np
import mtr_dyn
robot = mtr_dyn.load("panda")
q = np.zeros((2, robot.nq)); v = np.ones((2, robot.nv))
with ev.install_recorder("numba:compile") as rec:
    t0 = time.perf_counter()
    mtr_dyn.evaluate(robot, q, v, v, v)
    total = time.perf_counter() - t0
events = []
for ts, e in rec.buffer:
    f = e.data["dispatcher"].py_func
    name = f.__module__.rsplit(".", 1)[-1] + "." + f.__name__
    events.append([ts, e.is_start, name, f"{id(e.data['dispatcher'])}:{e.data.get('args')}"])
print(json.dumps({"total_s": total, "events": events}))
"""


def kernel_times(events: Iterable[Event]) -> dict[str, tuple[float, float]]:
    """Kernel name -> (inclusive s, exclusive s), summed over its signatures, from a
    well-nested START/END event list in time order."""
    stack: list[list] = []  # [name, key, start, nested seconds]
    out: dict[str, list[float]] = {}
    for ts, is_start, name, key in events:
        if is_start:
            stack.append([name, key, ts, 0.0])
            continue
        top = stack.pop()
        if (top[0], top[1]) != (name, key):
            raise ValueError(f"compile events not nested: {name} ends inside {top[0]}")
        span = ts - top[2]
        acc = out.setdefault(name, [0.0, 0.0])
        acc[0] += span
        acc[1] += span - top[3]
        if stack:
            stack[-1][3] += span
    if stack:
        raise ValueError(f"compile of {stack[-1][0]} never ended")
    return {k: (v[0], v[1]) for k, v in out.items()}


def first_call(cache: str) -> dict:
    """One fresh interpreter's first ``evaluate`` on panda with ``NUMBA_CACHE_DIR=cache``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    env.pop("MTR_DYN_NO_NUMBA", None)
    res = subprocess.run([sys.executable, "-c", _RECORD], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main() -> None:
    with tempfile.TemporaryDirectory() as cache:
        for label in ("cold", "warm"):
            run = first_call(cache)
            times = kernel_times(tuple(e) for e in run["events"])
            print(f"first evaluate on panda, {label} numba cache: {run['total_s']:.2f} s, "
                  f"{len(times)} kernels compiled (one read from the cache is no compile)")
            for name, (inc, exc) in sorted(times.items(), key=lambda kv: -kv[1][1]):
                print(f"  {exc:6.2f} s alone, {inc:6.2f} s with its callees  {name}")


if __name__ == "__main__":
    main()
