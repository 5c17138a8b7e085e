"""One evaluation against separate calls: ``mtr_dyn.evaluate`` vs the quantities one by one.

Per state at B = 1000 (median over interleaved rounds, one process, so the load of
the machine falls on both sides alike), on panda and talos:

* ``evaluate``: ``mtr_dyn.evaluate(robot, q, v, a, tau)`` (one forward kinematics);
* ``check calls``: what the cross-check computed before it used ``evaluate``:
  ``mass_matrix``, ``gravity_vector``, ``coriolis_forces``, ``forward_dynamics``,
  ``potential_energy``, ``link_jacobians``, with ``b``, ``τ`` and ``K`` from D;
* ``nine calls``: the nine single-quantity functions, each on its own.

Usage::

    .venv/bin/python benchmarks/bench_terms.py [--robots panda,talos] [--batch 1000]
        [--rounds 7] [--threads 1]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable

import numpy as np
from bench_dynamics import random_states

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn


def _check_calls(robot, q, v, a, tau, links) -> None:
    D = dyn.mass_matrix(robot, q)
    g = dyn.gravity_vector(robot, q)
    c = dyn.coriolis_forces(robot, q, v)
    b = c + g
    np.einsum("bij,bj->bi", D, a) + b
    dyn.forward_dynamics(robot, q, v, tau)
    0.5 * np.einsum("bi,bij,bj->b", v, D, v)
    dyn.potential_energy(robot, q)
    mtr_dyn.link_jacobians(robot, q, links)


def _nine_calls(robot, q, v, a, tau, links) -> None:
    dyn.mass_matrix(robot, q)
    dyn.gravity_vector(robot, q)
    dyn.coriolis_forces(robot, q, v)
    dyn.bias_forces(robot, q, v)
    dyn.inverse_dynamics(robot, q, v, a)
    dyn.forward_dynamics(robot, q, v, tau)
    dyn.kinetic_energy(robot, q, v)
    dyn.potential_energy(robot, q)
    mtr_dyn.link_jacobians(robot, q, links)


def interleaved(fns: dict[str, Callable[[], object]], B: int, rounds: int) -> dict[str, float]:
    """Median µs per state of each function, the functions taking turns in each round."""
    for fn in fns.values():
        fn()  # warm-up: compilation, plans, caches
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(t) / B * 1e6 for k, t in times.items()}


def bench(robot, B: int, rounds: int, threads: int, rng) -> dict[str, float]:
    """µs per state of the three ways on B random states of ``robot``."""
    q, v, a = random_states(robot, B, rng)
    tau = dyn.inverse_dynamics(robot, q, v, a)
    links = list(mtr_dyn.dynamics.terms.moving_links(robot))
    return interleaved(
        {
            "evaluate": lambda: mtr_dyn.evaluate(robot, q, v, a, tau, threads=threads),
            "check calls": lambda: _check_calls(robot, q, v, a, tau, links),
            "nine calls": lambda: _nine_calls(robot, q, v, a, tau, links),
        },
        B,
        rounds,
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default="panda,talos")
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    for name in args.robots.split(","):
        t = bench(mtr_dyn.load(name), args.batch, args.rounds, args.threads, rng)
        print(
            f"{name:>6} B={args.batch}: evaluate {t['evaluate']:7.2f} µs/state, "
            f"check calls {t['check calls']:7.2f} ({t['evaluate'] / t['check calls']:.2f}x), "
            f"nine calls {t['nine calls']:7.2f} ({t['evaluate'] / t['nine calls']:.2f}x)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
