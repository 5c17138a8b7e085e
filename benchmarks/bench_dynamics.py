"""Throughput of the batched lecture formulas against Pinocchio and MuJoCo loops.

Per state, median over repeats, all in one process:

* ours (mtr_dyn): ``mass_matrix`` D(q), ``gravity_vector`` g(q),
  ``bias_forces`` C q̇ + g (Christoffel contraction, evaluated by link Jacobians),
  ``inverse_dynamics`` D q̈ + C q̇ + g, ``newton_euler`` (the recursive twin) and the
  link Jacobians (``link_jacobians`` of every body's link, one kinematics pass);
* Pinocchio, a Python loop over the batch: ``crba``, ``nonLinearEffects``, ``rnea``,
  ``computeJointJacobians`` (inputs converted to Pinocchio's layout beforehand,
  results stored into a preallocated array);
* MuJoCo, a Python loop: mass matrix by the minimal pipeline
  ``mj_kinematics + mj_comPos + mj_crb`` then ``mj_fullM``; bias by
  ``mj_kinematics + mj_comPos + mj_comVel + mj_rne(flg_acc=0)``.

Plus a scaling run over random serial chains (n = 2 … 64 revolute joints): D(q) per
state at B = 1000 against Pinocchio's crba loop, with the log-log slope.

Ours runs the compiled kernels (:mod:`mtr_dyn.compiled.kernels.literal`) when numba is
installed; ``--no-numba`` sets ``MTR_DYN_NO_NUMBA=1`` so the same run times the
pure-numpy path. ``--compile-time`` measures the kernels' first-call cost in fresh
processes with an empty and then a filled numba cache. ``--threads N`` adds a
parallel variant of D and C q̇ + g (the batch split over N threads; the kernels
release the GIL), reported on separate lines against the serial Pinocchio loop.

Usage::

    .venv/bin/python benchmarks/bench_dynamics.py            # full run (minutes)
    .venv/bin/python benchmarks/bench_dynamics.py --quick    # panda, B = 1, 100
    .venv/bin/python benchmarks/bench_dynamics.py --check    # also compare values
    .venv/bin/python benchmarks/bench_dynamics.py --no-numba # the numpy path

Writes ``benchmarks/results.json`` (git-ignored).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from importlib import metadata
from pathlib import Path

import numpy as np
from models import chain_urdf, random_states

import mtr_dyn
from mtr_dyn.compiled import packing as layout
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.dynamics.fast import numpy_plan
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines import load_mujoco, load_pinocchio
from mtr_dyn.io.registry import robot_record
from mtr_dyn.io.srdf import srdf_armature
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.model.robot import Body, Joint, Robot

HERE = Path(__file__).resolve().parent
ROBOTS = ("ur5", "panda", "talos_arm", "talos")
CHAIN_SIZES = (2, 4, 8, 16, 32, 64)
CHAIN_BATCH = 1000


# ------------------------------------------------------------------ machine ---
def machine() -> dict[str, object]:
    """CPU, cores, numpy/BLAS and package versions."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    blas = "?"
    try:
        cfg = np.show_config(mode="dicts")
        b = cfg["Build Dependencies"]["blas"]
        blas = f"{b.get('name')} {b.get('version')}"
    except Exception:  # noqa: BLE001 - old numpy: no dict mode
        pass
    try:
        import threadpoolctl

        blas += " | " + "; ".join(
            f"{p['internal_api']} {p['version']} threads={p['num_threads']}"
            for p in threadpoolctl.threadpool_info()
        )
    except ImportError:
        pass
    versions = {}
    for pkg in ("numpy", "numba", "pin", "mujoco", "example-robot-data-loaders"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = "absent"
    versions["mtr_dyn"] = mtr_dyn.__version__
    env = {k: v for k, v in os.environ.items() if k.startswith(("OPENBLAS", "OMP_", "MKL_"))}
    return {
        "cpu": cpu,
        "nproc": os.cpu_count(),
        "python": sys.version.split()[0],
        "blas": blas,
        "env": env,
        "versions": versions,
        "ours_path": "numba kernels" if fastpath.chunk_size() == fastpath.KERNEL_CHUNK else "numpy",
        "load_average": os.getloadavg(),
    }


# ------------------------------------------------------------------- timing ---
def per_state(fn: Callable[[], object], B: int, repeats: int) -> float:
    """Median wall time of ``fn`` over ``repeats`` samples, per state (µs)."""
    inner = max(1, 2000 // max(B, 1)) if B < 1000 else 1
    fn()  # warm-up (plans, caches)
    samples = []
    for _ in range(max(repeats, 5 if B < 1000 else repeats)):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples) / B * 1e6


# ------------------------------------------------------------------- robots ---
def load_all(name: str):
    rec = robot_record(name)
    srdf = rec.srdf_path if rec.has_rotor_parameters else None
    probe = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    arm = srdf_armature(srdf, probe.joint_names) if srdf else None
    ours = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer, armature=arm)
    pin_r = load_pinocchio(
        rec.urdf_path, floating_base=rec.free_flyer, srdf_path=srdf, joint_names=ours.joint_names
    )
    mj_r = load_mujoco(
        rec.urdf_path, floating_base=rec.free_flyer, srdf_path=srdf, joint_names=ours.joint_names
    )
    return ours, pin_r, mj_r


