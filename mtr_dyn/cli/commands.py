"""Command line interface: mtr-dyn COMMAND (also python -m mtr_dyn).

Commands:
  robots       list the standard robots of example-robot-data
  check        cross-check mtr_dyn against Pinocchio, MuJoCo, Drake and iDynTree
               (--engines: which of them; default all installed) on robots and states
  report       write the HTML discrepancy report (index.html and results.json)
  references   verify or update the frozen engine values
  compare      model against model: are two model files the same robot?

Exit codes: 0 every selected robot agrees (or the command succeeded); 1 a robot
disagrees, could not be checked, had nothing to compare (vacuous) or has an invalid
model (a finding of severity error: an inertia no rigid body has), or whatever
--fail-on names (default disagree,vacuous,error,invalid; add warning, or give none);
2 bad usage
(an unknown option or robot name, a model file that does not exist, an output path
that cannot be written); 130 Ctrl-C. A model file that is refused (unreadable, bad
XML, refused by our reader) is an error row with the reason: the others are checked
and the JSON is written (exit 1). An engine that crashes on a model (an abort, a
segfault, SystemExit, a hang) leaves that row compared without it.
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import shlex
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

from mtr_dyn.cli.compare import add_compare_command
from mtr_dyn.cli.console import WrittenOutputs, counts_text, one_line, reporter
from mtr_dyn.cli.executor_options import add_executor_options, check_executor_options
from mtr_dyn.cli.references import add_references_command
from mtr_dyn.errors import ModelError, MtrDynError
from mtr_dyn.validation.isolation import ROBOT_SECONDS
from mtr_dyn.validation.severities import DEFAULT_FAIL_ON, document_fails, parse_fail_on

EXIT_OK, EXIT_DISAGREE, EXIT_BAD_INPUT = 0, 1, 2
EXIT_INTERRUPTED = 130
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports
#: Largest --samples: the per-robot memory guard of the check (MAX_CHECK_BYTES) bounds
#: big robots further; past this even a 2-dof arm spends minutes in Python loops.
MAX_SAMPLES = 100_000
#: Default --jobs, chosen from measurements on 2 quiet cores. Each spawned worker first
#: imports Pinocchio and MuJoCo (~1.5 s), and most robots take 20-100 ms, so the pool pays
#: only for enough work. 77 robots x 10 samples: `check` 5.2 s with --jobs 1 and 4.7 s
#: with 2, `report` 8.7 s and 9.2 s (a wash). 151 robots x 10 samples (as-loaded and MJCF
#: rows added): `check` 10.2 s and 8.8 s, `report` 22.2 s and 20.6 s. 77 x 100: `check`
#: 14.7 s and 11.1 s. One robot: no pool. So every core from PARALLEL_FROM_WORK
#: robot-samples, one process below.
PARALLEL_FROM_WORK = 1000


def default_jobs(samples: int, robots: int) -> int:
    """Worker processes when --jobs is not given (see PARALLEL_FROM_WORK)."""
    if robots < 2 or samples * robots < PARALLEL_FROM_WORK:
        return 1
    return max(1, os.cpu_count() or 1)




def _cmd_robots(args: argparse.Namespace) -> int:
    """Prints the standard robots, one line each, with what each engine makes of them."""
    from mtr_dyn.cli.robots import print_robots

    print_robots(names_only=args.names, engines=not args.no_engines)
    return EXIT_OK


def _sources(args: argparse.Namespace, work_dir: Path) -> list[Any]:
    """Robot sources from FILE... / --robot / --urdf / --mjcf / --textbook, default: the
    standard set; one name per row (:func:`~mtr_dyn.validation.sources.unique_row_names`)."""
    from mtr_dyn.validation import standard_sources, textbook_sources
    from mtr_dyn.validation.sources import unique_row_names

    out: list[Any] = _file_sources(args)
    if args.robot:
        out += standard_sources(_unique(args.robot))
    if args.as_loaded:
        from mtr_dyn.validation.sources import as_loaded_sources

        loaded = as_loaded_sources(_unique(args.as_loaded))
        missing = sorted(set(args.as_loaded) - {s.robot for s in loaded})
        if missing:  # e.g. cassie: its loader reads an SDF, ours reads URDF
            raise MtrDynError(f"--as-loaded {', '.join(missing)}: no URDF to rebuild it from")
        out += loaded
    if getattr(args, "textbook", False):
        out += textbook_sources(work_dir / "textbook")
    if not out:
        from mtr_dyn.validation.sources import default_sources

        # Every standard robot with a URDF, cassie (only an SDF) when Drake is
        # selected, the textbook arms, the as-loaded rows and the MJCF models of
        # gymnasium and dm_control.
        out = default_sources(work_dir, getattr(args, "engines", None))
    out = unique_row_names(out)
    counts = Counter(s.name for s in out)
    shared = sorted(n for n, k in counts.items() if k > 1)
    if shared:  # only a name the user gave can still be shared
        raise MtrDynError(
            f"--name {shared[0]!r}: another row of this run has that name; choose another"
        )
    return out


def _file_sources(args: argparse.Namespace) -> list[Any]:
    """The sources of the model files: FILE... (format told by content), --urdf and
    --mjcf (files, or standard MJCF models), in that order. A file that is not there,
    or a broken ``--srdf``, is bad usage (exit 2); a model file that is refused is the
    error row the check makes of it, with the reader's reason (the run goes on, the
    JSON is written)."""
    from mtr_dyn.validation.sources import MJCF, URDF, file_source, unreadable_file_source

    packages = getattr(args, "package_path", None) or {}
    name = getattr(args, "name", None)
    out: list[Any] = []
    items = [(f, None) for f in _unique(getattr(args, "files", None) or [])]
    items += [(f, URDF) for f in _unique(args.urdf or [])]
    items += [(f, MJCF) for f in _unique(args.mjcf or [])]
    for path, kind in items:
        if kind == MJCF:
            standard = _standard_mjcf(path)
            if standard is not None:
                out.append(replace(standard, name=name) if name else standard)
                continue
        if not Path(path).exists():  # a typo in a path is bad usage, as an unknown robot
            raise ModelError(f"cannot read file: {os.strerror(errno.ENOENT)}", file=str(path),
                             value=str(path))
        robot = None
        try:
            src = file_source(path, kind, name=name, package_paths=packages)
            if src.source == URDF and args.srdf:
                from mtr_dyn.io.urdf import load_urdf

                # the joints the --srdf is read for; otherwise the model is read once,
                # by the check (a refused one is its error row there)
                robot = load_urdf(path, args.floating_base)
        except (MtrDynError, OSError):
            out.append(unreadable_file_source(path, kind, name=name,
                                              floating_base=args.floating_base,
                                              srdf=args.srdf, package_paths=packages))
            continue
        if robot is not None:  # the option's file: a broken one is bad usage, naming itself
            from mtr_dyn.io.srdf import srdf_armature

            srdf_armature(args.srdf, robot.joint_names)
        if src.source == URDF:
            src = replace(
                src,
                floating_base=args.floating_base,
                srdf_path=str(Path(args.srdf).resolve()) if args.srdf else None,
                use_srdf_armature=bool(args.srdf),
            )
        out.append(src)  # an SDF file: only Drake reads it, in the check
    return out


def _standard_mjcf(item: str) -> Any:
    """The standard MJCF model named ``item`` (``gymnasium/ant``) when no file is, else
    None."""
    from mtr_dyn.validation.sources import mjcf_sources

    if Path(item).exists():
        return None
    return {s.name: s for s in mjcf_sources()}.get(item)


def _unique(items: Sequence[str]) -> list[str]:
    """``items`` without repeats, first occurrence kept (--robot panda --robot panda)."""
    return list(dict.fromkeys(items))


def run_selected(
    args: argparse.Namespace, stream: Any = None
) -> tuple[dict[str, Any], float]:
    """Run the cross-check for the selected robots; returns the JSON document.

    One line per robot goes to ``stream`` as it finishes (None: silent).
    """
    from mtr_dyn.validation import results_document, run_checks

    with tempfile.TemporaryDirectory(prefix="mtr_dyn-") as tmp:
        # Generated files (the textbook arms as URDF) live only for the run, unless
        # --work-dir names a folder to keep them in.
        work = Path(args.work_dir) if args.work_dir else Path(tmp)
        sources = _sources(args, work)
        t0 = time.perf_counter()
        step, close = reporter(len(sources), stream) if stream else (None, lambda: None)
        try:
            robots = run_checks(
                sources,
                args.samples,
                args.seed,
                jobs=args.jobs or default_jobs(args.samples, len(sources)),
                fix_inertias=args.fix_inertias,
                progress=step,
                engines=args.engines,
                threads=args.threads,
                scheduler=args.scheduler,
                time_limit=args.time_limit,
            )
        finally:
            close()
    command = "mtr-dyn " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    doc = results_document(robots, args.seed, args.samples, command, args.engines)
    return doc, time.perf_counter() - t0


def _wall(args: argparse.Namespace) -> float:
    """Seconds of wall time since the command started (main's entry; the check, the
    faults and writing the report all count), as a user's clock measures the run."""
    return time.perf_counter() - getattr(args, "started", time.perf_counter())


