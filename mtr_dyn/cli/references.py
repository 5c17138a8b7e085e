"""``mtr-dyn references``: verify or update the frozen engine values (the subcommand's
parser and its function; :mod:`mtr_dyn.cli.commands` adds it to the command line), for
the standard robots and for any model file (update of one file, verify with the drift
report)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import Any


def _cmd_references(args: argparse.Namespace) -> int:
    """verify or update the reference files of --dir (default: find_references_dir)."""
    from mtr_dyn.validation.references import frozen as references

    if args.dir is not None and not args.dir.strip():
        raise references.ReferenceFileError("--dir is empty; expected a folder")
    model = args.urdf or args.mjcf
    if args.action == "update" and model:
        return freeze_model(args, model)
    if model:
        raise references.ReferenceFileError(
            "--urdf/--mjcf: only with references update (verify reads the files of --dir)"
        )
    if args.srdf or args.floating_base or args.force or args.name is not None:
        raise references.ReferenceFileError(
            "--srdf/--floating-base/--force/--name: only with references update --urdf/--mjcf"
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


def freeze_model(args: argparse.Namespace, model: str) -> int:
    """references update --urdf/--mjcf: freeze one model file (exit 1: refused)."""
    from mtr_dyn import references as public

    if args.dir is None:
        raise public.ReferenceFileError("--urdf/--mjcf need --dir DIR (where to freeze)")
    if args.mjcf and (args.srdf or args.floating_base):
        raise public.ReferenceFileError("--srdf/--floating-base apply to --urdf, not --mjcf")
    command = "mtr-dyn " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    report = public.freeze(
        model,
        Path(args.dir),
        srdf=args.srdf,
        floating_base=args.floating_base,
        force=args.force,
        command=command,
        name=args.name,
    )
    print(report.text())
    return report.exit_code


def verify_models(args: argparse.Namespace, directory: Path) -> int:
    """references verify with the drift report (any model; --rtol, --json)."""
    from mtr_dyn import references as public

    report = public.verify(directory, rtol=args.rtol, robots=args.robot or None)
    print(report.text())
    if args.json is not None:
        text = json.dumps(report.to_json(), indent=1, allow_nan=False) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            from mtr_dyn.atomic import write_text_atomic

            write_text_atomic(args.json, text)
    return report.exit_code


def add_references_command(sub: Any) -> None:
    """Add the ``references`` subcommand to ``sub`` (argparse subparsers)."""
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

any model (your own robot):
  update --urdf my.urdf [--srdf my.srdf] [--floating-base] [--name NAME] --dir refs/
          (or --mjcf my.xml): freeze the model into refs/<name>.json (the model's own
          name, <robot name> or <mujoco model>, else --name): the model file's
          sha256, the per-body table, our values and every installed engine's at
          seeded states. Values that differ from the file's are printed and kept
          unless --force is given (the same values: "unchanged").
  verify --dir refs/ [--rtol X] [--json PATH|-]: the drift report: which robot,
          quantity and engine moved, by how much and where (worst dof pair, or the
          body whose inertia changed); kinds: model_file (its hash changed),
          engine (same file, an engine moved), ours. Default tolerance: the
          check's; a file's own "tolerances" (with "tolerance_reason") win.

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
    model = refs.add_mutually_exclusive_group()
    model.add_argument("--urdf", metavar="PATH", help="update: freeze this URDF (any model)")
    model.add_argument("--mjcf", metavar="PATH", help="update: freeze this MJCF file")
    refs.add_argument("--srdf", metavar="PATH", help="update --urdf: armature from this SRDF")
    refs.add_argument(
        "--floating-base", action="store_true", help="update --urdf: a free-flying base"
    )
    refs.add_argument(
        "--name",
        metavar="NAME",
        help="update --urdf/--mjcf: the robot's name, and its file NAME.json (default: the "
        "model's own, <robot name> or <mujoco model>, as mtr-dyn check names its row)",
    )
    refs.add_argument(
        "--force", action="store_true", help="update: overwrite a reference whose values differ"
    )
    refs.add_argument(
        "--rtol",
        type=float,
        metavar="X",
        help="verify: relative tolerance (default: the check's; a file's own tolerances win)",
    )
    refs.add_argument(
        "--json", metavar="PATH", help="verify: write the drift report as JSON ('-': stdout)"
    )
    refs.set_defaults(func=_cmd_references)
