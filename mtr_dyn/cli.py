"""Command line interface: ``mtr-dyn <command>`` (also ``python -m mtr_dyn``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from mtr_dyn.errors import MtrDynError


def _cmd_robots(args: argparse.Namespace) -> int:
    """Prints the registry of standard robots, one line each."""
    from mtr_dyn.robots import robot_data_version, standard_robots

    records = standard_robots()
    if args.names:
        for record in records:
            print(record.name)
        return 0
    print(f"# example-robot-data {robot_data_version()}: {len(records)} robots")
    for r in records:
        flags = [
            "free-flyer" if r.free_flyer else "fixed-base",
            *(["armature"] if r.has_rotor_parameters else []),
            *(["mimic"] if r.has_mimic else []),
            *(["sdf"] if r.sdf_path else []),
        ]
        dof = f"rev={r.n_revolute} cont={r.n_continuous} pris={r.n_prismatic}"
        print(f"{r.name:28s} {dof:24s} {','.join(flags)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser; each subcommand sets ``func(args) -> int``."""
    parser = argparse.ArgumentParser(prog="mtr-dyn", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robots = sub.add_parser("robots", help="list the standard robots of example-robot-data")
    robots.add_argument("--names", action="store_true", help="print only the names")
    robots.set_defaults(func=_cmd_robots)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs one subcommand; returns the process exit status."""
    args = build_parser().parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except MtrDynError as exc:
        print(f"mtr-dyn: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