def _exit_code(doc: dict[str, Any], fail_on: frozenset[str] = DEFAULT_FAIL_ON) -> int:
    """1 when a robot has what ``fail_on`` names (see :mod:`mtr_dyn.validation.severities`)."""
    return EXIT_DISAGREE if document_fails(doc, fail_on) else EXIT_OK


def _fail_on_option(text: str) -> frozenset[str]:
    """``--fail-on disagree,error,invalid,warning`` (or ``none``)."""
    try:
        return parse_fail_on(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


#: The help of --fail-on, shared by check, report --strict and the pre-commit hook.
FAIL_ON_HELP = (
    "what makes the exit status 1, comma-separated: disagree (engines differ), vacuous "
    "(nothing with dynamics compared), error (a robot could not be checked), invalid (a "
    "model finding of severity error, such as an inertia breaking the triangle "
    "inequality), warning (one of severity warning); none: exit 0 whatever was found "
    f"(default {','.join(sorted(DEFAULT_FAIL_ON))})"
)


def add_fail_on(p: argparse.ArgumentParser) -> None:
    """The --fail-on option."""
    p.add_argument(
        "--fail-on", type=_fail_on_option, default=DEFAULT_FAIL_ON, metavar="LIST",
        help=FAIL_ON_HELP,
    )


def _json_text(doc: dict[str, Any]) -> str:
    return json.dumps(doc, indent=1, allow_nan=False, default=str)


def _cmd_check(args: argparse.Namespace) -> int:
    from mtr_dyn.atomic import write_text_atomic
    from mtr_dyn.cli.output_paths import check_output_file, check_output_folder

    fmt = getattr(args, "format", "text")
    to_stdout = args.json == "-"
    if to_stdout and fmt not in ("text", "json"):
        raise MtrDynError(f"--json - and --format {fmt} both write to stdout; give --json a file")
    if args.json is not None and not to_stdout:
        check_output_file(args.json, "--json")
    # With the JSON (or another format) on stdout, the per-robot lines go to stderr.
    stream = sys.stderr if to_stdout or fmt != "text" else sys.stdout
    _say_missing_engines(args.engines)
    bundle = check_output_folder(args.bundle, "--bundle") if args.bundle else None
    doc, _ = run_selected(args, stream)
    if bundle is not None:
        _write_bundle(doc, bundle, stream)
    seconds = _wall(args)
    print(f"# {len(doc['robots'])} robots in {seconds:.1f} s: {counts_text(doc)}", file=stream)
    if to_stdout or fmt == "json":
        sys.stdout.write(_json_text(doc) + "\n")
    elif fmt != "text":
        from mtr_dyn.formats import render

        sys.stdout.write(render(doc, fmt))
    if args.json is not None and not to_stdout:
        args.written.writing = f"--json {args.json}"
        write_text_atomic(args.json, _json_text(doc))
        args.written.writing = None
        args.written.paths.append(args.json)
    return _exit_code(doc, args.fail_on)


def _write_bundle(doc: dict[str, Any], folder: Path, stream: Any) -> None:
    """``--bundle``: a folder per catalogued defect (minimised model, reproduce.py,
    README.md); each defect's ``bundle`` key in the document says what was written."""
    from mtr_dyn.validation.defects.bundle import write_bundle

    folder.mkdir(exist_ok=True)  # only the leaf (check_output_folder saw its parent)
    for d, did in zip(doc["defects"], write_bundle(doc, folder), strict=True):
        d["bundle"] = did
        if "skipped" in did:
            line = f"# bundle {did['id']}: not written: {did['skipped']}"
        else:
            how = "; ".join(n for n in did.get("steps") or () if n.startswith("not min"))
            line = (f"# bundle {did['id']}: {did['robot']} {did['bodies_before']} -> "
                    f"{did['bodies_after']} bodies{f' ({how})' if how else ''}, "
                    f"reproduce.py exits {did['exit']}")
        # A robot's name comes from its file: no line break or control character of it
        # may start a line of its own (a workflow command under --format github).
        print(one_line(line), file=stream)


def _cmd_report(args: argparse.Namespace) -> int:
    from mtr_dyn.cli.output_paths import check_output_folder
    from mtr_dyn.report import write_report

    out = check_output_folder(args.out, "--out")
    if args.references is not None and not Path(args.references).is_dir():
        raise MtrDynError(f"--references {args.references!r}: not a folder")
    _say_missing_engines(args.engines)
    doc, _ = run_selected(args, sys.stdout if args.verbose else None)
    if args.references is not None:
        from mtr_dyn import references

        drift = references.verify(args.references)
        doc["references"] = {"dir": str(args.references), **drift.to_json()}
    if not args.no_faults:
        from mtr_dyn.validation.faults.injection import run_fault_injection

        doc["fault_injection"] = run_fault_injection(samples=4, seed=args.seed)
    args.written.writing = f"the report in {out} (index.html and results.json, one run)"
    index = write_report(doc, out)
    args.written.writing = None
    args.written.paths.append(str(index))
    print(
        f"wrote {index} ({index.stat().st_size / 1024:.0f} KiB) for {len(doc['robots'])} "
        f"robots in {_wall(args):.1f} s: {counts_text(doc)}"
    )
    return _exit_code(doc, args.fail_on) if args.strict else EXIT_OK


def _say_missing_engines(engines: Sequence[str] | None) -> None:
    """One stderr line per selected engine that is not installed; the run goes on."""
    from mtr_dyn.validation.loading.engines import engine_missing

    for name in engines or ():
        missing = engine_missing(name)
        if missing:
            print(f"mtr-dyn: --engines {name}: {missing}; the others run", file=sys.stderr)


def _engines_option(text: str) -> tuple[str, ...]:
    """``--engines pinocchio,mujoco,drake,idyntree``: known names, no empty list."""
    from mtr_dyn.validation.results import REFERENCE_ENGINES

    names = [n.strip() for n in text.split(",")]
    choices = ", ".join(REFERENCE_ENGINES)
    for n in names:
        if n not in REFERENCE_ENGINES:
            shown = repr(n) if n else "an empty name"
            raise argparse.ArgumentTypeError(
                f"{shown} in {text!r} is not an engine; choose from {choices}"
            )
    return tuple(dict.fromkeys(names))


def _add_selection(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "files",
        nargs="*",
        metavar="FILE",
        help="model files, the format told by content: URDF (<robot> root), MJCF "
        "(<mujoco>) or SDF (<sdf>, read by Drake alone); each row is named by its model "
        "(<robot name>, <mujoco model>), by folder and file where two rows would share "
        "a name",
    )
    p.add_argument(
        "--package-path",
        action="append",
        type=_package_path_option,
        metavar="NAME=DIR",
        help="package://NAME/... is DIR/... (repeatable): carried with each model file to "
        "where it is read (Drake's SDF includes today; the mesh reader's package:// paths, "
        "with ROS_PACKAGE_PATH, where it resolves them)",
    )
    p.add_argument(
        "--robot",
        action="append",
        metavar="NAME",
        help="a robot of example-robot-data (repeatable; default: every standard robot)",
    )
    p.add_argument("--urdf", action="append", metavar="PATH", help="a URDF file (repeatable)")
    p.add_argument(
        "--mjcf",
        action="append",
        metavar="PATH",
        help="an MJCF file, or a standard MJCF model such as gymnasium/ant (repeatable)",
    )
    p.add_argument(
        "--as-loaded",
        action="append",
        metavar="NAME",
        help="a robot as example_robot_data.load(NAME) returns it (repeatable)",
    )
    p.add_argument(
        "--srdf", metavar="PATH", help="SRDF with rotor parameters, for the URDF files"
    )
    p.add_argument(
        "--floating-base", action="store_true",
        help="give the URDF files a free-flyer root joint",
    )
    p.add_argument(
        "--textbook",
        action="store_true",
        help="also check the textbook DH arms (written out as URDF)",
    )
    p.add_argument(
        "--samples",
        type=_bounded_int(1, MAX_SAMPLES),
        default=10,
        help=f"states per robot (default 10, at most {MAX_SAMPLES:,})",
    )
    p.add_argument(
        "--seed", type=_bounded_int(0, 2**63 - 1), default=0, help="random seed >= 0 (default 0)"
    )
    p.add_argument(
        "--jobs",
        type=_bounded_int(1, 256),
        default=None,
        help=f"worker processes (default: one process below {PARALLEL_FROM_WORK} robots x "
        "samples, where starting workers that each import the engines costs what they save; "
        "else the number of cores)",
    )
    p.add_argument(
        "--time-limit",
        type=_bounded_int(1, 86_400),
        default=int(ROBOT_SECONDS),
        metavar="SECONDS",
        help=f"a robot whose check runs longer is taken as hung: its worker is ended and "
        f"the robot is checked again without the engine it was in (default "
        f"{int(ROBOT_SECONDS)})",
    )
    p.add_argument(
        "--threads",
        type=_bounded_int(0, 256),
        default=1,
        help="threads per robot for mtr_dyn's batched evaluation (default 1; 0: every "
        "core); results are the same bits for any count",
    )
    p.add_argument(
        "--fix-inertias",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="where MuJoCo refuses a URDF's inertias, compile it with bounds and write the "
        "raw URDF inertias back, so that all engines compare the same inertias; the refusal "
        "stays a finding (default: on; --no-fix-inertias makes a refusal an error)",
    )
    p.add_argument(
        "--engines",
        type=_engines_option,
        default=None,
        metavar="LIST",
        help="the reference engines to compare with mtr_dyn, comma-separated, from "
        "pinocchio,mujoco,drake,idyntree (default: all installed; a selected one that is "
        "not installed is listed as such and the others run)",
    )
    p.add_argument(
        "--work-dir",
        metavar="DIR",
        help="keep generated files (the textbook arms as URDF) in DIR "
        "(default: a temporary folder, removed after the run)",
    )
    add_executor_options(p)


def _package_path_option(text: str) -> tuple[str, Path]:
    """``--package-path NAME=DIR``: a non-empty package name (no ``/``) and a folder."""
    name, eq, folder = text.partition("=")
    name = name.strip()
    if not eq or not name or "/" in name:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected NAME=DIR, NAME a package name (as in package://NAME/...)"
        )
    if not folder:
        raise argparse.ArgumentTypeError(f"{text!r}: no folder after '='")
    if not Path(folder).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r}: {folder!r} is not a folder")
    return name, Path(folder).resolve()


