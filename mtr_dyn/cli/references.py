"""``mtr-dyn references``: verify or update the frozen engine values (the subcommand's
parser and its functions; :mod:`mtr_dyn.cli.commands` adds it to the command line), for
the standard robots and for any model file (update of model files, verify with the drift
report). ``verify`` and ``update`` are subcommands of ``references``, each with its own
``--help``, options and exit codes."""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import shlex
import sys
from pathlib import Path
from typing import Any

from mtr_dyn.cli.console import one_line


def _cmd_references(args: argparse.Namespace) -> int:
    """verify or update the reference files of --dir (default: find_references_dir)."""
    from mtr_dyn.validation.references import frozen as references

    if args.dir is not None and not args.dir.strip():
        raise references.ReferenceFileError("--dir is empty; expected a folder")
    if args.action == "update":
        models = model_files(args)
        if models:
            return freeze_models(args, models)
        if args.srdf or args.floating_base or args.force or args.name is not None:
            raise references.ReferenceFileError(
                "--srdf/--floating-base/--force/--name: only with references update "
                "--urdf/--mjcf"
            )
    directory = Path(args.dir) if args.dir is not None else references.find_references_dir()
    if args.action == "update":
        return references.update(directory, args.robot or None)
    if args.rtol is not None or args.json is not None or holds_user_references(directory):
        return verify_models(args, directory)
    return references.verify(directory, args.robot or None)


# ------------------------------------------------- references of any model file --
def holds_user_references(directory: Path) -> bool:
    """Whether the folder has a reference file of any model (format 2 or 3)."""
    from mtr_dyn.validation.references.schema import USER_FORMATS

    for f in sorted(directory.glob("*.json")) if directory.is_dir() else ():
        try:
            doc = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            continue
        if isinstance(doc, dict) and doc.get("format") in USER_FORMATS:
            return True
    return False


def model_files(args: argparse.Namespace) -> list[tuple[str, str]]:
    """The (kind, path) of every ``--urdf`` then every ``--mjcf``, each path once."""
    pairs = [("urdf", p) for p in args.urdf or ()] + [("mjcf", p) for p in args.mjcf or ()]
    return list(dict.fromkeys(pairs))


def _robot_file(directory: Path, path: str, args: argparse.Namespace) -> Path | None:
    """The reference file ``path`` will be frozen into (None: its name cannot be read
    now; freezing it then reports why). The format by the suffix, as freezing tells it."""
    from mtr_dyn.errors import MtrDynError
    from mtr_dyn.io.model_file import model_format
    from mtr_dyn.validation.references.dirs import reference_path
    from mtr_dyn.validation.sources import MJCF, URDF, file_source

    try:
        fmt = MJCF if model_format(Path(path)) == "mjcf" else URDF
        src = file_source(path, fmt, name=args.name)
    except (MtrDynError, OSError, ValueError):
        return None
    return reference_path(directory, src.name)


def freeze_models(args: argparse.Namespace, models: list[tuple[str, str]]) -> int:
    """references update --urdf/--mjcf (repeatable): freeze each model file, one report
    per file (a model that cannot be read: one ``mtr-dyn: error:`` line on stderr, and
    the others are still frozen); exit the worst (0 written or unchanged, 1 refused, 2
    bad input)."""
    from mtr_dyn import references as public
    from mtr_dyn.errors import MtrDynError

    if args.dir is None:
        raise public.ReferenceFileError("--urdf/--mjcf need --dir DIR (where to freeze)")
    if args.robot:
        raise public.ReferenceFileError(
            "--robot names standard robots; it does not go with --urdf/--mjcf (your model "
            "files)"
        )
    if args.name is not None and len(models) > 1:
        raise public.ReferenceFileError(
            f"--name names one model file; {len(models)} were given (--urdf, --mjcf)"
        )
    urdfs = [p for kind, p in models if kind == "urdf"]
    if (args.srdf or args.floating_base) and not urdfs:
        raise public.ReferenceFileError("--srdf/--floating-base apply to --urdf, not --mjcf")
    if args.srdf and len(urdfs) > 1:
        raise public.ReferenceFileError(
            f"--srdf belongs to one --urdf; {len(urdfs)} were given (freeze each with its own "
            "references update)"
        )
    directory = Path(args.dir)
    command = "mtr-dyn " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    codes, frozen_into = [], {}
    for kind, model in models:
        target = _robot_file(directory, model, args)
        if target is not None and target in frozen_into:
            print(one_line(
                f"mtr-dyn: error: {model}: its robot goes to {target}, as the one of "
                f"{frozen_into[target]} does; freeze one of them with --name NAME"
            ), file=sys.stderr)
            codes.append(2)
            continue
        try:
            report = public.freeze(
                model,
                directory,
                srdf=args.srdf if kind == "urdf" else None,
                floating_base=args.floating_base and kind == "urdf",
                force=args.force,
                command=command,
                name=args.name,
            )
        except MtrDynError as exc:
            print(one_line(f"mtr-dyn: error: {exc}"), file=sys.stderr)
            codes.append(2)
            continue
        frozen_into[report.path] = model
        print(report.text())
        note = None if report.refused else _budget_note(report.path)
        if note:
            print(f"     {note}")
        codes.append(report.exit_code)
    return max(codes)


