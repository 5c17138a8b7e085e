"""``mtr-dyn compare A B``: model against model (the subcommand's parser and its
function; :mod:`mtr_dyn.cli.commands` adds it to the command line)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from mtr_dyn.cli.console import one_line
from mtr_dyn.errors import MtrDynError

EXIT_BAD_INPUT = 2

COMPARE_HELP = """\
Are A and B the same robot? A and B are model files (URDF or MJCF, the format told by
the content as mtr-dyn check tells it), standard robots by name (panda, "panda (as
loaded)"), in any pairing. An SDF file needs --engine X with an engine that reads SDF:
mtr_dyn reads none, so the quantities are then that engine's alone and the model
differences are not compared. Joints are matched by name (--map for renames). At seeded
states sampled on A and mapped to B, mtr_dyn computes on both: the mass matrix D, the
bias forces C q̇ + g, C q̇, gravity g, inverse dynamics τ = D q̈ + b, forward dynamics
q̈ at a shared τ, the Jacobians of the links both have, K and P; each is compared with
the check's relative error max ‖x_A − x_B‖ / max(‖x_A‖, ‖x_B‖, floor), B's values in
A's dof order. --engine X does the same with engine X too. The model differences are
named element by element: joint origin (m, rad), axis (rad), limits, damping,
friction, armature; body mass (kg), com (m), inertia (relative); each judged against
the robot's scale at the tolerance: lengths against rtol·L (L the robot's reach),
masses against rtol·M, angles and relative amounts against rtol, limits and other
numbers against rtol·max(1, |value|). An MJCF side has no velocity limit and no
continuous kind (a hinge without a range is one), and mtr_dyn's MJCF reader reads no
equality constraint (MuJoCo's form of a URDF mimic): those fields are listed as not
compared.

output: one line per difference (largest consequence first), one per quantity, then
the verdict and its reason; --json PATH|- the same as JSON (quantities.<name>.max_rel,
differences [{element, name, field, a, b, amount, unit}], exit_code, status);
--markdown PATH a summary for a pull request.

exit codes:
  0  equivalent: every quantity within its tolerance (default: the check's, 1e-10;
     --rtol X for all) and no model difference significant at that tolerance
  1  they differ (the differences and the quantities say where)
  2  bad input: a missing or refused file, an SDF file without an engine reading it,
     an unknown name in --map, joints found in one model only (named, with the --map
     that may be needed; the quantities are then not compared), a bad option
"""


def _pair(flag: str) -> Any:
    """An argparse type for ``--flag NAME=VALUE`` (NAME and VALUE non-empty)."""

    def parse(text: str) -> tuple[str, str]:
        name, eq, value = text.partition("=")
        if not eq or not name or not value:
            raise argparse.ArgumentTypeError(f"{text!r}: expected NAME=VALUE for {flag}")
        return name, value

    return parse


def _rtol(text: str) -> float:
    """``--rtol X``: finite and in (0, 1)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and 0.0 < value < 1.0):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number in (0, 1)")
    return value


def _samples(text: str) -> int:
    from mtr_dyn.validation.model_compare import MAX_SAMPLES

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 1 <= value <= MAX_SAMPLES:
        raise argparse.ArgumentTypeError(f"{text!r} is not in [1, {MAX_SAMPLES:,}]")
    return value


def _mapping(pairs: list[tuple[str, str]] | None, flag: str) -> dict[str, str]:
    """The NAME=VALUE pairs as one mapping; a name given twice another value is bad input."""
    out: dict[str, str] = {}
    for name, value in pairs or []:
        if out.get(name, value) != value:
            raise MtrDynError(f"{flag} {name}: given twice, {out[name]!r} and {value!r}")
        out[name] = value
    return out


def _package_paths(pairs: list[tuple[str, str]] | None) -> dict[str, Path]:
    out = {}
    for name, folder in _mapping(pairs, "--package-path").items():
        if "/" in name:
            raise MtrDynError(f"--package-path {name}={folder}: a package name has no '/'")
        if not Path(folder).is_dir():
            raise MtrDynError(f"--package-path {name}={folder}: not a folder")
        out[name] = Path(folder).resolve()
    return out


