"""Where the reference files are: the default folder, the files of a folder, the
robot names asked for (each with a one-line error naming what is wrong).

The default folder (:func:`find_references_dir`): ``./references`` when the current
folder has one holding reference files, else the ``references/`` folder of the source
checkout mtr_dyn runs from (a ``pyproject.toml`` naming mtr_dyn beside the package).
A package installed into site-packages has no such folder, and no folder inside
site-packages is ever a default: ``update`` writes there only when ``--dir`` says so.
"""

from __future__ import annotations

import difflib
import json
import os
import shlex
import tomllib
from collections.abc import Sequence
from pathlib import Path

from mtr_dyn.validation.references.schema import ReferenceFileError, check_marker


def reference_path(directory: str | Path, robot: str) -> Path:
    """``directory/<robot>.json``, each ``/``, ``\\`` and control character of the name
    (a name read from a model file may hold any) made ``_``, so that the file stays in
    ``directory`` and on one line."""
    safe = "".join("_" if c in "/\\" or not c.isprintable() else c for c in robot)
    return Path(directory) / f"{safe}.json"


def _suggestion(name: str, candidates: Sequence[str]) -> str:
    """"; did you mean 'x'?" for the closest candidate (case-insensitive), or ""."""
    lower = {c.lower(): c for c in candidates}
    match = difflib.get_close_matches(name.lower(), list(lower), n=1)
    return f"; did you mean {lower[match[0]]!r}?" if match else ""


def _standard_names() -> dict[str, bool] | None:
    """{name: has a URDF} of example-robot-data's robots, None if it is not installed."""
    from mtr_dyn.io.registry import RobotDataMissingError, standard_robots

    try:
        return {r.name: r.urdf_path is not None for r in standard_robots()}
    except RobotDataMissingError:
        return None


def reference_files(directory: str | Path, robots: Sequence[str] | None = None) -> list[Path]:
    """The reference files of ``directory`` (each robot once), or those of ``robots``.

    Raises:
        ReferenceFileError: the folder does not exist or holds no ``*.json``, or a robot
            has no file there (the message lists those that have one).
    """
    d = Path(directory)
    if not d.is_dir():
        what = "is not a folder" if d.exists() else "does not exist"
        raise ReferenceFileError(
            f"the references folder {what}; pass --dir DIR (the references/ folder of the "
            "mtr_dyn checkout)",
            file=d,
        )
    files = sorted(d.glob("*.json"))
    if not files:
        raise ReferenceFileError(
            f"no reference files (*.json) in this folder; create them with: mtr-dyn "
            f"references update --dir {shlex.quote(str(d))}, or pass --dir the references/ "
            "folder of the mtr_dyn checkout",
            file=d,
        )
    if not robots:
        return files
    out = []
    for name in dict.fromkeys(robots):
        path = reference_path(d, name)
        if not path.is_file():
            have = [p.stem for p in files]
            standard = _standard_names() or {}
            how = (
                f"; to create it: mtr-dyn references update --dir {shlex.quote(str(d))} "
                f"--robot {shlex.quote(name)}"
                if standard.get(name)
                else ""
            )
            raise ReferenceFileError(
                f"no reference file for the robot {name!r}; robots with reference files: "
                f"{', '.join(have)}{_suggestion(name, have)}{how}",
                file=d,
            )
        out.append(path)
    return out


