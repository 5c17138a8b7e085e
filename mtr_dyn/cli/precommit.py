"""pre-commit hook ``mtr-dyn-check`` (console script ``mtr-dyn-precommit``).

pre-commit appends the changed file names to the hook's command, but ``mtr-dyn check``
wants ``--urdf`` before each file; this entry point adds it, runs the check, and names
each file that fails it. Exit status: that of ``mtr-dyn check``, by the same rule
(``--fail-on``, passed on; by default a disagreement, an error, a vacuous row and an
invalid model fail). The inertias are compared as the check compares them
(``--fix-inertias``): an inertia no rigid body has fails the hook as an invalid model,
as it fails the check, and the engines are still compared on it.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections.abc import Iterable, Sequence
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
    # The check's default: an inertia no rigid body has fails both as "invalid" (a
    # finding of severity error), not here alone as MuJoCo's refusal.
    p.add_argument("--fix-inertias", action=argparse.BooleanOptionalAction, default=True,
                   help="as mtr-dyn check (default on)")
    p.add_argument("--fail-on", type=_fail_on, default=None, metavar="LIST",
                   help="as mtr-dyn check --fail-on")
    return p


def _fail_on(text: str) -> str:
    """``--fail-on``: checked here, passed on as written."""
    from mtr_dyn.validation.severities import parse_fail_on

    try:
        parse_fail_on(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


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
    fail_on = getattr(args, "fail_on", None)  # a Namespace built without it: the default
    if fail_on is not None:
        argv += ["--fail-on", fail_on]
    return argv


def failing_files(
    doc: dict, files: Sequence[str], fail_on: Iterable[str] | None = None
) -> list[str]:
    """``file: status (error)`` for each robot of the results document that fails by
    ``fail_on`` (None: the check's default), named by the file given (the check names
    a row by its model, which several files may share)."""
    from mtr_dyn.validation.severities import DEFAULT_FAIL_ON, fail_reasons, findings_of

    chosen = DEFAULT_FAIL_ON if fail_on is None else frozenset(fail_on)
    given = {str(Path(f).resolve()): f for f in files}
    out = []
    for r in doc.get("robots", []):
        reasons = fail_reasons(r, chosen)
        if reasons:
            path = given.get(str(r.get("urdf_path")), r.get("urdf_path") or r.get("name"))
            # One line per file: the error text may span lines (MuJoCo's does).
            why = f" ({' '.join(str(r['error']).split())})" if r.get("error") else ""
            if "warning" in reasons:
                kinds = {f["kind"] for f in findings_of(r.get("findings", []), "warning")}
                why += f" (warnings: {', '.join(sorted(kinds))})"
            out.append(f"{path}: {r.get('status')}{why}")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Runs ``mtr-dyn check --urdf F1 --urdf F2 ...``; returns its exit status."""
    from mtr_dyn.cli import commands as cli
    from mtr_dyn.validation.severities import parse_fail_on

    args = _parser().parse_args(argv)
    if not args.files:
        return cli.EXIT_OK  # pre-commit ran us with no URDF changed
    with tempfile.TemporaryDirectory(prefix="mtr_dyn-precommit-") as tmp:
        json_path = str(Path(tmp) / "results.json")
        code = cli.main(check_argv(args, json_path))
        if Path(json_path).exists():
            doc = json.loads(Path(json_path).read_text(encoding="utf-8"))
            fail_on = None if args.fail_on is None else parse_fail_on(args.fail_on)
            for line in failing_files(doc, args.files, fail_on):
                print(one_line(f"mtr-dyn-check: {line}"), file=sys.stderr)
    return code


if __name__ == "__main__":
    raise SystemExit(main())
