"""``mtr-dyn references`` for any model: the update of one model file and the verify
with the drift report (called by :func:`mtr_dyn.cli.commands._cmd_references`)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path


def holds_user_references(directory: Path) -> bool:
    """Whether the folder has a reference file of any model (format 2)."""
    for f in sorted(directory.glob("*.json")) if directory.is_dir() else ():
        try:
            doc = json.loads(f.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            continue
        if isinstance(doc, dict) and doc.get("format") == 2:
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
