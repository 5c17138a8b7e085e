"""Scaling of D(q) in n: the literal sum over bodies, the composite-inertia form, crba.

Per state at B = 1000 (median over repeats, one process) on random serial chains of
n = 7 … 120 continuous joints (``models.chain_urdf``), with the log-log slope
of each: ours ``mass_matrix`` (the lecture's Σ_b J_bᵀ M_b J_b, compiled),
``mass_matrix_composite`` (D_ij = S_iᵀ I^c S_j, compiled; :mod:`mtr_dyn.composite_inertia`)
and a Python loop over Pinocchio's ``crba``.

Usage::

    .venv/bin/python benchmarks/bench_composite.py [--repeats 5] [--batch 1000]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from bench_dynamics import chain_models, per_state

import mtr_dyn
from mtr_dyn.composite_inertia import mass_matrix_composite

SIZES = (7, 15, 30, 60, 120)


def bench(n: int, B: int, repeats: int, rng) -> tuple[float, float, float]:
    import pinocchio as pin

    ours, pm, pd, q, qp = chain_models(n, B, rng)

    def crba() -> None:
        for x in qp:
            pin.crba(pm, pd, x)

    return (
        per_state(lambda: mtr_dyn.mass_matrix(ours, q), B, repeats),
        per_state(lambda: mass_matrix_composite(ours, q), B, repeats),
        per_state(crba, B, repeats),
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows = []
    for n in SIZES:
        t = bench(n, args.batch, args.repeats, rng)
        rows.append(t)
        print(f"n={n:>4}  literal {t[0]:9.2f} µs  composite {t[1]:9.2f} µs  crba {t[2]:9.2f} µs")
    logn = np.log(SIZES)
    for i, name in enumerate(("literal", "composite", "crba")):
        slope = np.polyfit(logn, np.log([r[i] for r in rows]), 1)[0]
        print(f"exponent {name}: {slope:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