def bench_robot(
    name: str, batches: list[int], repeats: int, rng, check: bool, threads: int = 0
) -> list[dict]:
    ours, pr, mr = load_all(name)
    rows = []
    for B in batches:
        rows += _bench_batch(name, ours, pr, mr, B, repeats, rng, check, threads)
    return rows


def _split(pool: ThreadPoolExecutor, n: int, fn: Callable, *arrays: np.ndarray) -> np.ndarray:
    """``fn`` on n contiguous slices of the batch in threads (the kernels release the GIL)."""
    B = arrays[0].shape[0]
    cuts = np.linspace(0, B, n + 1).astype(int)
    parts = [
        pool.submit(fn, *(x[cuts[i] : cuts[i + 1]] for x in arrays)) for i in range(n)
    ]
    return np.concatenate([f.result() for f in parts], axis=0)


def _bench_batch(name, ours, pr, mr, B, repeats, rng, check, threads=0) -> list[dict]:
    import mujoco
    import pinocchio as pin

    rows = []
    links = [b.name for b in ours.bodies]
    q, v, a = random_states(ours, B, rng)
    q1, v1, a1 = (q[0], v[0], a[0]) if B == 1 else (q, v, a)
    # Pinocchio inputs, converted before timing.
    pm, pd = pr.model, pr.data
    qp = [pr._q(x) for x in q]
    vp = [pr._v(x) for x in v]
    ap = [pr._v(x) for x in a]
    M = np.empty((B, pm.nv, pm.nv))
    tau = np.empty((B, pm.nv))
    J = np.empty((B, 6, pm.nv))

    def pin_crba():
        for i in range(B):
            M[i] = pin.crba(pm, pd, qp[i])

    def pin_nle():
        for i in range(B):
            tau[i] = pin.nonLinearEffects(pm, pd, qp[i], vp[i])

    def pin_rnea():
        for i in range(B):
            tau[i] = pin.rnea(pm, pd, qp[i], vp[i], ap[i])

    def pin_jac():
        for i in range(B):
            J[i] = pin.computeJointJacobians(pm, pd, qp[i])

    # MuJoCo inputs.
    mm, md = mr.model, mr.data
    qpos = [cv.mj_qpos_from_ours(x, mr.layout) for x in q]
    qvel = [
        cv.mj_qvel_from_ours(y, cv.mj_velocity_map(x, mr.layout))
        for x, y in zip(q, v, strict=True)
    ]
    Mj = np.empty((B, mm.nv, mm.nv))
    bj = np.empty((B, mm.nv))

    def mj_mass():
        for i in range(B):
            md.qpos[:] = qpos[i]
            mujoco.mj_kinematics(mm, md)
            mujoco.mj_comPos(mm, md)
            mujoco.mj_crb(mm, md)
            mujoco.mj_fullM(mm, md, Mj[i])

    def mj_bias():
        for i in range(B):
            md.qpos[:] = qpos[i]
            md.qvel[:] = qvel[i]
            mujoco.mj_kinematics(mm, md)
            mujoco.mj_comPos(mm, md)
            mujoco.mj_comVel(mm, md)
            mujoco.mj_rne(mm, md, 0, bj[i])

    def jac_all():
        link_jacobians(ours, q1, links)

    lines = [
        ("D(q)", lambda: dyn.mass_matrix(ours, q1), pin_crba, mj_mass),
        ("g(q)", lambda: dyn.gravity_vector(ours, q1), None, None),
        ("C qd + g", lambda: dyn.bias_forces(ours, q1, v1), pin_nle, mj_bias),
        ("inverse dyn", lambda: dyn.inverse_dynamics(ours, q1, v1, a1), pin_rnea, None),
        ("newton_euler", lambda: newton_euler(ours, q1, v1, a1), pin_rnea, None),
        ("link Jacobians", jac_all, pin_jac, None),
    ]
    pool = None
    if threads > 1 and B >= 1000:  # a parallel variant, reported on its own lines
        pool = ThreadPoolExecutor(threads)
        lines += [
            (
                f"D(q) {threads} thr",
                lambda: _split(pool, threads, lambda x: dyn.mass_matrix(ours, x), q),
                pin_crba,
                None,
            ),
            (
                f"C qd + g {threads} thr",
                lambda: _split(pool, threads, lambda x, y: dyn.bias_forces(ours, x, y), q, v),
                pin_nle,
                None,
            ),
        ]
    for label, f_ours, f_pin, f_mj in lines:
        t_ours = per_state(f_ours, B, repeats)
        t_pin = per_state(f_pin, B, repeats) if f_pin else None
        t_mj = per_state(f_mj, B, repeats) if f_mj else None
        row = {
            "robot": name, "nv": ours.nv, "quantity": label, "B": B, "ours_us": t_ours,
            "pin_us": t_pin, "ratio": t_ours / t_pin if t_pin else None, "mujoco_us": t_mj,
        }
        rows.append(row)
        print(fmt_row(row), flush=True)
    if pool is not None:
        pool.shutdown()
    if check:
        check_values(ours, pr, q[:20], v[:20], a[:20])
    return rows


