"""Frozen engine values for regression: ``references/<robot>.json``.

For each robot of the CI subset, a few seeded states and the values Pinocchio and
MuJoCo gave there (mass matrix, bias forces, gravity and the stacked link Jacobians,
all in the mtr_dyn layout), with the provenance needed to tell *why* a value moved:
engine and package versions, the sha256 of the URDF and SRDF text, seed, date and
the command that wrote the file.

* :func:`update` recomputes and rewrites the files, each atomically (temporary file
  and rename): an interrupted update leaves every old file intact.
* :func:`verify` checks each file's structure (:mod:`mtr_dyn.validation.references.schema`),
  recomputes with the installed engines and reports what moved.
* :func:`check_ours_against` compares *our* formulas with the stored engine values;
  it needs neither Pinocchio nor MuJoCo (only the URDF files of example-robot-data).

Exit codes of :func:`verify` (and of ``mtr-dyn references verify``):

* 0: every file verified and nothing moved;
* 1: a value moved, a URDF or SRDF changed, or a reference file is damaged (a key
  missing, of the wrong type or shape, a non-finite number) or does not match its
  robot (named after another robot, a layout the URDF no longer gives);
* 2: a file that is not a reference file at all (not JSON, not a JSON object, no
  ``"format": 1``); and, raised as :class:`ReferenceFileError` (the CLI turns it into
  exit 2 with one line): an unknown ``--robot``, a folder without reference files,
  no folder found.

Every file is verified even when one fails; the exit code is the worst of them.

The folder, when ``--dir`` is not given (:func:`.dirs.find_references_dir`):
``./references`` when the current folder has one holding reference files, else the
``references/`` folder of the source checkout mtr_dyn runs from. A package installed
into site-packages has no such folder, and none inside site-packages is ever chosen:
pass ``--dir``.
"""

from __future__ import annotations

import datetime
import hashlib
import importlib.metadata
import json
import shlex
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.atomic import write_text_atomic
from mtr_dyn.errors import MtrDynError
from mtr_dyn.validation.references.dirs import (
    check_update_names,
    check_writable_folder,
    find_references_dir,
    reference_files,
    reference_path,
)
from mtr_dyn.validation.references.schema import (
    FORMAT,
    REF_ENGINES,
    REF_QUANTITIES,
    NotAReferenceError,
    ReferenceFileError,
    check_layout_matches,
    load_json,
    parse_json,
    validate_reference,
)

#: Robots whose references are kept in git: small arms to full humanoids, fixed and
#: floating bases, continuous joints, SRDF armature.
CI_ROBOTS: tuple[str, ...] = (
    "double_pendulum_continuous",
    "ur5",
    "panda",
    "kinova",
    "xarm7",
    "talos_arm",
    "solo12",
    "a1",
    "g1",
    "talos",
    "tiago_pro",
)
#: States per robot and the seed they are drawn from (per robot: crosscheck.robot_seed).
N_STATES = 4
SEED = 20240501
#: Same engine, same version, same inputs: the result is deterministic up to the order
#: of floating-point sums (SIMD width, BLAS kernel chosen for the CPU), which moves
#: values by a few ulp times the depth of the tree: ~1e-15 relative. 1e-12 leaves that
#: margin while any real change (a model, formula or convention) shows at 1e-9 or more.
ENGINE_RTOL = 1e-12
#: Ours against the stored engine values: the cross-check's agreement threshold.
OURS_RTOL = 1e-10
#: Floor of the relative-error denominator, as a fraction of the largest norm of that
#: quantity over the stored states (see crosscheck's module docstring).
REL_FLOOR_FRACTION = 1e-3
_ERD_DIST = "example-robot-data"


@dataclass(frozen=True)
class Moved:
    """One stored quantity that differs from a recomputed one."""

    robot: str
    quantity: str
    engine: str
    max_rel: float
    tolerance: float

    def __str__(self) -> str:
        return (
            f"{self.robot}: {self.quantity} from {self.engine} moved by {self.max_rel:.3e} "
            f"relative (tolerance {self.tolerance:.0e})"
        )


# ------------------------------------------------------------------ file helpers --
def sha256_text(path: str | Path) -> str:
    """sha256 of a file's bytes, hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _erd_relative(path: str | Path) -> str | None:
    """The file's path inside the example-robot-data distribution, if it is one of its."""
    target = Path(path).resolve()
    try:
        dist = importlib.metadata.distribution(_ERD_DIST)
    except importlib.metadata.PackageNotFoundError:
        return None
    for f in dist.files or ():
        if f.name == target.name and Path(dist.locate_file(f)).resolve() == target:
            return str(f)
    return None


