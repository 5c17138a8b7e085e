"""Checks of output paths before a run: a run that cannot write its results must
fail in a second, with one line, not after minutes with a traceback.

Each check tries what the write will do (a temporary file in the target folder),
because permission bits do not tell: root ignores them, ``/proc`` refuses files
whatever its bits say, and a read-only mount shows ``w`` bits. Nothing is created
but the probe, which is removed at once; no parent folder is ever created.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from mtr_dyn.errors import MtrDynError


class OutputPathError(MtrDynError):
    """An output path cannot be written; the message names the path and why."""


def _probe(folder: Path, what: str, path: str) -> None:
    try:
        fd, tmp = tempfile.mkstemp(prefix=".mtr_dyn-probe-", dir=folder)
    except OSError as exc:
        raise OutputPathError(
            f"{what} {path!r}: cannot write in {str(folder)!r}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    os.unlink(tmp)


def check_output_file(path: str, what: str = "--json") -> Path:
    """``path`` can be written as a file: its folder exists and takes files, and it is
    not itself a folder. Returns it as a :class:`Path`."""
    if not path:
        raise OutputPathError(f"{what}: empty path (give a file name, or '-' for stdout)")
    target = Path(path)
    if target.is_dir():
        raise OutputPathError(f"{what} {path!r} is a folder; expected a file name")
    folder = target.parent
    if not folder.is_dir():
        why = "is not a folder" if folder.exists() else "does not exist (it is not created)"
        raise OutputPathError(f"{what} {path!r}: the folder {str(folder)!r} {why}")
    _probe(folder, what, path)
    return target


def check_output_folder(path: str, what: str = "--out") -> Path:
    """``path`` is a folder that takes files, or can be created as one (its parent
    exists). Only the leaf is ever created, and only by the writer, later."""
    if not path:
        raise OutputPathError(f"{what}: empty path")
    target = Path(path)
    if target.exists():
        if not target.is_dir():
            raise OutputPathError(f"{what} {path!r} exists and is not a folder")
        _probe(target, what, path)
        return target
    parent = target.parent
    if not parent.is_dir():
        why = "is not a folder" if parent.exists() else "does not exist (only the leaf is created)"
        raise OutputPathError(f"{what} {path!r}: the parent {str(parent)!r} {why}")
    _probe(parent, what, path)
    return target


__all__ = ["OutputPathError", "check_output_file", "check_output_folder"]
