"""``check --bundle DIR``: per catalogued defect, a folder ``DIR/<defect id>/`` holding the
minimised model, ``reproduce.py`` and ``README.md``.

The predicate of the minimiser is the reproducer itself: each candidate model is written
beside it in a scratch folder and ``python -I reproduce.py`` runs in a child process
(isolated: no ``PYTHONPATH``, so it cannot reach this package), the defect persisting
where it exits 1. Only the engines the reproducer imports run, and an engine that aborts
ends only the child. The files are written atomically.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from mtr_dyn.atomic import write_text_atomic
from mtr_dyn.validation.defects.minimise import (
    URDF_DECORATIONS,
    Minimised,
    body_count,
    minimise,
    without,
)
from mtr_dyn.validation.defects.reproducer import (
    TEMPLATES,
    engines_of,
    readme_text,
    reproducer_script,
)

#: Seconds one reproducer run may take before it counts as "the defect does not show"
#: (an engine import and one parse take about 1 s on the models measured).
RUN_SECONDS = 60.0
#: The exit code of a reproducer whose defect is present.
DEFECT_PRESENT = 1
#: The line a reproducer prints when the defect is present (with exit 1; a Python error
#: that escaped it would exit 1 too, without this line).
PRESENT_LINE = "DEFECT PRESENT"
_LOAD = re.compile(r"example_robot_data\.load\(('(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\")\)")
_JOINT = re.compile(r"joint ('(?:[^'\\]|\\.)*'|\"(?:[^\"\\]|\\.)*\") of body")


def model_file_name(fmt: str) -> str:
    """``model.urdf`` or ``model.xml`` (Drake tells MJCF by the ``.xml`` suffix)."""
    return "model.xml" if fmt == "mjcf" else "model.urdf"


def run_reproducer(folder: Path, timeout: float = RUN_SECONDS) -> tuple[int, str]:
    """(exit code, stdout) of ``folder/reproduce.py`` run isolated in ``folder``; exit -1
    when it ran out of time."""
    try:
        done = subprocess.run([sys.executable, "-I", "reproduce.py"], cwd=folder,
                              capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return -1, ""
    return done.returncode, done.stdout


def persists(script: str, fmt: str, scratch: Path) -> Callable[[str], bool]:
    """The minimiser's predicate: the reproducer exits 1 and says the defect is present,
    on the candidate model text."""
    (scratch / "reproduce.py").write_text(script, encoding="utf-8")

    def predicate(text: str) -> bool:
        (scratch / model_file_name(fmt)).write_text(text, encoding="utf-8")
        code, out = run_reproducer(scratch)
        return code == DEFECT_PRESENT and PRESENT_LINE in out

    return predicate


def target_of(defect: Mapping[str, Any], robot: str) -> str:
    """The link or joint the defect's reproducer measures on ``robot`` ('' for a
    whole-model quantity): the first body (a link), or the joint its first cause names."""
    spec = TEMPLATES[str(defect["reproducer"])]
    if spec.target == "link":
        return next(iter(defect["bodies"].get(robot) or []), "")
    if spec.target == "joint":
        found = _JOINT.search(str(defect["examples"].get(robot, "")))
        return str(ast.literal_eval(found.group(1))) if found else ""
    return ""


def loader_of(row: Mapping[str, Any]) -> str:
    """The name an as-loaded row gave ``example_robot_data.load`` (its loader finding)."""
    for f in row.get("findings") or ():
        found = _LOAD.search(str(f.get("detail", "")))
        if found:
            return str(ast.literal_eval(found.group(1)))
    return ""


def _shrunk(text: str, fmt: str, predicate: Callable[[str], bool], template: str,
            keep: list[str]) -> Minimised:
    """The minimised model; a loader's defect is not minimised (the loader reads its own
    file: the copy beside the reproducer only gives the expected value)."""
    if template != "loader_mass":
        return minimise(text, fmt, predicate, keep=keep)
    if not predicate(text):
        raise ValueError("the defect does not show on the model as given")
    n = body_count(ET.fromstring(text), fmt)
    return Minimised(text, n, n, calls=1, kept=["not minimised: the loader reads its own file"])


def keep_of(defect: Mapping[str, Any], robot: str, target: str) -> list[str]:
    """The names the minimiser keeps: the measured link or joint; for a whole-model mass,
    the defect's first body (Pinocchio names merged bodies ``a+b``: the first), so that
    the model keeps the body the defect was found on and does not drift to another
    cause of a mass difference (a dropped subtree's bodies)."""
    if target:
        return [target]
    if defect.get("reproducer") == "total_mass":
        first = next(iter(defect["bodies"].get(robot) or []), "")
        return [first.split("+")[0]] if first else []
    return []


def model_text(path: Path, fmt: str) -> str | None:
    """The model as one text that can travel alone: an MJCF file's ``<include>`` inlined
    (as our MJCF reader reads them); None for a file with a DTD (ElementTree would apply
    its attribute defaults, which MuJoCo ignores) or one our reader refuses."""
    text = path.read_text(encoding="utf-8", errors="replace")
    if "<!DOCTYPE" in text:
        return None
    if fmt != "mjcf" or "<include" not in text:
        return text
    from mtr_dyn.errors import MtrDynError
    from mtr_dyn.io.mjcf.defaults import Files, expand_includes

    try:
        root = ET.fromstring(text)
        files = Files(str(path))
        files.mark(root, str(path))
        files.included.add(str(path.resolve()))  # a model including itself: refused
        expand_includes(root, path.parent, files)
    except (MtrDynError, OSError, ET.ParseError):
        return None
    return ET.tostring(root, encoding="unicode")


def _candidate(defect: Mapping[str, Any], rows: Mapping[str, Mapping[str, Any]],
               fmt: str) -> tuple[str, str] | None:
    """The first robot of the defect whose model can be copied alone: (robot, text)."""
    for robot in defect["robots"]:
        path = (rows.get(robot) or {}).get("urdf_path")
        if not path or not Path(path).is_file():
            continue
        text = model_text(Path(path), fmt)
        if text is not None:
            return robot, text
    return None


def bundle_defect(defect: Mapping[str, Any], rows: Mapping[str, Mapping[str, Any]],
                  out: Path, versions: Mapping[str, str]) -> dict[str, Any]:
    """Write ``out/<id>/`` for one defect; returns what was done: ``id``, ``robot``,
    ``bodies_before``, ``bodies_after``, ``exit`` and ``output`` of the reproducer on
    the minimised model, ``folder``; or ``skipped`` with the reason."""
    did: dict[str, Any] = {"id": defect["id"]}
    template, fmt = defect.get("reproducer"), defect.get("format")
    if template is None or fmt is None:
        return {**did, "skipped": "no reproducer template for this kind"}
    picked = _candidate(defect, rows, str(fmt))
    if picked is None:
        return {**did, "skipped": "no robot of this defect has a model file that can be "
                "copied alone (a DTD, an include our reader refuses, or no file)"}
    robot, text = picked
    target = target_of(defect, robot)
    script = reproducer_script(str(template), str(defect["engine"]), model_file_name(fmt),
                               target, str(defect["summary"]), versions,
                               loader=loader_of(rows.get(robot) or {}))
    with tempfile.TemporaryDirectory(prefix="mtr_dyn-bundle-") as tmp:
        predicate = persists(script, str(fmt), Path(tmp))
        try:
            if fmt == "urdf":  # meshes need files that do not travel; no dynamics in them
                text = without(text, URDF_DECORATIONS)
            result = _shrunk(text, str(fmt), predicate, str(template),
                             keep_of(defect, robot, target))
        except ValueError as exc:
            return {**did, "robot": robot, "skipped": f"{exc} (a copy of its file)"}
        predicate(result.text)
        code, output = run_reproducer(Path(tmp))
    folder = out / str(defect["id"])
    folder.mkdir(exist_ok=True)
    write_text_atomic(folder / model_file_name(str(fmt)), result.text)
    write_text_atomic(folder / "reproduce.py", script)
    engines = engines_of(str(template), str(defect["engine"]))
    write_text_atomic(folder / "README.md", readme_text(
        defect, str(template), target, result.bodies_after, robot, output, versions,
        engines))
    return {**did, "robot": robot, "bodies_before": result.bodies_before,
            "bodies_after": result.bodies_after, "runs": result.calls, "exit": code,
            "output": output, "folder": str(folder), "steps": result.kept}


def write_bundle(doc: Mapping[str, Any], out: str | Path,
                 only: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """One folder per defect of ``doc["defects"]`` (``only``: these ids) under ``out``
    (an existing folder); returns :func:`bundle_defect`'s record of each."""
    rows = {str(r.get("name")): r for r in doc.get("robots") or ()}
    versions = doc.get("versions") or {}
    return [bundle_defect(d, rows, Path(out), versions) for d in doc.get("defects") or ()
            if only is None or d["id"] in only]


__all__ = ["DEFECT_PRESENT", "RUN_SECONDS", "bundle_defect", "model_file_name", "persists",
           "keep_of", "loader_of", "model_text", "run_reproducer", "target_of", "write_bundle"]