def _robot_of(path: Path) -> str | None:
    """The ``"robot"`` a reference file names (None: it cannot be read, or names none;
    verifying that file says why)."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    robot = doc.get("robot") if isinstance(doc, dict) else None
    return robot if isinstance(robot, str) else None


def duplicate_robots(files: Sequence[Path]) -> list[str]:
    """One message per robot that two or more of ``files`` hold, naming every one of
    them (their drift lines, named by the robot, could not be told apart)."""
    by_robot: dict[str, list[Path]] = {}
    for f in files:
        robot = _robot_of(f)
        if robot is not None:
            by_robot.setdefault(robot, []).append(f)
    return [
        f"the robot {robot!r} is in {len(paths)} reference files: "
        f"{', '.join(str(p) for p in paths)}; keep one file per robot (freeze another "
        "model under its own name with references update --name NAME)"
        for robot, paths in by_robot.items()
        if len(paths) > 1
    ]


# ------------------------------------------------------------------ the folder --
#: Folders an installer puts packages in: never a default references folder.
_INSTALL_DIRS = frozenset({"site-packages", "dist-packages"})


def _package_dir() -> Path:
    """The folder of the mtr_dyn package (a function, so that tests can move it)."""
    return Path(__file__).resolve().parents[2]  # mtr_dyn/, above validation/references/


def _installed(path: Path) -> bool:
    return any(part in _INSTALL_DIRS for part in path.resolve().parts)


def _holds_references(folder: Path) -> bool:
    """Whether ``folder`` has a file that is a reference file (by its format marker)."""
    if not folder.is_dir():
        return False
    for f in sorted(folder.glob("*.json")):
        try:
            check_marker(json.loads(f.read_text(encoding="utf-8")), f)
        except (OSError, ValueError, RecursionError, ReferenceFileError):
            continue
        return True
    return False


def _is_checkout(root: Path, package_dir: Path) -> bool:
    """``root`` is mtr_dyn's source checkout: a pyproject.toml naming mtr_dyn beside the
    package folder."""
    try:
        meta = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    except (OSError, ValueError):  # TOMLDecodeError and UnicodeDecodeError are ValueErrors
        return False
    project = meta.get("project")
    name = project.get("name") if isinstance(project, dict) else None
    canonical = str(name).lower().replace("-", "_").replace(".", "_")
    return canonical == "mtr_dyn" and package_dir.name == "mtr_dyn" and package_dir.is_dir()


def find_references_dir(
    cwd: str | Path | None = None, package_dir: str | Path | None = None
) -> Path:
    """The default references folder (used when ``--dir`` is not given).

    ``cwd/references`` if it holds reference files; else the ``references/`` folder of
    the source checkout the package runs from (``package_dir/../pyproject.toml`` names
    mtr_dyn). Never a folder inside site-packages: an installed package has none.

    Raises:
        ReferenceFileError: neither applies.
    """
    here = Path.cwd() if cwd is None else Path(cwd)
    pkg = _package_dir() if package_dir is None else Path(package_dir)
    local = here / "references"
    if not _installed(local) and _holds_references(local):
        return local
    root = pkg.parent
    if not _installed(root) and _is_checkout(root, pkg):
        return root / "references"
    raise ReferenceFileError(
        "no references folder found: pass --dir DIR (the references/ folder of the mtr_dyn "
        f"checkout); {local} holds no reference files and {pkg} is not in a source checkout"
    )


def check_update_names(names: Sequence[str]) -> None:
    """Every name is a robot of example-robot-data with a URDF (else UnknownRobotError)."""
    from mtr_dyn.io.registry import RobotDataMissingError, UnknownRobotError

    standard = _standard_names()
    if standard is None:
        raise RobotDataMissingError(
            "references update needs example-robot-data: install the engines extra"
        )
    for name in names:
        if name not in standard:
            raise UnknownRobotError(
                f"unknown robot {name!r}: not a robot of example-robot-data (mtr-dyn robots "
                f"--names lists them){_suggestion(name, list(standard))}"
            )
        if not standard[name]:
            raise UnknownRobotError(f"robot {name!r} has no URDF (SDF only): no reference")


def check_writable_folder(d: Path) -> None:
    """``d`` is a writable folder, or can be created as one (its parent exists)."""
    if d.exists() and not d.is_dir():
        raise ReferenceFileError("not a folder; expected the references folder", file=d)
    target = d if d.is_dir() else d.parent
    if not target.is_dir():
        raise ReferenceFileError(
            f"the folder {target} does not exist; create it or pass another --dir", file=d
        )
    if not os.access(target, os.W_OK | os.X_OK):
        raise ReferenceFileError(f"the folder {target} is not writable", file=d)


__all__ = [
    "check_update_names",
    "check_writable_folder",
    "duplicate_robots",
    "find_references_dir",
    "reference_files",
    "reference_path",
]
