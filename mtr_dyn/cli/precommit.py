"""pre-commit hook ``mtr-dyn-check`` (console script ``mtr-dyn-precommit``).

pre-commit appends the changed file names to the hook's command, but ``mtr-dyn check``
wants ``--urdf`` before each file; this entry point adds it, runs the check, and names
each file whose engines do not agree. Exit status: that of ``mtr-dyn check``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from mtr_dyn.cli.console import one_line

#: States per robot in the hook: it runs on every commit that touches a URDF, so few
#: states; a wrong inertia or frame shows in every state (CI runs the full check).
HOOK_SAMPLES = 3


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mtr-dyn-precommit",
        description="mtr-dyn check on the URDF files given (as pre-commit passes them)",
    )
    p.add_argument("files", nargs="*", metavar="URDF")
    p.add_argument("--samples", default=str(HOOK_SAMPLES), help=f"default {HOOK_SAMPLES}")
    p.add_argument("--engines", default=None, help="as mtr-dyn check --engines")
    p.add_argument("--format", default=None, help="as mtr-dyn check --format")
    p.add_argument("--floating-base", action="store_true", help="as mtr-dyn check")
    # A hook should fail on inertias no rigid body has, so MuJoCo's refusal is an error
    # here; --fix-inertias restores the check's default (compare the raw inertias).
    p.add_argument("--fix-inertias", action=argparse.BooleanOptionalAction, default=False)
    return p


def check_argv(args: argparse.Namespace, json_path: str) -> list[str]:
    """The ``mtr-dyn check`` command line for the parsed hook arguments."""
    argv = ["check"]
    for f in args.files:
        argv += ["--urdf", f]
    argv += ["--samples", args.samples, "--json", json_path]
    argv.append("--fix-inertias" if args.fix_inertias else "--no-fix-inertias")
    if args.engines:
        argv += ["--engines", args.engines]
    if args.format:
        argv += ["--format", args.format]
    if args.floating_base:
        argv.append("--floating-base")
    return argv


def failing_files(doc: dict, files: Sequence[str]) -> list[str]:
    """``file: status (error)`` for each robot of the results document that does not
    agree, named by the file given (the check names a row by its model, which
    several files may share)."""
    given = {str(Path(f).resolve()): f for f in files}
    out = []
    for r in doc.get("robots", []):
        if r.get("status") != "agree":
            path = given.get(str(r.get("urdf_path")), r.get("urdf_path") or r.get("name"))
            # One line per file: the error text may span lines (MuJoCo's does).
            why = f" ({' '.join(str(r['error']).split())})" if r.get("error") else ""
            out.append(f"{path}: {r.get('status')}{why}")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Runs ``mtr-dyn check --urdf F1 --urdf F2 ...``; returns its exit status."""
    from mtr_dyn.cli import commands as cli

    args = _parser().parse_args(argv)
    if not args.files:
        return cli.EXIT_OK  # pre-commit ran us with no URDF changed
    with tempfile.TemporaryDirectory(prefix="mtr_dyn-precommit-") as tmp:
        json_path = str(Path(tmp) / "results.json")
        code = cli.main(check_argv(args, json_path))
        if Path(json_path).exists():
            doc = json.loads(Path(json_path).read_text(encoding="utf-8"))
            for line in failing_files(doc, args.files):
                print(one_line(f"mtr-dyn-check: {line}"), file=sys.stderr)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