def _budget_note(path: Path) -> str | None:
    """What the size budget left out of the reference file at ``path`` (None: nothing)."""
    from mtr_dyn.validation.references.budget import budget_note

    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    return budget_note(doc) if isinstance(doc, dict) else None


def verify_models(args: argparse.Namespace, directory: Path) -> int:
    """references verify with the drift report (any model; --rtol, --json). With
    ``--json -`` stdout holds the JSON only, and the text goes to stderr."""
    from mtr_dyn import references as public

    if args.json is not None and not args.json.strip():
        raise public.ReferenceFileError("--json: empty path (give a file name, or '-' for stdout)")
    to_stdout = args.json == "-"
    text_out = sys.stderr if to_stdout else sys.stdout
    # A standard robot's file (format 1) prints its own lines while it is verified.
    with contextlib.redirect_stdout(text_out):
        report = public.verify(directory, rtol=args.rtol, robots=args.robot or None)
        print(report.text())
    if args.json is not None:
        text = json.dumps(report.to_json(), indent=1, allow_nan=False) + "\n"
        if to_stdout:
            sys.stdout.write(text)
        else:
            from mtr_dyn.atomic import write_text_atomic

            write_text_atomic(args.json, text)
    return report.exit_code


# ------------------------------------------------------------------ the parser --
def relative_tolerance(text: str) -> float:
    """``--rtol``: a finite number in (0, 1) (argparse turns the ValueError into a usage
    error, exit 2): 0 or less accepts nothing, 1 or more accepts everything."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value) or not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a finite number in (0, 1), such as 1e-9"
        )
    return value


REFERENCES_HELP = """\
Frozen engine values for regression: one file <robot>.json per robot, holding a
few seeded states and what the engines gave there (mass matrix, bias forces,
gravity and the link Jacobians), with the versions and the sha256 of the model
files they were made from.

