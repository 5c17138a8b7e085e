"""C q̇ + g, τ and q̈ at B = 10,000 against Pinocchio's batched native API, and
``newton_euler`` at B = 1 against ``pin.rnea``.

Peers: ``pin.rneaInParallel(threads, ModelPool, q, v, a, out)`` (a = 0 for C q̇ + g)
and ``pin.abaInParallel(threads, pool, q, v, tau, out)``, inputs as (nq, B) and
(nv, B) Fortran-ordered matrices in Pinocchio's layout, converted before timing.
Ours: the public functions (``bias_forces``, ``inverse_dynamics``,
``forward_dynamics``: validation included) on one thread, and the compiled path
(:mod:`mtr_dyn.dynamics.fast.rnea_path`) split over N threads. Rounds are interleaved (each round
times every function once) and the figure is the median per state over rounds, so
the load of other processes hits all columns alike; ratios are medians of per-round
ratios. ``OMP_WAIT_POLICY=PASSIVE`` (unless set): after a multi-thread call
Pinocchio's idle OpenMP workers otherwise spin for a while and take a core from the
next single-thread measurement, ours or theirs.

Usage::

    .venv/bin/python benchmarks/bench_rnea.py                # panda, talos, chain60
    .venv/bin/python benchmarks/bench_rnea.py --robots panda --rounds 3
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before pinocchio loads libgomp

from bench_dynamics import chain_models, load_all, random_states  # noqa: E402

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import rnea_path
from mtr_dyn.dynamics.newton_euler import newton_euler  # noqa: E402


def _inputs(name: str, B: int, rng: np.random.Generator):
    """``(ours, pm, (q, v, a, tau) ours, (Q, V, A, T) Pinocchio (n, B) Fortran, pin_one)``."""
    F = np.asfortranarray
    if name.startswith("chain"):
        n = int(name[5:])
        ours, pm, _, q, qp = chain_models(n, B, rng)
        v, a, tau = (rng.normal(size=(B, n)) for _ in range(3))
        order = [ours.joint_names.index(pm.names[j]) for j in range(1, pm.njoints)]
        P = (F(np.array(qp).T), F(v[:, order].T), F(a[:, order].T), F(tau[:, order].T))
        return ours, pm, (q, v, a, tau), P, None
    ours, pr, _ = load_all(name)
    q, v, a = random_states(ours, B, rng)
    tau = rng.normal(size=(B, ours.nv))
    P = (
        F(np.array([pr._q(x) for x in q]).T),
        *(F(np.array([pr._v(x) for x in y]).T) for y in (v, a, tau)),
    )
    return ours, pr.model, (q, v, a, tau), P, pr


def bench_batch(name: str, B: int, rounds: int, threads: int, rng) -> list[dict]:
    import pinocchio as pin

    ours, pm, (q, v, a, tau), (Q, V, A, T), _ = _inputs(name, B, rng)
    pool = pin.ModelPool(pm, max(threads, 1))
    out = np.asfortranarray(np.zeros((pm.nv, B)))
    Z = np.asfortranarray(np.zeros((pm.nv, B)))
    lines = {
        "C qd + g": (
            lambda: dyn.bias_forces(ours, q, v),
            lambda: pin.rneaInParallel(1, pool, Q, V, Z, out),
            lambda: rnea_path.bias(ours, q, v, None, threads=threads),
            lambda: pin.rneaInParallel(threads, pool, Q, V, Z, out),
        ),
        "tau": (
            lambda: dyn.inverse_dynamics(ours, q, v, a),
            lambda: pin.rneaInParallel(1, pool, Q, V, A, out),
            lambda: rnea_path.bias(ours, q, v, a, threads=threads),
            lambda: pin.rneaInParallel(threads, pool, Q, V, A, out),
        ),
        "qdd": (
            lambda: dyn.forward_dynamics(ours, q, v, tau),
            lambda: pin.abaInParallel(1, pool, Q, V, T, out),
            lambda: rnea_path.forward_dynamics(ours, q, v, tau, threads=threads),
            lambda: pin.abaInParallel(threads, pool, Q, V, T, out),
        ),
    }
    for fns in lines.values():  # warm-up: compilation, caches
        for f in fns:
            f()
    times = {k: [[] for _ in range(4)] for k in lines}
    for _ in range(rounds):
        for k, fns in lines.items():
            for i, f in enumerate(fns):
                t0 = time.perf_counter()
                f()
                times[k][i].append((time.perf_counter() - t0) / B * 1e6)
    rows = []
    for k, ts in times.items():
        med = [statistics.median(t) for t in ts]
        r1 = statistics.median(x / y for x, y in zip(ts[0], ts[1], strict=True))
        rn = statistics.median(x / y for x, y in zip(ts[2], ts[3], strict=True))
        row = {"robot": name, "nv": ours.nv, "quantity": k, "B": B, "ours_1": med[0],
               "pin_1": med[1], "ratio_1": r1, "threads": threads, "ours_n": med[2],
               "pin_n": med[3], "ratio_n": rn}  # fmt: skip
        print(
            f"{name:8s} nv={ours.nv:3d} {k:9s} 1 thr: ours {med[0]:7.2f} µs  pin {med[1]:7.2f} µs"
            f"  x{r1:5.2f}   {threads} thr: ours {med[2]:7.2f}  pin {med[3]:7.2f}  x{rn:5.2f}",
            flush=True,
        )
        rows.append(row)
    return rows


def bench_single(name: str, rng) -> dict:
    """``newton_euler`` on one state against ``pin.rnea`` from Python (µs per call)."""
    import pinocchio as pin

    ours, pr, _ = load_all(name)
    q, v, a = (x[0] for x in random_states(ours, 1, rng))
    pm, pd = pr.model, pr.data
    qp, vp, ap = pr._q(q), pr._v(v), pr._v(a)
    ratios, t_o, t_p = [], [], []
    for _ in range(7):  # interleaved rounds
        to = min(timeit.repeat(lambda: newton_euler(ours, q, v, a), number=500, repeat=3)) / 500
        tp = min(timeit.repeat(lambda: pin.rnea(pm, pd, qp, vp, ap), number=500, repeat=3)) / 500
        t_o.append(to * 1e6)
        t_p.append(tp * 1e6)
        ratios.append(to / tp)
    r = statistics.median(ratios)
    print(
        f"{name:8s} B=1 newton_euler {statistics.median(t_o):6.2f} µs  pin.rnea "
        f"{statistics.median(t_p):5.2f} µs  x{r:5.1f}",
        flush=True,
    )
    return {"robot": name, "ours": statistics.median(t_o), "pin": statistics.median(t_p),
            "ratio": r}  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--robots", nargs="+", default=["panda", "talos", "chain60"])
    ap.add_argument("--batch", type=int, default=10_000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    for name in args.robots:
        bench_batch(name, args.batch, args.rounds, args.threads, rng)
    for name in [r for r in args.robots if not r.startswith("chain")]:
        bench_single(name, rng)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