def check_values(ours, pr, q, v, a) -> None:
    """Ours against Pinocchio and against the tensor (Christoffel) path."""
    D = dyn.mass_matrix(ours, q)
    b = dyn.bias_forces(ours, q, v)
    b_tensor = np.einsum("bij,bj->bi", dyn.coriolis_matrix(ours, q, v), v)
    b_tensor += dyn.gravity_vector(ours, q)
    tau = dyn.inverse_dynamics(ours, q, v, a)
    errs = {
        "D-pin": max(np.abs(D[i] - pr.mass_matrix(q[i])).max() for i in range(len(q))),
        "b-pin": max(np.abs(b[i] - pr.bias_forces(q[i], v[i])).max() for i in range(len(q))),
        "b-tensor": float(np.abs(b - b_tensor).max()),
        "tau-newton_euler": float(np.abs(tau - newton_euler(ours, q, v, a, numba=False)).max()),
    }
    print("    check (max abs err):", ", ".join(f"{k} {e:.1e}" for k, e in errs.items()))


def fmt_row(r: dict) -> str:
    def f(x):
        return "-" if x is None else f"{x:9.2f}"

    ratio = "-" if r["ratio"] is None else f"{r['ratio']:6.2f}"
    return (
        f"{r['robot']:<10} {r['quantity']:<15} {r['B']:>6} {f(r['ours_us'])} {f(r['pin_us'])}"
        f" {ratio:>6} {f(r['mujoco_us'])}"
    )


HEADER = (
    f"{'robot':<10} {'quantity':<15} {'B':>6} {'ours µs':>9} {'pin µs':>9} {'ratio':>6}"
    f" {'mj µs':>9}"
)