def _package_paths(
    parser: argparse.ArgumentParser, pairs: Sequence[tuple[str, Path]]
) -> dict[str, Path]:
    """The --package-path pairs as one mapping; a name given two folders is bad usage."""
    out: dict[str, Path] = {}
    for name, folder in pairs:
        if out.get(name, folder) != folder:
            parser.error(
                f"--package-path {name}: given two folders, {out[name]} and {folder}"
            )
        out[name] = folder
    return out


def _bounded_int(lo: int, hi: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{text!r} is not in [{lo}, {hi:,}]")
        return value

    return parse


def _check_selection(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Options that only make sense together (argparse cannot say it)."""
    if not getattr(args, "urdf", None) and not getattr(args, "files", None):
        alone = [o for o, on in (("--srdf", args.srdf), ("--floating-base", args.floating_base))
                 if on]
        if alone:
            parser.error(
                f"{' and '.join(alone)} apply to URDF files; no --urdf or FILE was given"
            )
    args.package_path = _package_paths(parser, args.package_path or [])
    if getattr(args, "name", None) is not None:
        models = [*(args.files or []), *(args.urdf or []), *(args.mjcf or [])]
        if not args.name.strip():
            parser.error("--name: empty (give the row a name)")
        if len(dict.fromkeys(models)) != 1:
            parser.error(
                f"--name names one model file; {len(dict.fromkeys(models))} were given "
                "(FILE, --urdf, --mjcf)"
            )
    if getattr(args, "json", None) == "":
        parser.error("--json: empty path (give a file name, or '-' for stdout)")
    check_executor_options(parser, args)


class _Parser(argparse.ArgumentParser):
    """argparse, whose messages (which quote the user's arguments) are one line a CI
    log cannot run (:func:`~mtr_dyn.cli.console.one_line`); subcommands inherit it."""

    def error(self, message: str) -> NoReturn:
        super().error(one_line(message))


def build_parser() -> argparse.ArgumentParser:
    """The argument parser; each subcommand sets ``func(args) -> int``."""
    from mtr_dyn import __version__

    parser = _Parser(
        prog="mtr-dyn", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="version", version=f"mtr-dyn {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robots = sub.add_parser("robots", help="list the standard robots of example-robot-data")
    robots.add_argument("--names", action="store_true", help="print only the names")
    robots.add_argument(
        "--no-engines",
        action="store_true",
        help="do not load the robots into mtr_dyn, Pinocchio and MuJoCo",
    )
    robots.set_defaults(func=_cmd_robots)

    check = sub.add_parser(
        "check", help="cross-check mtr_dyn against Pinocchio, MuJoCo, Drake and iDynTree"
    )
    _add_selection(check)
    check.add_argument(
        "--name",
        metavar="NAME",
        help="the row name of the one model file given (default: the model's own name)",
    )
    check.add_argument(
        "--json", metavar="PATH", help="write the results as JSON ('-': to stdout)"
    )
    check.add_argument(
        "--bundle",
        metavar="DIR",
        help="write, per engine defect found (the document's 'defects'), DIR/<defect id>/ "
        "with the minimised model, reproduce.py (numpy and the engines involved only; exit "
        "1 while the defect is present) and README.md for the engine's issue tracker",
    )
    check.add_argument(
        "--format",
        choices=("text", "json", "junit", "github", "markdown"),
        default="text",
        help="what goes to stdout: text (one line per robot, default), json (the results "
        "document), junit (JUnit XML, one test case per robot x quantity x pair), github "
        "(workflow-command annotations at the URDF line of the body or joint named), "
        "markdown (a summary table for a pull request or $GITHUB_STEP_SUMMARY); with a "
        "format other than text the per-robot lines go to stderr",
    )
    add_fail_on(check)
    check.set_defaults(func=_cmd_check)

    report = sub.add_parser("report", help="write the HTML discrepancy report")
    _add_selection(report)
    report.add_argument("--out", default="reports", help="output folder (default: reports)")
    report.add_argument(
        "--no-faults",
        action="store_true",
        help="leave out the fault-injection section (what this suite can catch)",
    )
    report.add_argument(
        "--strict",
        action="store_true",
        help="exit 1 when a robot has what --fail-on names (default: 0 once written)",
    )
    add_fail_on(report)
    report.add_argument(
        "--verbose", action="store_true", help="print one line per robot as it finishes"
    )
    report.add_argument(
        "--references",
        metavar="DIR",
        help="a references folder (mtr-dyn references update): verify it and link each "
        "robot's row to its drift",
    )
    report.set_defaults(func=_cmd_report)

    add_references_command(sub)
    add_compare_command(sub)
    return parser


def _parse(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> argparse.Namespace:
    """The arguments, model files anywhere among the options (``check a.urdf --samples 3
    b.xml``): argparse takes one run of positionals, so later files come back unknown
    and are added here; an unknown option is still refused."""
    args, extra = parser.parse_known_args(argv)
    if extra and getattr(args, "files", None) is not None and not any(
        e.startswith("-") for e in extra
    ):
        args.files = [*args.files, *extra]
    elif extra:
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Runs one subcommand; returns the process exit status."""
    started = time.perf_counter()  # the figure the commands print is wall time from here
    parser = build_parser()
    try:
        args = _parse(parser, argv)
        if args.command in ("check", "report"):
            _check_selection(parser, args)
    except SystemExit as exc:  # argparse: bad options are bad input
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    args.written = WrittenOutputs()
    args.started = started
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except MtrDynError as exc:
        print(one_line(f"mtr-dyn: error: {exc}"), file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(args.written.message(), file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader went away (mtr-dyn check | head): stop quietly, as cat does.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    raise SystemExit(main())
