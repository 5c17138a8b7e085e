"""Command line interface: ``mtr-dyn <command>`` (also ``python -m mtr_dyn``).

Exit codes: 0 every selected robot agrees (or the command succeeded), 1 some robot
disagrees or could not be checked, 2 bad input (a broken file, a bad option).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from mtr_dyn.errors import MtrDynError

EXIT_OK, EXIT_DISAGREE, EXIT_BAD_INPUT = 0, 1, 2


def _engine_view(src: Any) -> dict[str, str]:
    """What mtr_dyn, Pinocchio and MuJoCo make of one robot: ``nq/nv`` or why not."""
    from mtr_dyn.crosscheck import load_source_model
    from mtr_dyn.engines import EngineError, load_mujoco, load_pinocchio

    out: dict[str, str] = {}
    names = None
    try:
        robot = load_source_model(src)
        names = robot.joint_names
        out["mtr_dyn"] = f"{robot.nq}/{robot.nv}"
    except MtrDynError as exc:
        out["mtr_dyn"] = f"refused: {exc.args[0].split(': ', 1)[-1][:70]}"
    srdf = src.srdf_path if src.use_srdf_armature else None
    for engine, load in (("pinocchio", load_pinocchio), ("mujoco", load_mujoco)):
        try:
            m = load(
                src.urdf_path, floating_base=src.floating_base, srdf_path=srdf, joint_names=names
            )
            out[engine] = f"{m.model.nq}/{m.model.nv}"
        except (EngineError, RuntimeError, ValueError, KeyError) as exc:
            msg = getattr(exc, "engine_message", str(exc)).splitlines()[0]
            out[engine] = f"refused: {msg[:70]}"
    return out


def _cmd_robots(args: argparse.Namespace) -> int:
    """Prints the standard robots, one line each, with what each engine makes of them."""
    from mtr_dyn.crosscheck import standard_sources
    from mtr_dyn.robots import robot_data_version, standard_robots

    records = standard_robots()
    if args.names:
        for record in records:
            print(record.name)
        return EXIT_OK
    print(
        f"# example-robot-data {robot_data_version()}: {len(records)} robots; "
        "engine columns: nq/nv of the model each builds from the URDF, or why it refused"
    )
    sources = {s.name: s for s in standard_sources()}
    for r in records:
        flags = [
            "free-flyer" if r.free_flyer else "fixed-base",
            *(["armature"] if r.has_rotor_parameters else []),
            *(["mimic"] if r.has_mimic else []),
        ]
        dof = f"rev={r.n_revolute} cont={r.n_continuous} pris={r.n_prismatic}"
        line = f"{r.name:28s} {dof:24s} {','.join(flags):28s}"
        if r.urdf_path is None:
            print(f"{line} not in the standard set: SDF only, no URDF")
            continue
        if not args.no_engines:
            view = _engine_view(sources[r.name])
            line += "  " + "  ".join(f"{k}={v}" for k, v in view.items())
        print(line)
    return EXIT_OK


def _sources(args: argparse.Namespace) -> list[Any]:
    """Robot sources from --robot / --urdf / --textbook, default: the standard set."""
    from mtr_dyn.crosscheck import RobotSource, standard_sources, textbook_sources
    from mtr_dyn.urdf import load_urdf

    out: list[Any] = []
    if args.urdf:
        for path in args.urdf:
            # Validate up front: a broken file given by name is bad input (exit 2).
            load_urdf(path, args.floating_base)
            out.append(
                RobotSource(
                    Path(path).stem,
                    str(Path(path).resolve()),
                    args.floating_base,
                    args.srdf,
                    bool(args.srdf),
                    "urdf",
                )
            )
    if args.robot:
        out += standard_sources(args.robot)
    if getattr(args, "textbook", False):
        out += textbook_sources(Path(args.work_dir) / "textbook")
    if not out:
        # The standard set: every robot with a URDF (cassie ships only an SDF).
        out = [s for s in standard_sources() if s.urdf_path.endswith(".urdf")]
        if getattr(args, "with_textbook", True):
            out += textbook_sources(Path(args.work_dir) / "textbook")
    return out


def _progress(total: int) -> tuple[Callable[[str], None], Callable[[], None]]:
    """A tqdm bar on stderr when it is a terminal; silent otherwise."""
    if not sys.stderr.isatty():
        return (lambda _name: None), (lambda: None)
    try:
        from tqdm import tqdm
    except ImportError:
        return (lambda _name: None), (lambda: None)
    bar = tqdm(total=total, file=sys.stderr, unit="robot", leave=False)

    def step(name: str) -> None:
        bar.set_postfix_str(name)
        bar.update(1)

    return step, bar.close


def run_selected(args: argparse.Namespace) -> tuple[dict[str, Any], float]:
    """Run the cross-check for the selected robots; returns the JSON document."""
    from mtr_dyn.crosscheck import results_document, run_checks

    sources = _sources(args)
    t0 = time.perf_counter()
    step, close = _progress(len(sources))
    try:
        robots = run_checks(
            sources,
            args.samples,
            args.seed,
            jobs=args.jobs,
            fix_inertias=args.fix_inertias,
            progress=step,
        )
    finally:
        close()
    command = "mtr-dyn " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    doc = results_document(robots, args.seed, args.samples, command)
    return doc, time.perf_counter() - t0


def _summary_line(r: dict[str, Any]) -> str:
    worst: dict[str, float] = {}
    for c in r["comparisons"]:
        worst[c["pair"]] = max(worst.get(c["pair"], 0.0), c["max_rel"])
    pairs = "  ".join(f"{p}={v:.1e}" for p, v in worst.items())
    # One line per robot: engine messages may span lines.
    tail = "  " + " ".join(str(r["error"]).split()) if r.get("error") else ""
    failed = sorted({c["quantity"] for c in r["comparisons"] if not c["passed"]})
    if failed:
        tail += "  failed: " + ",".join(failed)
    return f"{r['name']:28s} {r['status']:9s} {pairs}{tail}"


def _exit_code(doc: dict[str, Any]) -> int:
    return EXIT_OK if all(r["status"] == "agree" for r in doc["robots"]) else EXIT_DISAGREE


def _write_json(path: str | os.PathLike[str], doc: dict[str, Any]) -> None:
    from mtr_dyn.atomic import write_text_atomic

    write_text_atomic(path, json.dumps(doc, indent=1, allow_nan=False, default=str))


def _cmd_check(args: argparse.Namespace) -> int:
    doc, seconds = run_selected(args)
    for r in doc["robots"]:
        print(_summary_line(r))
    counts = {
        s: sum(r["status"] == s for r in doc["robots"]) for s in ("agree", "disagree", "error")
    }
    print(
        f"# {len(doc['robots'])} robots in {seconds:.1f} s: {counts['agree']} agree, "
        f"{counts['disagree']} disagree, {counts['error']} error"
    )
    if args.json:
        _write_json(args.json, doc)
    return _exit_code(doc)


def _cmd_report(args: argparse.Namespace) -> int:
    from mtr_dyn.report import write_report

    doc, seconds = run_selected(args)
    if not args.no_faults:
        from mtr_dyn.faults import run_fault_injection

        t0 = time.perf_counter()
        doc["fault_injection"] = run_fault_injection(samples=4, seed=args.seed)
        seconds += time.perf_counter() - t0
    out = Path(args.out)
    index = write_report(doc, out)
    counts = {
        s: sum(r["status"] == s for r in doc["robots"]) for s in ("agree", "disagree", "error")
    }
    print(
        f"wrote {index} ({index.stat().st_size / 1024:.0f} KiB) for {len(doc['robots'])} "
        f"robots in {seconds:.1f} s: {counts['agree']} agree, {counts['disagree']} disagree, "
        f"{counts['error']} error"
    )
    return _exit_code(doc) if args.strict else EXIT_OK


def _cmd_references(args: argparse.Namespace) -> int:
    """verify or update the reference files of --dir (default: find_references_dir)."""
    from mtr_dyn import references

    if args.dir is not None and not args.dir.strip():
        raise references.ReferenceFileError("--dir is empty; expected a folder")
    directory = Path(args.dir) if args.dir is not None else references.find_references_dir()
    if args.action == "update":
        return references.update(directory, args.robot or None)
    return references.verify(directory, args.robot or None)


def _add_selection(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot",
        action="append",
        metavar="NAME",
        help="a robot of example-robot-data (repeatable; default: every standard robot)",
    )
    p.add_argument("--urdf", action="append", metavar="PATH", help="a URDF file (repeatable)")
    p.add_argument("--srdf", metavar="PATH", help="SRDF with rotor parameters for --urdf")
    p.add_argument("--floating-base", action="store_true", help="give --urdf a free-flyer root")
    p.add_argument(
        "--textbook",
        action="store_true",
        help="also check the textbook DH arms (written out as URDF)",
    )
    p.add_argument("--samples", type=_positive_int, default=10, help="states per robot (10)")
    p.add_argument("--seed", type=int, default=0, help="random seed (0)")
    p.add_argument(
        "--jobs",
        type=_positive_int,
        default=os.cpu_count() or 1,
        help="worker processes (default: the number of cores)",
    )
    p.add_argument(
        "--fix-inertias",
        action="store_true",
        help="where MuJoCo refuses a URDF, compile it with bounds and write the raw "
        "URDF inertias back, so that the engines compare the same inertias",
    )
    p.add_argument("--work-dir", default="reports/.work", help=argparse.SUPPRESS)


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive integer")
    return value


def build_parser() -> argparse.ArgumentParser:
    """The argument parser; each subcommand sets ``func(args) -> int``."""
    parser = argparse.ArgumentParser(
        prog="mtr-dyn", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robots = sub.add_parser("robots", help="list the standard robots of example-robot-data")
    robots.add_argument("--names", action="store_true", help="print only the names")
    robots.add_argument(
        "--no-engines",
        action="store_true",
        help="do not load the robots into mtr_dyn, Pinocchio and MuJoCo",
    )
    robots.set_defaults(func=_cmd_robots)

    check = sub.add_parser("check", help="cross-check mtr_dyn, Pinocchio and MuJoCo")
    _add_selection(check)
    check.add_argument("--json", metavar="PATH", help="write the results as JSON")
    check.set_defaults(func=_cmd_check)

    report = sub.add_parser("report", help="write the HTML discrepancy report")
    _add_selection(report)
    report.add_argument("--out", default="reports", help="output folder (reports/)")
    report.add_argument(
        "--no-faults",
        action="store_true",
        help="leave out the fault-injection section (what this suite can catch)",
    )
    report.add_argument(
        "--strict",
        action="store_true",
        help="exit 1 when any robot disagrees (default: 0 once written)",
    )
    report.set_defaults(func=_cmd_report)

    refs_help = """\