def resolve_data_file(rel: str) -> Path:
    """An example-robot-data file from its path inside the distribution (no import of
    example_robot_data, which would import Pinocchio)."""
    try:
        dist = importlib.metadata.distribution(_ERD_DIST)
    except importlib.metadata.PackageNotFoundError as exc:
        raise ReferenceFileError(
            f"{rel}: the package {_ERD_DIST} is not installed; install the engines extra"
        ) from exc
    path = Path(dist.locate_file(rel))
    if not path.is_file():
        raise ReferenceFileError(f"{rel}: not found in the installed {_ERD_DIST} ({path})")
    return path


def _dumps(obj: Any, indent: int = 0) -> str:
    """JSON with one matrix row per line and floats in repr precision (round-trips)."""
    pad = " " * indent
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = [f'{pad} {json.dumps(k)}: {_dumps(v, indent + 1)}' for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list) and obj and all(isinstance(x, list) for x in obj):
        rows = [f"{pad} {_dumps(x, indent + 1)}" for x in obj]
        return "[\n" + ",\n".join(rows) + "\n" + pad + "]"
    return json.dumps(obj, allow_nan=False, separators=(",", ":"))


def load_reference(path: str | Path) -> dict[str, Any]:
    """Read and validate one reference file (:func:`.schema.validate_reference`).

    Raises:
        NotAReferenceError: not UTF-8, not JSON, or not a reference file at all.
        ReferenceFileError: unreadable, or damaged (names the key path).
    """
    return validate_reference(parse_json(path), Path(path))


# ------------------------------------------------------------------ computation --
def _engine_values(src: Any, robot: Any, q: np.ndarray, v: np.ndarray) -> dict[str, Any]:
    """Pinocchio's and MuJoCo's values at the states, in our layout."""
    from mtr_dyn import engines
    from mtr_dyn.validation import evaluate_engine, jacobian_links

    srdf = src.srdf_path if src.use_srdf_armature else None
    links = jacobian_links(robot)
    zeros = np.zeros_like(v)
    from mtr_dyn.engines.messages import captured_engine_messages, message_counts, speaker

    out: dict[str, Any] = {}
    # Engine messages (MuJoCo's warnings, native output) are counted, never printed raw.
    with captured_engine_messages() as messages:
        for engine in REF_ENGINES:
            eng = getattr(engines, f"load_{engine}")(
                src.urdf_path,
                floating_base=src.floating_base,
                srdf_path=srdf,
                joint_names=robot.joint_names,
            )
            vals = _evaluate_subset(evaluate_engine, eng, links, q, v, zeros)
            out[engine] = vals
    for channel, text, count in message_counts(messages):
        who = speaker(channel)
        print(f"     {src.name}: {who} {count}x: {text}")
    return out


def _evaluate_subset(evaluate_engine, eng, links, q, v, zeros) -> dict[str, np.ndarray]:
    # evaluate_engine computes every quantity; keep the frozen ones (no derivative
    # is frozen: see REF_QUANTITIES).
    allv = evaluate_engine(eng, links, q, v, zeros, zeros, with_derivatives=False)
    return {k: allv[k] for k in REF_QUANTITIES}


