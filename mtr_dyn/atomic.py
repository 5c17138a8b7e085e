"""Atomic file writes.

* One file (:func:`write_bytes_atomic`): a temporary file in the same folder, then
  ``os.replace``. An interrupted run (Ctrl-C, a crash, a full disk) leaves the previous
  file intact: the rename is atomic on POSIX file systems within one folder.
* Several files that belong together (:func:`write_files_together`): a fresh hidden
  run folder, then one atomic switch of a symbolic link (see its docstring).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

#: Hidden folders holding one run's files each (``<prefix><random>``).
RUN_PREFIX = ".mtr_dyn-run-"
#: The symbolic link naming the committed run folder; the public names point through it.
CURRENT = ".mtr_dyn-current"
#: Suffix of the new link before it is renamed over :data:`CURRENT`.
_LINK_TMP = ".tmp"


def _file_mode() -> int:
    # mkstemp/mkdtemp create 0600/0700; give what a plain open()/mkdir() would.
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _write_new_file(path: Path, data: bytes, mode: int) -> None:
    """Create ``path`` (must not exist), write, fsync, close."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, mode)
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temporary file + rename).

    The folder must exist: no folder is created (a mistyped path must not grow a
    tree of folders, at the root or elsewhere).
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.chmod(tmp, 0o666 & ~_file_mode())
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        # Never leave the half-written temporary behind, whatever interrupted us.
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


# ------------------------------------------------------- files that go together --
@contextlib.contextmanager
def _locked(folder: Path) -> Iterator[None]:
    """An exclusive lock on the folder itself (no lock file): two runs writing into the
    same folder take turns, so that one never cleans up the other's new run folder."""
    import fcntl

    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def _current_run(folder: Path) -> str | None:
    try:
        target = os.readlink(folder / CURRENT)
    except (FileNotFoundError, OSError):
        return None
    return target if target.startswith(RUN_PREFIX) and "/" not in target else None


def _is_ours(link: Path, name: str) -> bool:
    try:
        return os.readlink(link) == f"{CURRENT}/{name}"
    except OSError:
        return False


def _swap_current(folder: Path, run_name: str) -> None:
    """Point :data:`CURRENT` at ``run_name`` in one rename (a new link, then replace);
    then remove the run folder it pointed to before."""
    previous = _current_run(folder)
    tmp = folder / f"{CURRENT}.{secrets.token_hex(6)}{_LINK_TMP}"
    os.symlink(run_name, tmp)
    try:
        os.replace(tmp, folder / CURRENT)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    try:
        _fsync_dir(folder)
    finally:  # committed: the previous run folder is garbage, even if interrupted now
        if previous is not None and previous != run_name:
            shutil.rmtree(folder / previous, ignore_errors=True)


def _new_run_folder(folder: Path, files: Mapping[str, bytes]) -> str:
    """A fresh hidden run folder with every file written and synced; returns its name."""
    umask = _file_mode()
    run = Path(tempfile.mkdtemp(prefix=RUN_PREFIX, dir=folder))
    try:
        os.chmod(run, 0o777 & ~umask)
        for name, data in files.items():
            _write_new_file(run / name, data, 0o666 & ~umask)
        _fsync_dir(run)
    except BaseException:
        shutil.rmtree(run, ignore_errors=True)
        raise
    return run.name


def _clean_leftovers(folder: Path) -> None:
    """Remove run folders that are not current and temporary links: what a killed or
    failed run left behind. Only names with our prefixes are touched."""
    keep = _current_run(folder)
    for entry in os.scandir(folder):
        if entry.name.startswith(RUN_PREFIX) and entry.name != keep:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            else:
                os.unlink(entry.path)
        elif entry.name.startswith(CURRENT + ".") and entry.name.endswith(_LINK_TMP):
            os.unlink(entry.path)


def _adopt_plain_files(folder: Path, names: list[str]) -> None:
    """Turn the public names into links through :data:`CURRENT` without changing what
    they show: the files they show now (an older report, plain files) are first copied
    into a run folder that becomes current; then each name is replaced by its link,
    which shows the same bytes. A kill between any two steps shows the old pair."""
    if all(_is_ours(folder / n, n) for n in names):
        return
    old: dict[str, bytes] = {}
    for n in names:
        path = folder / n
        if path.is_dir():
            raise IsADirectoryError(f"{path} is a folder; the report needs that name for a file")
        if path.exists():
            old[n] = path.read_bytes()
    if old:
        _swap_current(folder, _new_run_folder(folder, old))
    for n in names:
        if _is_ours(folder / n, n):
            continue
        tmp = folder / f"{CURRENT}.{secrets.token_hex(6)}{_LINK_TMP}"
        os.symlink(f"{CURRENT}/{n}", tmp)
        os.replace(tmp, folder / n)
    _fsync_dir(folder)


def write_files_together(
    folder: str | os.PathLike[str], files: Mapping[str, bytes]
) -> dict[str, Path]:
    """Replace several files of ``folder`` together: a reader sees all old or all new.

    Layout: every public name ``folder/<name>`` is a symbolic link to
    ``.mtr_dyn-current/<name>``; ``.mtr_dyn-current`` is a link to a hidden run folder
    ``.mtr_dyn-run-<random>`` holding that run's files. Steps: (1) lock ``folder``;
    (2) remove what an earlier killed run left (run folders that are not current,
    temporary links); (3) the first time, turn plain files into links (showing the
    same bytes, see :func:`_adopt_plain_files`); (4) write and fsync every file into a
    fresh run folder; (5) switch ``.mtr_dyn-current`` to it with one ``os.replace`` of
    a new link: the commit point; (6) remove the previous run folder. A kill before (5)
    leaves the old files on show, after it the new ones; leftovers are removed by
    step (2) of the next run. Nothing in ``folder`` other than these names is touched.
    Only the leaf ``folder`` is created, never its parents. POSIX only (symlinks,
    ``flock``).

    Returns:
        The public path of each file, by name.
    """
    out = Path(folder)
    names = list(files)
    for n in names:
        if not n or "/" in n or n.startswith(".") or n in (CURRENT,):
            raise ValueError(f"not a plain file name: {n!r}")
    out.mkdir(exist_ok=True)
    with _locked(out):
        _clean_leftovers(out)
        _adopt_plain_files(out, names)
        run = _new_run_folder(out, files)
        try:
            _swap_current(out, run)
        except BaseException:
            if _current_run(out) != run:
                shutil.rmtree(out / run, ignore_errors=True)
            raise
    return {n: out / n for n in names}


__all__ = ["write_bytes_atomic", "write_files_together", "write_text_atomic"]