actions (mtr-dyn references ACTION --help for each):
  verify  recompute the values at the stored states with the installed engines and
          compare them with the stored ones (the standard robots: relative tolerance
          {rtol:.0e}; any model: the check's); report what moved.
  update  recompute the files of the standard robots (--robot), or freeze your own
          model files (--urdf, --mjcf) into --dir.

exit codes (ACTION --help for each action's):
  0  verify: nothing moved; update: the files are written (or unchanged)
  1  verify: a value or a model file changed, or a file is damaged; update: values
     differ from the frozen ones and --force was not given
  2  bad input (an unknown --robot, no reference files, a bad option)

folder (--dir): by default ./references when the current folder has one holding
reference files, else the references/ folder of the source checkout mtr_dyn runs
from. An installed package has none (nothing in site-packages is ever a default):
pass --dir DIR, the references/ folder of the mtr_dyn checkout.
"""

VERIFY_HELP = """\
Verify the reference files of --dir: check each file's structure and that it
matches its robot, recompute the values at the stored states with the installed
engines, and compare them with the stored ones (the standard robots: relative
tolerance {rtol:.0e}); report a changed model file or SRDF and changed versions.
Every file is checked, even after one fails.

Files of any model (frozen by update from a model file) get the drift report.
The dynamics hash of the parsed model (every included file and mesh with it)
decides whether the model changed: a change of comments, visuals, collisions or
formatting only verifies clean, with a note that the file's bytes changed. A
changed model is named element by element (joint origin in m and rad, axis in
rad, limits, armature, damping; body mass, com, inertia), then how far each
quantity moved, one line naming every engine it moved in; the same model with
other values is a drift of ours or of an engine. Each file is also checked
against the model it stores and the installed engines: values present, body
table and layout (dof names, Jacobian links) the stored model's, the robot's
name, each installed engine in values or absent for a reason that still holds,
the engine versions the installed ones (after an upgrade: update --force). Each
such failure is a FAIL naming the key. A missing model file is one FAIL.
Default tolerance: the check's; a file's own "tolerances" (with
"tolerance_reason") win over --rtol. Two files of one robot are one FAIL line
naming both files (bad input).

--json PATH writes the drift report as JSON to PATH; --json - writes it to stdout
and the text lines to stderr, so that stdout parses as JSON.

exit codes:
  0  every file verified, nothing moved
  1  a value moved, a model (its dynamics) or SRDF changed, or a reference file is
     damaged or does not match its robot or the installed engines
  2  bad input: an unknown --robot, a folder without reference files, no folder
     found, a file that is not a reference file at all, two files of one robot,
     or a bad --rtol
"""

UPDATE_HELP = """\
Write reference files into --dir.

the standard robots: update [--robot NAME ...] recomputes the files of the --robot
          robots (default: the CI subset) and replaces each atomically; nothing is
          written until all are computed.

any model (your own robot):
  update --urdf my.urdf [--srdf my.srdf] [--floating-base] [--name NAME] --dir refs/
          (or --mjcf my.xml): freeze the model into refs/<name>.json (the model's own
          name, <robot name> or <mujoco model>, else --name): the model file's
          sha256, the per-body table, our values and every installed engine's at
          seeded states. Values that differ from the file's are printed and kept
          unless --force is given (the same values: "unchanged"). --urdf and --mjcf
          are repeatable: each model is frozen, one report each (--name and --srdf
          then name one model only, and are refused).

size: a model's reference file is kept under {budget:.0f} MB (a Git host refuses large
files): only the Jacobians of the leaf links are stored (every joint lies on a
leaf's chain, so a kinematic change still shows), and a large model keeps fewer
states, and update says how many it kept; at least one state is kept, so a model
whose one state exceeds the budget gets a larger file.

exit codes:
  0  the files are written, or unchanged
  1  a model's values differ from its frozen ones and --force was not given
  2  bad input: an unknown --robot, a folder that cannot be written, a model file
     that cannot be read, two models of one robot, --name or --srdf with several
     models (the worst of all the models given)
"""


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--dir", metavar="DIR", help="the references folder (default: see mtr-dyn references "
        "--help)"
    )
    parser.add_argument(
        "--robot", action="append", metavar="NAME", help="only these robots (repeatable)"
    )


def add_references_command(sub: Any) -> None:
    """Add the ``references`` subcommand, with its actions ``verify`` and ``update``, to
    ``sub`` (argparse subparsers; each inherits the top parser's class)."""
    from mtr_dyn.validation.references.budget import REFERENCE_BYTES_BUDGET
    from mtr_dyn.validation.references.frozen import ENGINE_RTOL

    raw = argparse.RawDescriptionHelpFormatter
    refs = sub.add_parser(
        "references",
        help="frozen engine values for regression (verify, update)",
        description=REFERENCES_HELP.format(rtol=ENGINE_RTOL),
        formatter_class=raw,
    )
    actions = refs.add_subparsers(dest="action", required=True, metavar="ACTION")
    verify = actions.add_parser(
        "verify",
        help="recompute and compare with the frozen values",
        description=VERIFY_HELP.format(rtol=ENGINE_RTOL),
        formatter_class=raw,
    )
    _add_common(verify)
    verify.add_argument(
        "--rtol",
        type=relative_tolerance,
        metavar="X",
        help="relative tolerance, finite, in (0, 1) (default: the check's; a file's own "
        "tolerances win)",
    )
    verify.add_argument(
        "--json", metavar="PATH", help="write the drift report as JSON ('-': stdout only JSON)"
    )
    verify.set_defaults(func=_cmd_references)

    update = actions.add_parser(
        "update",
        help="recompute the standard robots' files, or freeze model files",
        description=UPDATE_HELP.format(budget=REFERENCE_BYTES_BUDGET / 1e6),
        formatter_class=raw,
    )
    _add_common(update)
    update.add_argument(
        "--urdf", action="append", metavar="PATH", help="freeze this URDF (repeatable)"
    )
    update.add_argument(
        "--mjcf", action="append", metavar="PATH", help="freeze this MJCF file (repeatable)"
    )
    update.add_argument("--srdf", metavar="PATH", help="--urdf: armature from this SRDF")
    update.add_argument("--floating-base", action="store_true", help="--urdf: a free-flying base")
    update.add_argument(
        "--name",
        metavar="NAME",
        help="--urdf/--mjcf: the robot's name, and its file NAME.json (default: the "
        "model's own, <robot name> or <mujoco model>, as mtr-dyn check names its row); "
        "one model only",
    )
    update.add_argument(
        "--force", action="store_true", help="overwrite a reference whose values differ"
    )
    update.set_defaults(func=_cmd_references)
