"""Throughput of the exact derivatives against Pinocchio's analytical ones (issue 14).

Per state, median over repeats, one process, interleaved with the reference:

* ``inverse_dynamics_derivatives`` (∂τ/∂q, ∂τ/∂q̇) against a Python loop over
  Pinocchio's ``computeRNEADerivatives``;
* ``forward_dynamics_derivatives`` (∂q̈/∂q, ∂q̈/∂q̇, D⁻¹) against
  ``computeABADerivatives``;
* ``gravity_derivatives`` against ``computeGeneralizedGravityDerivatives``;
* for scale, MuJoCo's finite-difference ``mjd_inverseFD`` loop (centred differences
  are not offered there; it is one-sided), when MuJoCo is installed.

Inputs are converted to Pinocchio's layout beforehand; each loop stores nothing
(Pinocchio returns its own matrices). Ours runs the compiled loop
(:mod:`mtr_dyn.compiled.kernels.rnea_derivatives`) when numba is installed, else numpy
(``--no-numba`` forces numpy).

Usage::

    .venv/bin/python benchmarks/bench_derivatives.py                 # panda, talos; B = 1, 10000
    .venv/bin/python benchmarks/bench_derivatives.py --robots panda --batch-sizes 1,100

Target (issue 14): inverse_dynamics_derivatives at most 3x the Pinocchio loop at
B = 10,000 on panda.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np
from bench_dynamics import load_all, machine, per_state, random_states

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.engines import conventions as cv

HERE = Path(__file__).resolve().parent
ROBOTS = ("panda", "talos")
#: Reference loops time at most this many states: a Python loop's cost per state
#: does not depend on B.
LOOP_STATES = 2000


def _loop(fn, n: int):
    def run() -> None:
        for i in range(n):
            fn(i)

    return run


def _cases(pin, ours, model, data, ins: tuple, pin_ins: tuple) -> dict:
    """Each quantity: (ours on the whole batch, one Pinocchio call for state i, its name)."""
    q, v, a, tau = ins
    qp, vp, ap, tp = pin_ins
    return {
        "inverse_dynamics_derivatives": (
            lambda: mtr_dyn.inverse_dynamics_derivatives(ours, q, v, a),
            lambda i: pin.computeRNEADerivatives(model, data, qp[i], vp[i], ap[i]),
            "computeRNEADerivatives",
        ),
        "forward_dynamics_derivatives": (
            lambda: mtr_dyn.forward_dynamics_derivatives(ours, q, v, tau),
            lambda i: pin.computeABADerivatives(model, data, qp[i], vp[i], tp[i]),
            "computeABADerivatives",
        ),
        "gravity_derivatives": (
            lambda: mtr_dyn.gravity_derivatives(ours, q),
            lambda i: pin.computeGeneralizedGravityDerivatives(model, data, qp[i]),
            "computeGeneralizedGravityDerivatives",
        ),
    }


def _row(name: str, nv: int, B: int, quantity: str, t_ours: float, ref: str, t_ref: float):
    return {
        "robot": name, "nv": nv, "B": B, "quantity": quantity, "ours_us": t_ours,
        "reference": ref, "reference_us": t_ref, "ratio": t_ours / t_ref,
    }  # fmt: skip


def bench_robot(name: str, batches: list[int], repeats: int, rng) -> list[dict]:
    import pinocchio as pin

    ours, pr, mr = load_all(name)
    rows = []
    for B in batches:
        q, v, a = random_states(ours, B, rng)
        tau = dyn.inverse_dynamics(ours, q, v, a)
        n = min(B, LOOP_STATES)
        pin_ins = (
            [pr._q(x) for x in q[:n]],
            *([cv.pin_from_ours_vector(x, pr.layout) for x in y[:n]] for y in (v, a, tau)),
        )
        ins = tuple(x[0] for x in (q, v, a, tau)) if B == 1 else (q, v, a, tau)
        t_id = 0.0
        for quantity, (fn_ours, fn_pin, pin_name) in _cases(
            pin, ours, pr.model, pr.data, ins, pin_ins
        ).items():
            t_ours = per_state(fn_ours, B, repeats)
            t_id = t_ours if quantity == "inverse_dynamics_derivatives" else t_id
            t_pin = per_state(_loop(fn_pin, n), n, repeats)
            rows.append(_row(name, ours.nv, B, quantity, t_ours, f"pinocchio.{pin_name}", t_pin))
        mj = _mujoco_inverse_fd(mr, q[:n], v[:n], a[:n], repeats)
        if mj is not None:
            ref = "mujoco.mjd_inverseFD (finite differences)"
            rows.append(_row(name, ours.nv, B, "inverse_dynamics_derivatives", t_id, ref, mj))
    return rows


def _mujoco_inverse_fd(mr, q, v, a, repeats: int) -> float | None:
    """µs per state of ``mjd_inverseFD`` (step 1e-6, no actuation) on MuJoCo's data."""
    try:
        import mujoco
    except ImportError:
        return None
    m, d = mr.model, mr.data
    nv = m.nv
    DfDq, DfDv = np.zeros((nv, nv)), np.zeros((nv, nv))
    states = []
    for x, y, z in zip(q, v, a, strict=True):
        S = cv.mj_velocity_map(x, mr.layout)
        a0 = cv.velocity_product_term(y, mr.floating_base)
        qpos = cv.mj_qpos_from_ours(x, mr.layout)
        states.append((qpos, cv.mj_qvel_from_ours(y, S), cv.mj_qacc_from_ours(z, S, a0)))

    def one(i: int) -> None:
        d.qpos[:], d.qvel[:], d.qacc[:] = states[i]
        mujoco.mjd_inverseFD(m, d, 1e-6, 0, DfDq, DfDv, None, None, None, None, None)

    return per_state(_loop(one, len(states)), len(states), repeats)


def fmt_row(r: dict) -> str:
    return (
        f"{r['robot']:<8} nv={r['nv']:<3} B={r['B']:<6} {r['quantity']:<30} "
        f"ours {r['ours_us']:9.2f} µs   {r['reference']:<52} {r['reference_us']:9.2f} µs   "
        f"ratio {r['ratio']:6.2f}"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--batch-sizes", default="1,10000")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-numba", action="store_true", help="time the numpy path")
    ap.add_argument("--output", default=str(HERE / "derivatives_results.json"))
    args = ap.parse_args(argv)
    if args.no_numba:
        os.environ["MTR_DYN_NO_NUMBA"] = "1"
    rng = np.random.default_rng(args.seed)
    batches = [int(x) for x in args.batch_sizes.split(",")]
    rows = []
    for name in args.robots.split(","):
        for r in bench_robot(name, batches, args.repeats, rng):
            print(fmt_row(r), flush=True)
            rows.append(r)
    Path(args.output).write_text(json.dumps({"machine": machine(), "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