def _write(path: str, text: str) -> None:
    from mtr_dyn.atomic import write_text_atomic

    write_text_atomic(path, text)


def _cmd_compare(args: argparse.Namespace) -> int:
    """Compare A and B; print the text (to stderr when the JSON goes to stdout)."""
    from mtr_dyn.compare_api import compare

    to_stdout = args.json == "-"
    stream = sys.stderr if to_stdout else sys.stdout
    try:
        result = compare(
            args.a, args.b, joint_map=_mapping(args.map, "--map"), engine=args.engine,
            samples=args.samples, seed=args.seed, rtol=args.rtol,
            package_paths=_package_paths(args.package_path), floating_base=args.floating_base,
        )
    except MtrDynError as exc:
        message = one_line(f"mtr-dyn compare: error: {exc}")
        print(message, file=sys.stderr)
        if args.json is not None:
            doc = {"a": args.a, "b": args.b, "status": "not compared",
                   "exit_code": EXIT_BAD_INPUT, "reason": str(exc)}
            _emit_json(args.json, doc)
        return EXIT_BAD_INPUT
    for line in result.text().splitlines():
        print(one_line(line), file=stream)
    target = ""
    try:
        if args.json is not None:
            target = args.json
            _emit_json(args.json, result.to_json())
        if args.markdown is not None:
            target = args.markdown
            _write(args.markdown, result.markdown())
    except OSError as exc:  # an output that cannot be written is bad usage
        print(one_line(f"mtr-dyn compare: error: cannot write {target}: "
                       f"{exc.strerror or exc}"), file=sys.stderr)
        return EXIT_BAD_INPUT
    return result.exit_code


def _emit_json(target: str, doc: dict[str, Any]) -> None:
    text = json.dumps(doc, indent=1, allow_nan=False) + "\n"
    if target == "-":
        sys.stdout.write(text)
    else:
        _write(target, text)


def add_compare_command(sub: Any) -> None:
    """Add the ``compare`` subcommand to ``sub`` (argparse subparsers)."""
    from mtr_dyn.engines.base import ENGINE_NAMES
    from mtr_dyn.validation.model_compare import DEFAULT_SAMPLES

    p = sub.add_parser(
        "compare",
        help="model against model: are two model files the same robot?",
        description=COMPARE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("a", metavar="A", help="a URDF or MJCF file, or a standard robot's name")
    p.add_argument("b", metavar="B", help="the same for the other model")
    p.add_argument(
        "--map", action="append", type=_pair("--map"), metavar="A_NAME=B_NAME",
        help="joint A_NAME of A is joint B_NAME of B (repeatable; for renames)",
    )
    p.add_argument(
        "--engine", choices=ENGINE_NAMES, metavar="X",
        help=f"also compute every quantity with engine X ({', '.join(ENGINE_NAMES)})",
    )
    p.add_argument(
        "--rtol", type=_rtol, metavar="X",
        help="one relative tolerance for every quantity and difference, in (0, 1) "
        "(default: the check's per quantity, 1e-10)",
    )
    p.add_argument(
        "--samples", type=_samples, default=DEFAULT_SAMPLES, metavar="N",
        help=f"seeded states (default {DEFAULT_SAMPLES})",
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="the states' seed (0)")
    p.add_argument("--json", metavar="PATH", help="write the result as JSON ('-': only it, "
                   "to stdout; the text then goes to stderr)")
    p.add_argument("--markdown", metavar="PATH", help="write a Markdown summary")
    p.add_argument(
        "--package-path", action="append", type=_pair("--package-path"), metavar="NAME=DIR",
        help="package://NAME/... is DIR/... (repeatable)",
    )
    p.add_argument(
        "--floating-base", action="store_true",
        help="read a URDF file with a free-flying base (an MJCF file states its own "
        "free joint)",
    )
    p.set_defaults(func=_cmd_compare)


__all__ = ["COMPARE_HELP", "add_compare_command"]