def _our_values(robot: Any, q: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
    from mtr_dyn.validation import evaluate_ours

    zeros = np.zeros_like(v)
    allv = evaluate_ours(robot, q, v, zeros, zeros, with_derivatives=False)
    return {k: allv[k] for k in REF_QUANTITIES}


def relative_error(x: np.ndarray, y: np.ndarray) -> float:
    """Largest norm-wise relative error over states (Frobenius/2-norm per state)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.shape != y.shape:
        return float("inf")
    n = x.shape[0]
    xs, ys = x.reshape(n, -1), y.reshape(n, -1)
    diff = np.linalg.norm(xs - ys, axis=1)
    scale = np.maximum(np.linalg.norm(xs, axis=1), np.linalg.norm(ys, axis=1))
    floor = max(REL_FLOOR_FRACTION * float(np.max(scale, initial=0.0)), 1e-300)
    return float(np.max(diff / np.maximum(scale, floor), initial=0.0))


def build_reference(name: str, command: str = "") -> dict[str, Any]:
    """Compute the reference document of one standard robot (needs the engines)."""
    from mtr_dyn.validation import (
        jacobian_links,
        load_source_model,
        robot_seed,
        sample_states,
        standard_sources,
        versions,
    )

    (src,) = standard_sources([name])
    robot = load_source_model(src)
    seed = robot_seed(SEED, name)
    q, v, _ = sample_states(robot, N_STATES, seed)
    values = _engine_values(src, robot, q, v)
    urdf_rel = _erd_relative(src.urdf_path)
    srdf_rel = _erd_relative(src.srdf_path) if src.srdf_path else None
    return {
        "format": FORMAT,
        "robot": name,
        "provenance": {
            "versions": versions(),
            "urdf_file": urdf_rel or src.urdf_path,
            "urdf_sha256": sha256_text(src.urdf_path),
            "srdf_file": srdf_rel or src.srdf_path,
            "srdf_sha256": sha256_text(src.srdf_path) if src.srdf_path else None,
            "seed": SEED,
            "robot_seed": seed,
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "command": command,
        },
        "layout": {
            "floating_base": src.floating_base,
            "use_srdf_armature": bool(src.srdf_path and src.use_srdf_armature),
            "nq": robot.nq,
            "nv": robot.nv,
            "joint_names": list(robot.joint_names),
            "dof_names": list(robot.dof_names),
            "jacobian_links": jacobian_links(robot),
            "jacobian_rows": "per link: 6 rows, linear then angular, world-aligned axes, "
            "at the link frame origin",
        },
        "states": {"q": q.tolist(), "v": v.tolist()},
        "values": {e: {k: values[e][k].tolist() for k in REF_QUANTITIES} for e in REF_ENGINES},
    }


def _command() -> str:
    return "mtr-dyn " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def update(directory: str | Path, robots: Sequence[str] | None = None) -> int:
    """Rewrite ``directory/<robot>.json`` for ``robots`` (default :data:`CI_ROBOTS`).

    The names and the folder are checked first (ReferenceFileError / UnknownRobotError);
    every document is computed before the first file is replaced, and each file is
    replaced atomically: an interrupted or failing update leaves the old files intact.
    Only the last folder of ``directory`` is created.
    """
    d = Path(directory)
    names = list(dict.fromkeys(robots or CI_ROBOTS))
    check_update_names(names)
    check_writable_folder(d)
    command = _command()
    docs = {name: build_reference(name, command) for name in names}
    d.mkdir(exist_ok=True)
    for name, doc in docs.items():
        path = reference_path(d, name)
        write_text_atomic(path, _dumps(doc) + "\n")
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


def _stored_source(doc: dict[str, Any]) -> tuple[Any, list[str]]:
    """The RobotSource of a reference file from the installed data, and hash problems."""
    from mtr_dyn.validation import RobotSource

    prov, lay = doc["provenance"], doc["layout"]
    urdf = resolve_data_file(prov["urdf_file"])
    srdf = resolve_data_file(prov["srdf_file"]) if prov.get("srdf_file") else None
    problems = []
    for label, path, key in (("URDF", urdf, "urdf_sha256"), ("SRDF", srdf, "srdf_sha256")):
        if path is not None and sha256_text(path) != prov[key]:
            problems.append(
                f"{doc['robot']}: the {label} {path} changed: sha256 {sha256_text(path)}, "
                f"the reference was made from {prov[key]}"
            )
    src = RobotSource(
        doc["robot"],
        str(urdf),
        bool(lay["floating_base"]),
        str(srdf) if srdf else None,
        bool(lay["use_srdf_armature"]),
    )
    return src, problems


def _load_stored_robot(doc: dict[str, Any], path: Path) -> tuple[Any, Any, list[str]]:
    """Source, our model and problems of a validated reference file; the layout must
    match the robot the stored URDF gives (ReferenceFileError otherwise)."""
    from mtr_dyn.validation import jacobian_links, load_source_model

    src, problems = _stored_source(doc)
    robot = load_source_model(src)
    problems += check_layout_matches(path, doc["layout"], robot, jacobian_links(robot))
    return src, robot, problems


def _check_standard_layout(doc: dict[str, Any], path: Path) -> None:
    """The stored base and armature flags are those of the robot in example-robot-data."""
    from mtr_dyn.io.registry import UnknownRobotError
    from mtr_dyn.validation import standard_sources

    try:
        (src,) = standard_sources([doc["robot"]])
    except UnknownRobotError:
        raise ReferenceFileError(
            f"is {doc['robot']!r}, not a robot of example-robot-data", file=path, key="robot"
        ) from None
    lay = doc["layout"]
    want = {
        "floating_base": src.floating_base,
        "use_srdf_armature": bool(src.srdf_path and src.use_srdf_armature),
    }
    for key, value in want.items():
        if lay[key] != value:
            raise ReferenceFileError(
                f"is {json.dumps(lay[key])}, but {doc['robot']} of example-robot-data has "
                f"{key} = {json.dumps(value)}",
                file=path,
                key=f"layout.{key}",
            )


def compare_values(
    name: str,
    stored: dict[str, Any],
    computed: dict[str, dict[str, np.ndarray]],
    rtol: float,
) -> tuple[list[Moved], list[Moved]]:
    """(all comparisons, those above ``rtol``) of stored vs computed, per engine/quantity."""
    rows = []
    for engine, by_q in computed.items():
        for quantity, value in by_q.items():
            ref = stored.get(engine, {}).get(quantity)
            err = float("inf") if ref is None else relative_error(value, np.asarray(ref))
            rows.append(Moved(name, quantity, engine, err, rtol))
    return rows, [r for r in rows if not r.max_rel <= rtol]


def _verify_file(path: Path, now: dict[str, str]) -> tuple[int, str | None]:
    """Verify one file, printing its lines; (exit code, robot to rewrite if it moved)."""
    try:
        doc = load_reference(path)
        _check_standard_layout(doc, path)
        src, robot, problems = _load_stored_robot(doc, path)
        q, v = np.asarray(doc["states"]["q"]), np.asarray(doc["states"]["v"])
        computed = _engine_values(src, robot, q, v)
    except ReferenceFileError as exc:
        print(f"FAIL {exc}" if exc.file else f"FAIL {path}: {exc}")
        return (2 if isinstance(exc, NotAReferenceError) else 1), None
    except (MtrDynError, KeyError, ValueError, RuntimeError) as exc:
        print(f"FAIL {path}: {type(exc).__name__}: {exc}")
        return 1, None
    _, moved = compare_values(doc["robot"], doc["values"], computed, ENGINE_RTOL)
    old = doc["provenance"]["versions"]
    changed = [f"{k} {old.get(k)} -> {now[k]}" for k in now if old.get(k) != now[k]]
    status = "FAIL" if moved or problems else "ok"
    note = f" (versions changed: {', '.join(changed)})" if changed else ""
    print(f"{status:4s} {doc['robot']}{note}")
    for p in problems:
        print(f"     {p}")
    for m in moved:
        print(f"     {m}")
    return (1, doc["robot"]) if moved or problems else (0, None)


def verify(directory: str | Path, robots: Sequence[str] | None = None) -> int:
    """Check each file's structure, recompute with the engines and compare.

    Prints one line per file and one per moved quantity, goes on after a failing file,
    and returns the worst exit code (module docstring): 0 nothing moved, 1 a value or
    file moved or a file is damaged, 2 a file is not a reference file at all.

    Raises:
        ReferenceFileError: no such folder, no reference files, a robot without a file.
    """
    from mtr_dyn.validation import versions

    d = Path(directory)
    files = reference_files(d, robots)
    now = versions()
    results = [_verify_file(path, now) for path in files]
    codes = [code for code, _ in results]
    moved = [name for _, name in results if name]
    advice = ""
    if moved:
        again = " ".join(f"--robot {shlex.quote(n)}" for n in moved)
        advice = (
            "; if the change is intended: mtr-dyn references update "
            f"--dir {shlex.quote(str(d))} {again}"
        )
    if codes.count(1) > len(moved):
        advice += "; a damaged file: restore it from git, or rewrite it with references update"
    if 2 in codes:
        advice += "; a file that is not a reference file: move it out of the folder"
    bad = sum(code > 0 for code in codes)
    print(f"# {len(files)} reference files in {d}, {bad} with problems{advice}")
    return max(codes, default=0)


def check_ours_against(
    directory: str | Path, robots: Sequence[str] | None = None, rtol: float = OURS_RTOL
) -> list[tuple[list[Moved], list[str]]]:
    """Our formulas vs the stored engine values; no engine needed.

    Returns, per reference file: (every comparison as :class:`Moved` rows with the
    relative error, problems such as a changed URDF hash).
    """
    out = []
    for path in reference_files(directory, robots):
        doc = load_reference(path)
        _, robot, problems = _load_stored_robot(doc, path)
        q, v = np.asarray(doc["states"]["q"]), np.asarray(doc["states"]["v"])
        ours = _our_values(robot, q, v)
        rows, _ = compare_values(
            doc["robot"], doc["values"], {e: ours for e in REF_ENGINES}, rtol
        )
        out.append((rows, problems))
    return out


__all__ = [
    "CI_ROBOTS",
    "ENGINE_RTOL",
    "OURS_RTOL",
    "Moved",
    "NotAReferenceError",
    "ReferenceFileError",
    "build_reference",
    "check_ours_against",
    "compare_values",
    "find_references_dir",
    "load_json",
    "load_reference",
    "update",
    "verify",
]
