"""The command line, ``mtr-dyn COMMAND`` (also ``python -m mtr_dyn``): the subcommands, what
they print, and the pre-commit hook."""

from mtr_dyn.cli.commands import build_parser, main

__all__ = ["build_parser", "main"]
