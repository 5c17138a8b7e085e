"""`make bench`: ours against the strongest peer, per quantity, robot and batch size.

One process; for each robot and B every case (ours, ours on N threads, the peers of
:mod:`peers`, native) is timed in interleaved rounds (round r times every case once,
starting at a rotating case, so a burst of load from other processes hits all alike);
the figure is the median over rounds, in µs per state. "native" is a C++ loop over
Pinocchio (:mod:`native_peer`), timed in its own process over ``--native-states``
states and shown on the rows of that B. Then the scaling of D in n on serial chains
and on a four-branch tree: ours, the Pinocchio loop and native ``crba``, with the
fitted exponents.

Usage::

    .venv/bin/python benchmarks/bench.py                       # full (a few minutes)
    .venv/bin/python benchmarks/bench.py --quick               # ~30 s (+ first compile)
    .venv/bin/python benchmarks/bench.py --markdown build/bench.md

Writes ``benchmarks/results.json`` (git-ignored).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import bench_table as tbl
import native_peer
import numpy as np
import peers
from models import branched_parents, chain_urdf, random_states, tree_urdf

import mtr_dyn
from mtr_dyn.engines import load_mujoco, load_pinocchio
from mtr_dyn.io.registry import robot_record
from mtr_dyn.io.srdf import srdf_armature

HERE = Path(__file__).resolve().parent
ROBOTS = ("panda", "talos", "chain60")
BATCHES = (1, 100, 10000)
SCALING_N = (7, 15, 30, 60, 120)


# ------------------------------------------------------------------ machine ---
def machine() -> dict[str, object]:
    """CPU model, cores, load average now, versions."""
    cpu = platform.processor() or "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for pkg in ("numpy", "numba", "pin", "mujoco", "example-robot-data"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = "absent"
    versions["mtr_dyn"] = mtr_dyn.__version__
    env = {k: v for k, v in os.environ.items() if k.startswith(("OMP_", "OPENBLAS", "MTR_DYN"))}
    return {
        "cpu": cpu, "cores": os.cpu_count(), "python": sys.version.split()[0],
        "versions": versions, "env": env, "load_average": [round(x, 2) for x in os.getloadavg()],
    }  # fmt: skip


# ------------------------------------------------------------------- timing ---
def measure(
    cases: dict[str, peers.Case], repeats: int, sample_s: float, case_budget_s: float = 3.0,
    stat: str = "median",
) -> dict[str, float]:
    """µs per state of every case: the median (or min) over interleaved rounds.

    Each case is called twice first (compilation, caches, first-touch pages); a sample
    repeats the call until it lasts about ``sample_s`` (short samples are less often
    cut by the scheduler on a shared machine). A case whose single call is long joins
    only the first ``max(3, case_budget_s / call)`` rounds, so that one slow case does
    not make the run last minutes.
    """
    inner: dict[str, int] = {}
    rounds: dict[str, int] = {}
    for label, (fn, _) in cases.items():
        fn()
        t0 = time.perf_counter()
        fn()
        t = max(time.perf_counter() - t0, 1e-7)
        inner[label] = max(1, round(sample_s / t))
        rounds[label] = max(3, min(repeats, int(case_budget_s / (t * inner[label]))))
    samples: dict[str, list[float]] = {label: [] for label in cases}
    labels = list(cases)
    for r in range(repeats):
        for label in labels[r % len(labels):] + labels[: r % len(labels)]:
            if r >= rounds[label]:
                continue
            fn, states = cases[label]
            t0 = time.perf_counter()
            for _ in range(inner[label]):
                fn()
            samples[label].append((time.perf_counter() - t0) / inner[label] / states * 1e6)
    pick = min if stat == "min" else statistics.median
    return {label: pick(s) for label, s in samples.items()}


# ------------------------------------------------------------------- robots ---
def load_robot(name: str, tmp: Path, rng: np.random.Generator) -> dict:
    """Ours, Pinocchio's and MuJoCo's model of a registry robot or ``chainN``."""
    if name.startswith("chain"):
        path = tmp / f"{name}.urdf"
        path.write_text(chain_urdf(int(name[5:]), rng))
        urdf, free, srdf, arm = str(path), False, None, None
    else:
        rec = robot_record(name)
        urdf, free = rec.urdf_path, rec.free_flyer
        srdf = rec.srdf_path if rec.has_rotor_parameters else None
        probe = mtr_dyn.load_urdf(urdf, free)
        arm = srdf_armature(srdf, probe.joint_names) if srdf else None
    ours = mtr_dyn.load_urdf(urdf, free, armature=arm)
    kw = {"floating_base": free, "srdf_path": srdf, "joint_names": ours.joint_names}
    pr = load_pinocchio(urdf, **kw)
    try:
        mr = load_mujoco(urdf, **kw)
    except Exception as exc:  # noqa: BLE001 - MuJoCo is one optional peer
        print(f"  {name}: no MuJoCo model ({type(exc).__name__}: {exc})", flush=True)
        mr = None
    return {"name": name, "ours": ours, "pin": pr, "mj": mr, "urdf": urdf, "free": free,
            "skipped": []}  # fmt: skip


def bench_batch(rob: dict, B: int, args, rng, native, est: dict[str, float]) -> list[dict]:
    """All quantities of one robot at one B, each quantity's cases interleaved.

    ``native``: the robot in the native library (or None), timed from B = 100 on (at
    B = 1 a ctypes call is no peer a Python user has), like the Python loops on at most
    ``--loop-states`` states: a loop's cost per state does not depend on B, and a short
    sample is cut less often by the scheduler of a shared machine than one 60 ms call.
    ``est``: our µs per state of each quantity at the previous (smaller) B; a quantity
    whose call would last more than ``--max-call-s`` at this B is timed on fewer states
    (``row["ours_states"]``, starred in the table; the peers keep all B), or skipped
    if even 100 states would (listed in ``rob["skipped"]``), else the run would take
    hours (today: the Christoffel-based ``coriolis_matrix`` on chain60 costs 0.4 s per
    state).
    """
    import pinocchio as pin

    ours, pr = rob["ours"], rob["pin"]
    q, v, a = random_states(ours, B, rng)
    tau = mtr_dyn.inverse_dynamics(ours, q, v, a)
    ins = peers.pin_inputs(pr, q, v, a, tau)
    n_loop = min(B, args.loop_states)
    mj = peers.mujoco_cases(rob["mj"], ins, n_loop) if rob["mj"] is not None else {}
    rows = []
    for Q in peers.quantities():
        if Q.small_batches_only and B > 100 or Q.key in args.skip:
            continue
        n_ours = B
        if est.get(Q.name, 0.0) * B * 1e-6 > args.max_call_s:
            n_ours = max(100, int(args.max_call_s / (est[Q.name] * 1e-6)))
            if n_ours >= B:
                rob["skipped"].append(f"{Q.name} B={B} (ours ~{est[Q.name] * B * 1e-6:.0f} s)")
                print(f"  skipped: {rob['skipped'][-1]}", flush=True)
                continue
        sub = ins.head(n_ours)
        cases = peers.ours_cases(Q.ours, Q.ours_args(ours, sub.single()), n_ours, args.threads)
        fn = getattr(pin, Q.pin_name)
        cases["pin loop"] = peers.pin_loop(fn, pr.model, pr.data, Q.pin_args(ins), n_loop)
        if Q.parallel:
            for t in sorted({1, args.threads}):
                cases[f"{Q.parallel} {t} thr"] = peers.in_parallel(
                    pin, Q.parallel, pr.model, ins, t, Q.zero_acc
                )
        if Q.name in mj:
            cases["MuJoCo loop"] = mj[Q.name]
        if native is not None and B >= 100:
            for k, algo in enumerate(Q.native):
                cases["native" if k == 0 else f"native {algo}"] = native.case(algo, n_loop)
            if Q.name == "D":  # the upper triangle only: reported, not a peer (see README)
                cases[tbl.INFO + "native crba_upper"] = native.case("crba_upper", n_loop)
        rows.append(_row(rob, Q.name, B, cases, args, n_ours))
        est[Q.name] = rows[-1]["times"]["ours"]
    if "J1" not in args.skip and B <= 100:
        link, cases = peers.frame_jacobian_cases(pin, ours, pr, ins, n_loop)
        rows.append(_row(rob, f"J of {link}", B, cases, args))
    return rows


def _row(rob, quantity, B, cases, args, n_ours: int | None = None) -> dict:
    times: dict[str, float | None] = dict(
        measure(cases, args.repeats, args.sample_s, stat=args.stat)
    )
    row = {"quantity": quantity, "robot": rob["name"], "nv": rob["ours"].nv, "B": B,
           "times": times}  # fmt: skip
    if n_ours is not None and n_ours < B:
        row["ours_states"] = n_ours
    print(tbl.text([row], args.threads).splitlines()[1], flush=True)
    return row


# ------------------------------------------------------------------ scaling ---
def bench_scaling(args, rng, lib, tmp: Path) -> dict:
    """D per state on chains and on a four-branch tree of n joints, with exponents."""
    import pinocchio as pin

    out: dict[str, dict] = {}
    for shape in ("chain", "tree"):
        res: dict[str, list] = {"n": [], "ours": [], "pin loop": [], "native": []}
        for n in args.scaling_n:
            parents = list(range(n)) if shape == "chain" else branched_parents(n)
            path = tmp / f"{shape}{n}.urdf"
            path.write_text(tree_urdf(parents, rng, shape))
            ours = mtr_dyn.load_urdf(str(path), False)
            pr = load_pinocchio(str(path), floating_base=False, joint_names=ours.joint_names)
            q, _, _ = random_states(ours, args.scaling_batch, rng)
            qp = [pr._q(x) for x in q[: args.loop_states]]
            cases = {
                "ours": ((lambda r=ours, x=q: mtr_dyn.mass_matrix(r, x)), len(q)),
                "pin loop": peers.pin_loop(pin.crba, pr.model, pr.data, (qp,), len(qp)),
            }
            nm = lib.load(path, False, len(q), args.seed) if lib is not None else None
            if nm is not None:
                cases["native LOCAL"] = nm.case("crba", len(q))
                cases["native WORLD"] = nm.case("crba_world", len(q))
            t = measure(cases, args.repeats, args.sample_s, stat=args.stat)
            # Native: the faster of crba's two conventions (full D both).
            nat = min(t["native LOCAL"], t["native WORLD"]) if nm is not None else None
            if nm is not None:
                nm.close()
            for key, val in (("n", n), ("ours", t["ours"]), ("pin loop", t["pin loop"]),
                             ("native", nat)):  # fmt: skip
                res[key].append(val)
            print(f"{shape} n={n:>4}  ours D {t['ours']:9.2f} µs   pin loop crba "
                  f"{t['pin loop']:9.2f} µs   native crba {tbl.fmt_us(nat):>8} µs", flush=True)
        res["exponent"] = {
            k: tbl.exponent(res["n"], res[k])
            for k in ("ours", "pin loop", "native") if None not in res[k]
        }  # fmt: skip
        print(f"{shape}: exponent of D in n " + ", ".join(
            f"{k} {e:.2f}" for k, e in res["exponent"].items()), flush=True)  # fmt: skip
        out[shape] = res
    return out


# --------------------------------------------------------------------- main ---
def parse_args(argv: list[str] | None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robots", help=f"default {','.join(ROBOTS)} (--quick: panda,talos)")
    ap.add_argument("--batch-sizes", help="default 1,100,10000 (--quick: 1,1000)")
    ap.add_argument("--repeats", type=int, help="rounds (default 15, --quick 11)")
    ap.add_argument("--stat", choices=("median", "min"), default="median",
                    help="per case over the rounds (min: the least disturbed sample)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                    help="the second thread count (ours threads=N, *InParallel on N)")
    ap.add_argument("--quick", action="store_true",
                    help="panda and talos at B = 1 and 1000, 3 rounds, short scaling (~30 s)")
    ap.add_argument("--no-native", action="store_true", help="skip the C++ peer")
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--skip", default="", help="quantities to leave out, comma-separated "
                    "keys: D, b, tau, qdd, J, dtau, ne, C, J1 (J of one link)")
    ap.add_argument("--loop-states", type=int,
                    help="states of the Python and native loops (default 1000, --quick 200)")
    ap.add_argument("--max-call-s", type=float, default=3.0,
                    help="skip a quantity at a B where one call of ours would last longer")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--markdown", help="also write the table as markdown to this file")
    ap.add_argument("--output", default=str(HERE / "results.json"))
    args = ap.parse_args(argv)
    quick = args.quick
    robots = args.robots or ("panda,talos" if quick else ",".join(ROBOTS))
    args.robots = robots.split(",")
    batches = args.batch_sizes or ("1,1000" if quick else ",".join(map(str, BATCHES)))
    args.batches = [int(b) for b in batches.split(",")]
    args.repeats = args.repeats or (11 if quick else 15)
    args.skip = set(filter(None, args.skip.split(",")))
    args.sample_s, loop_states, args.scaling_n, args.scaling_batch = (
        (0.001, 200, (7, 15, 30, 60), 200) if quick else (0.002, 1000, SCALING_N, 1000))
    args.loop_states = args.loop_states or loop_states
    if quick:
        args.skip |= {"ne", "C", "J1", "J"}
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    rng = np.random.default_rng(args.seed)
    info = machine()
    print(json.dumps(info), flush=True)
    path, how = (None, "--no-native") if args.no_native else native_peer.build()
    lib = native_peer.NativeLib(path) if path is not None else None
    print(f"native peer: {how}", flush=True)
    how = how if path is None else ("cached" if how.startswith("cached") else "compiled")
    rows: list[dict] = []
    skipped: list[str] = []
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        print(tbl.text([], args.threads), end="", flush=True)
        for name in args.robots:
            rob = load_robot(name, tmp, rng)
            native = None
            if lib is not None:
                native = lib.load(rob["urdf"], rob["free"], max(args.batches), args.seed)
                if native.nv != rob["ours"].nv:
                    raise RuntimeError(f"{name}: native nv {native.nv} != ours {rob['ours'].nv}")
            est: dict[str, float] = {}
            for B in sorted(args.batches):
                rows += bench_batch(rob, B, args, rng, native, est)
            skipped += [f"{name}: {s}" for s in rob["skipped"]]
            if native is not None:
                native.close()
        scaling = None if args.no_scaling else bench_scaling(args, rng, lib, tmp)
    info["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    print()
    print(tbl.text(rows, args.threads), end="")
    print(f"load average before {info['load_average']}, after {info['load_average_after']}")
    if skipped:
        print("skipped (ours too slow for one call):", "; ".join(skipped))
    result = {"machine": info, "native_build": how, "stat": args.stat,
              "repeats": args.repeats, "rows": rows,
              "skipped": skipped, "scaling": scaling, "threads": args.threads}  # fmt: skip
    Path(args.output).write_text(json.dumps(result, indent=1))
    print(f"wrote {args.output}")
    if args.markdown:
        Path(args.markdown).parent.mkdir(parents=True, exist_ok=True)
        Path(args.markdown).write_text(markdown_report(result))
        print(f"wrote {args.markdown}")
    return 0


def markdown_report(result: dict) -> str:
    """The run as markdown: machine and load, the table, native figures, scaling."""
    m = result["machine"]
    v = m["versions"]
    lines = [
        f"Machine: {m['cores']} cores, {m['cpu']}, Python {m['python']}, "
        + ", ".join(f"{k} {x}" for k, x in v.items())
        + f". Load average (1, 5, 15 min) before {m['load_average']}, "
        f"after {m['load_average_after']}.",
        "",
        (f"Native peer: {result['native_build']}" if result["native_build"] in
         ("cached", "compiled") else f"Native peer: not built ({result['native_build']}); "
         "rneaInParallel and abaInParallel on one thread stand as the native-speed proxy")
        + f" (flags `{' '.join(native_peer.FLAGS)}`, as the pin wheel). Figures: the "
        f"{result['stat']} over {result['repeats']} interleaved rounds, µs per state.",
        "",
        tbl.markdown(result["rows"], result["threads"]),
    ]
    if any("ours_states" in r for r in result["rows"]):
        lines += ["\\* ours timed on fewer states than B (one call on all B would last more "
                  "than `--max-call-s`): " + "; ".join(
                      f"{r['quantity']} {r['robot']} B={r['B']}: {r['ours_states']} states"
                      for r in result["rows"] if "ours_states" in r) + ".", ""]  # fmt: skip
    if result.get("skipped"):
        lines += ["Skipped (one call of ours would last more than `--max-call-s`): "
                  + "; ".join(result["skipped"]) + ".", ""]
    lines += [tbl.native_markdown(result["rows"]), ""]
    for shape, res in (result["scaling"] or {}).items():
        lines += [f"Scaling of D, {shape} (µs per state):", "",
                  "| n | ours | pin loop crba | native crba |", "|---:|---:|---:|---:|"]
        for i, n in enumerate(res["n"]):
            lines.append(f"| {n} | " + " | ".join(tbl.fmt_us(res[k][i]) for k in
                                                    ("ours", "pin loop", "native")) + " |")
        lines.append("| exponent | " + " | ".join(
            f"{res['exponent'][k]:.2f}" if k in res["exponent"] else "–"
            for k in ("ours", "pin loop", "native")) + " |")
        lines.append("")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