# ------------------------------------------------------------------ scaling ---
def chain_models(n: int, B: int, rng):
    """A random chain of n joints as ours and as Pinocchio's model and data, with B
    random q in ours and in Pinocchio's layout: ``(ours, pm, pd, q, qp)``."""
    import pinocchio as pin

    text = chain_urdf(n, rng)
    ours = mtr_dyn.robot_from_urdf_text(text)
    pm = pin.buildModelFromXML(text)
    q = rng.uniform(-np.pi, np.pi, (B, n))
    # Continuous joints are (cos, sin) in Pinocchio; matched by name.
    order = [ours.joint_names.index(pm.names[j]) for j in range(1, pm.njoints)]
    qp = [np.column_stack([np.cos(x[order]), np.sin(x[order])]).ravel() for x in q]
    return ours, pm, pm.createData(), q, qp


def _bench_chain(n: int, B: int, repeats: int, rng) -> tuple[float, float]:
    import pinocchio as pin

    ours, pm, pd, q, qp = chain_models(n, B, rng)
    M = np.empty((B, n, n))

    def pin_crba():
        for i in range(B):
            M[i] = pin.crba(pm, pd, qp[i])

    return per_state(lambda: dyn.mass_matrix(ours, q), B, repeats), per_state(pin_crba, B, repeats)


def bench_scaling(repeats: int, rng, sizes=CHAIN_SIZES, B: int = CHAIN_BATCH) -> dict:
    out = {"n": [], "ours_us": [], "pin_us": []}
    for n in sizes:
        t_ours, t_pin = _bench_chain(n, B, repeats, rng)
        out["n"].append(n)
        out["ours_us"].append(t_ours)
        out["pin_us"].append(t_pin)
        print(f"chain n={n:>3}  ours D {t_ours:8.2f} µs   pin crba {t_pin:8.2f} µs", flush=True)
    logn = np.log(out["n"])
    for key in ("ours", "pin"):
        slope = np.polyfit(logn, np.log(out[f"{key}_us"]), 1)[0]
        out[f"{key}_exponent"] = float(slope)
    # Large-n slope (n >= 16): the asymptotic regime, past the per-call costs.
    big = np.array(out["n"]) >= 16
    if big.sum() >= 2:
        for key in ("ours", "pin"):
            y = np.log(np.array(out[f"{key}_us"])[big])
            out[f"{key}_exponent_n16"] = float(np.polyfit(logn[big], y, 1)[0])
    print(
        "fitted exponent (all n): ours {ours_exponent:.2f}, pin {pin_exponent:.2f}".format(**out)
    )
    if "ours_exponent_n16" in out:
        print(
            "fitted exponent (n >= 16): ours {ours_exponent_n16:.2f}, "
            "pin {pin_exponent_n16:.2f}".format(**out)
        )
    return out


# ------------------------------------------------------------- compile time ---
_FIRST_CALLS = """
import time
t0 = time.perf_counter()
import numpy as np
import mtr_dyn
from mtr_dyn import dynamics as dyn, fastpath
from mtr_dyn.io.registry import robot_record
rec = robot_record("panda")
r = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
q = np.zeros((2, r.nq)); v = np.ones((2, r.nv))
t1 = time.perf_counter(); fastpath.numba_available(); t2 = time.perf_counter()
dyn.mass_matrix(r, q); t3 = time.perf_counter()
dyn.bias_forces(r, q, v); t4 = time.perf_counter()
print(t2 - t1, t3 - t2, t4 - t3)
"""


def compile_time() -> dict[str, float] | None:
    """First-call seconds (import of numba, D, bias) with a cold and a warm numba cache."""
    if not fastpath.numba_available():
        return None
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        env.pop("MTR_DYN_NO_NUMBA", None)
        for label in ("cold", "warm"):
            res = subprocess.run(
                [sys.executable, "-c", _FIRST_CALLS], env=env, capture_output=True, text=True,
                check=True,
            )
            imp, d, b = (float(x) for x in res.stdout.split())
            out.update({f"{label}_import_s": imp, f"{label}_D_s": d, f"{label}_bias_s": b})
            print(
                f"first calls, {label} numba cache: import numba {imp:.2f} s, "
                f"D {d:.2f} s, C qd + g {b:.2f} s",
                flush=True,
            )
    return out


# ---------------------------------------------------------- plan building ---
PLAN_SIZES = (250, 500, 1000, 2000)


