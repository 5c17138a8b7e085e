"""Scaling of D(q) in n, like for like: what the output array costs and what D costs.

Per state at B states (median over repeats, one process) on random serial chains and
on four-branch trees of n = 7 … 120 continuous joints (``models.tree_urdf``), with the
log-log slope of each column:

* ``mass_matrix``: the public call (validation, a fresh (B, n, n) output, the finiteness
  check of the result, composite bodies by the compiled block loop);
* ``composite, reused out``: the same kernel into an output allocated once and zeroed
  before each call (``fastpath.mass_matrix_chunk(out=...)``): no page faults;
* ``literal, reused out``: the lecture's per-body sum Σ_b J_bᵀ M_b J_b, same output;
* ``crba``: a Python loop over Pinocchio's ``crba`` (D left in ``data.M``, in cache);
* ``crba + copy``: the same loop copying each D into a reused (B, n, n) batch.

The fresh output of the public call costs page faults and a pass of the finiteness
check over n² B entries that grow as n² (memory-bound at large n); the columns with a
reused output show the arithmetic alone.

Usage::

    .venv/bin/python benchmarks/bench_composite.py [--repeats 5] [--batch 1000]
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
from bench_dynamics import per_state
from models import branched_parents, tree_urdf

import mtr_dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath

SIZES = (7, 15, 30, 60, 120)
COLUMNS = ("mass_matrix", "composite, reused out", "literal, reused out", "crba", "crba + copy")


def models(shape: str, n: int, B: int, rng):
    """Ours, Pinocchio's model and data, q (B, n) and the same states in Pinocchio's layout."""
    import pinocchio as pin

    parents = list(range(n)) if shape == "chain" else branched_parents(n)
    text = tree_urdf(parents, rng, shape)
    ours = mtr_dyn.robot_from_urdf_text(text)
    pm = pin.buildModelFromXML(text)
    q = rng.uniform(-np.pi, np.pi, (B, n))
    # Continuous joints are (cos, sin) in Pinocchio; matched by name.
    order = [ours.joint_names.index(pm.names[j]) for j in range(1, pm.njoints)]
    qp = [np.column_stack([np.cos(x[order]), np.sin(x[order])]).ravel() for x in q]
    return ours, pm, pm.createData(), q, qp


def bench(shape: str, n: int, B: int, repeats: int, rng) -> list[float]:
    import pinocchio as pin

    ours, pm, pd, q, qp = models(shape, n, B, rng)
    buf = np.zeros((B, n, n))

    def into(literal: bool):
        def run() -> None:
            buf.fill(0.0)  # the chunk's out= contract: zeroed
            fastpath.mass_matrix_chunk(ours, q, out=buf, literal=literal)

        return run

    def crba() -> None:
        for x in qp:
            pin.crba(pm, pd, x)

    def crba_copy() -> None:
        for i, x in enumerate(qp):
            buf[i] = pin.crba(pm, pd, x)

    fns = (lambda: mtr_dyn.mass_matrix(ours, q), into(False), into(True), crba, crba_copy)
    return [per_state(f, B, repeats) for f in fns]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    logn = np.log(SIZES)
    print("µs per state, B =", args.batch, "|", " | ".join(COLUMNS))
    for shape in ("chain", "tree"):
        rows = []
        for n in SIZES:
            t = bench(shape, n, args.batch, args.repeats, rng)
            rows.append(t)
            print(f"{shape} n={n:>4}  " + "  ".join(f"{x:9.2f}" for x in t), flush=True)
        slopes = [np.polyfit(logn, np.log([r[i] for r in rows]), 1)[0] for i in range(len(COLUMNS))]
        pairs = zip(COLUMNS, slopes, strict=True)
        print(f"{shape} exponent " + "  ".join(f"{c}: {s:.2f}" for c, s in pairs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