Frozen engine values for regression: one file <robot>.json per robot, holding a
few seeded states and what Pinocchio and MuJoCo gave there (mass matrix, bias
forces, gravity and the link Jacobians), with the versions and the sha256 of the
URDF and SRDF they were made from.

actions:
  verify  check each file's structure and that it matches its robot, recompute
          the values at the stored states with the installed engines, and compare
          them with the stored ones (relative tolerance 1e-12); report a changed
          URDF or SRDF and changed versions. Every file is checked, even after one
          fails.
  update  recompute the files of the --robot robots (default: the CI subset) and
          replace each atomically; nothing is written until all are computed.

exit codes:
  0  verify: every file verified, nothing moved; update: the files are written
  1  a value moved, a URDF or SRDF changed, or a reference file is damaged or does
     not match its robot
  2  bad input: an unknown --robot, a folder without reference files, no folder
     found, or a file that is not a reference file at all (not JSON, not an
     object, no "format": 1)

folder (--dir): by default ./references when the current folder has one holding
reference files, else the references/ folder of the source checkout mtr_dyn runs
from. An installed package has none (nothing in site-packages is ever a default):
pass --dir DIR, the references/ folder of the mtr_dyn checkout.
"""
    refs = sub.add_parser(
        "references",
        help="frozen engine values for regression (verify, update)",
        description=refs_help,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    refs.add_argument("action", choices=("verify", "update"), help="see above")
    refs.add_argument(
        "--dir",
        metavar="DIR",
        help="the references folder (default: see above)",
    )
    refs.add_argument(
        "--robot", action="append", metavar="NAME", help="only these robots (repeatable)"
    )
    refs.set_defaults(func=_cmd_references)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs one subcommand; returns the process exit status."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:  # argparse: bad options are bad input
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except MtrDynError as exc:
        print(f"mtr-dyn: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(
            "mtr-dyn: interrupted; files already written are complete, none half-written",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
