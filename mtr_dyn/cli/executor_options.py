"""``--executor`` and ``--scheduler`` of ``check`` and ``report``: where the robots run.

``local`` (the default) runs them on this machine, in this process or in ``--jobs``
worker processes. ``dask`` sends each robot as a task to the workers of the
dask.distributed scheduler at ``--scheduler`` (:mod:`mtr_dyn.validation.dask_run`).
Without ``--scheduler``, ``--executor dask`` is refused rather than starting a local
cluster: that would be a slower ``--jobs`` (each worker imports the engines just the
same), and a forgotten address would quietly run on one machine.
"""

from __future__ import annotations

import argparse

#: The values of --executor.
EXECUTORS = ("local", "dask")


def add_executor_options(p: argparse.ArgumentParser) -> None:
    """Adds --executor and --scheduler to a subcommand's parser."""
    p.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help="where the robots run: local (this machine, see --jobs; the default) or dask "
        "(one task per robot on the workers of the dask.distributed scheduler at "
        "--scheduler; extra 'dask')",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="with --executor dask: the scheduler's address, e.g. tcp://host:8786 (where "
        "`dask scheduler` runs)",
    )


def check_executor_options(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Exits through ``parser.error`` (status 2) on a combination that cannot run."""
    if args.scheduler is not None and args.executor != "dask":
        parser.error(f"--scheduler {args.scheduler} applies to --executor dask; add it")
    if args.executor != "dask":
        return
    if not args.scheduler:
        parser.error(
            "--executor dask needs --scheduler ADDRESS (tcp://host:8786, where `dask "
            "scheduler` runs); for this machine's cores alone, use --jobs N"
        )
    if args.jobs is not None:
        parser.error(
            "--jobs sets this machine's worker processes; with --executor dask the "
            "cluster's workers run the robots (dask worker ADDRESS --nworkers N)"
        )
    try:
        import distributed  # noqa: F401 - only whether it imports
    except ImportError as exc:
        parser.error(
            f"--executor dask needs dask.distributed, which is not installed ({exc}): "
            "pip install 'mtr_dyn[dask]'"
        )