def _tree_model(parents: list[int]) -> Robot:
    """Unit bodies, body c + 1 on ``parents[c]`` by a revolute joint (plan timing only)."""
    P = np.eye(4)
    P[:3, 3] = (0.1, 0.02, 0.0)
    inertia = 0.01 * np.eye(3)
    bodies = [Body(f"b{i}", 1.0, (0.05, 0.0, 0.0), inertia) for i in range(len(parents) + 1)]
    joints = [
        Joint(f"j{c}", "revolute", par, c, P, (0.0, 0.0, 1.0))
        for c, par in enumerate(parents, start=1)
    ]
    return Robot("tree", tuple(bodies), tuple(joints))


def bench_plan(sizes=PLAN_SIZES) -> list[dict]:
    """Seconds to build the numpy path's plan and the kernels' arrays, then the first D.

    Binary trees of n links (about log2 n deep) and one chain of the largest n; every
    model is new, so nothing is cached. The first D is one state on the dispatched
    path (kernels already compiled by an earlier call on another model).
    """
    dyn.mass_matrix(_tree_model([0]), np.zeros(1))  # compile / load the kernels first
    out = []
    shapes = [("binary", n, [(c - 1) // 2 for c in range(1, n + 1)]) for n in sizes]
    shapes.append(("chain", sizes[-1], list(range(sizes[-1]))))
    for kind, n, parents in shapes:
        robot = _tree_model(parents)
        t = time.perf_counter()
        pl = numpy_plan.plan(robot)
        t_plan = time.perf_counter() - t
        t = time.perf_counter()
        layout.packed(robot)
        t_packed = time.perf_counter() - t
        first = _tree_model(parents)  # a fresh model: its first call builds everything
        q = np.random.default_rng(n).uniform(-np.pi, np.pi, first.nq)
        t = time.perf_counter()
        dyn.mass_matrix(first, q)
        t_first = time.perf_counter() - t
        row = {"tree": kind, "links": n, "groups": len(pl.groups), "plan_s": t_plan}
        row.update({"packed_s": t_packed, "first_D_s": t_first})
        out.append(row)
        print(
            f"{kind:6s} {n:5d} links: plan {t_plan:.3f} s ({len(pl.groups)} groups), "
            f"packed {t_packed:.3f} s, first mass_matrix {t_first:.3f} s",
            flush=True,
        )
    return out


# --------------------------------------------------------------------- main ---
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--batch-sizes", default="1,100,10000")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="panda, B = 1 and 100, 3 repeats")
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--check", action="store_true", help="compare values too")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--no-numba", action="store_true", help="time the numpy path (MTR_DYN_NO_NUMBA=1)"
    )
    ap.add_argument(
        "--compile-time", action="store_true", help="first-call cost, cold and warm numba cache"
    )
    ap.add_argument(
        "--threads",
        type=int,
        default=0,
        help="also time D and C qd + g split over N threads (B >= 1000; Pinocchio stays serial)",
    )
    ap.add_argument(
        "--plan", action="store_true", help="only time plan building on large trees, then exit"
    )
    ap.add_argument("--output", default=str(HERE / "results.json"))
    args = ap.parse_args(argv)
    if args.no_numba:
        os.environ[fastpath.NO_NUMBA_ENV] = "1"
    robots = args.robots.split(",")
    batches = [int(b) for b in args.batch_sizes.split(",")]
    repeats = args.repeats
    if args.quick:
        robots, batches, repeats = ["panda"], [1, 100], 3
    if args.plan:
        bench_plan()
        return 0
    rng = np.random.default_rng(args.seed)
    info = machine()
    print(json.dumps(info, indent=1))
    compile_s = compile_time() if args.compile_time else None
    print(HEADER)
    rows = []
    for name in robots:
        rows += bench_robot(name, batches, repeats, rng, args.check, args.threads)
    scaling = None
    if not args.no_scaling:
        sizes = CHAIN_SIZES[:3] if args.quick else CHAIN_SIZES
        scaling = bench_scaling(repeats, rng, sizes)
    Path(args.output).write_text(
        json.dumps(
            {"machine": info, "compile": compile_s, "rows": rows, "scaling": scaling}, indent=1
        )
    )
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
