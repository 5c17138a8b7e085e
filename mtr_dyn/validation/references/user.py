"""Frozen references of any model (a user's URDF or MJCF): ``refs/<name>.json``, the
name the model's own (``<robot name>``, ``<mujoco model>``; the file's stem when it has
none) as the row of ``mtr-dyn check`` on the file is named, or the one given (``--name``).

A file (``"format": 2``) holds the provenance (versions, the model file's path relative
to the file and its sha256, the SRDF's, seed, states), the per-body table of our model
(mass, com, inertia per body), our values and each installed engine's values (mass
matrix, bias forces, gravity, link Jacobians) at the seeded states, and optionally
named ``tolerances`` with a ``tolerance_reason``.

:func:`freeze` writes one file atomically; it never replaces values that differ
without ``force``. :func:`verify` recomputes and returns a :class:`DriftReport`.
"""

from __future__ import annotations

import datetime
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from mtr_dyn.atomic import write_text_atomic
from mtr_dyn.errors import MtrDynError
from mtr_dyn.validation.references.drift import (
    Drift,
    DriftReport,
    body_changes,
    relative_error,
    worst_place,
)
from mtr_dyn.validation.references.schema import REF_QUANTITIES, ReferenceFileError

if TYPE_CHECKING:
    from mtr_dyn.validation.implementations import Implementations

USER_FORMAT = 2
#: Same model, same engine version: values repeat to a few ulp; a re-freeze that moves
#: any value by more than this is a change that needs ``--force``.
SAME_VALUES_RTOL = 1e-12


@dataclass
class FreezeReport:
    """What :func:`freeze` did: ``written`` (False: unchanged, or refused without
    ``force``), the file, and the changes against the file that was there."""

    path: Path
    written: bool
    changes: list[Drift] = field(default_factory=list)
    refused: bool = False

    @property
    def exit_code(self) -> int:
        return 1 if self.refused else 0

    def text(self) -> str:
        if self.refused:
            lines = [f"REFUSED {self.path}: the values differ from the frozen ones "
                     "(pass --force to overwrite):"]
            return "\n".join(lines + [f"     {d}" for d in self.changes])
        if not self.written:
            return f"unchanged {self.path}"
        head = f"wrote {self.path}"
        return "\n".join([head] + [f"     replaced: {d}" for d in self.changes])


# ------------------------------------------------------------------ computation --
def _source(model: str | Path, srdf: str | Path | None, floating_base: bool,
            name: str | None = None) -> Any:
    """The source of a model file (the kind by its suffix, as :func:`load_model`), named
    ``name`` or by the model (:func:`~mtr_dyn.validation.sources.file_source`)."""
    from mtr_dyn.io.model_file import model_format
    from mtr_dyn.validation.sources import MJCF, URDF, file_source

    p = Path(model)
    if not p.is_file():
        raise ReferenceFileError("the model file does not exist", file=p)
    if name is not None and not name.strip():
        raise ReferenceFileError("the name is empty; expected the robot's name", file=p)
    if model_format(p) == "mjcf":
        return file_source(p, MJCF, name=name)
    return file_source(p, URDF, name=name, floating_base=floating_base, srdf=srdf)


def compact_bodies(robot: Any) -> list[dict[str, Any]]:
    """Our per-body table (:func:`validation.bodies.body_table`'s mtr_dyn column)."""
    from mtr_dyn.validation.bodies import body_table

    return [{"body": r["body"], **r["mtr_dyn"]} for r in body_table(robot, {}, None)]


def compute_values(
    src: Any,
    robot: Any,
    q: np.ndarray,
    v: np.ndarray,
    engines: Sequence[str] | None,
    implementations: Implementations | None = None,
) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, str]]:
    """Ours and each engine's frozen quantities at the states; (values, absent reasons).

    Engines are loaded as the check loads them (``loading.engines.load_reference``), by
    the loaders and with the evaluation of ``implementations`` (None: the real ones)."""
    from mtr_dyn.engines.messages import captured_engine_messages
    from mtr_dyn.validation import evaluate
    from mtr_dyn.validation.evaluate import jacobian_links
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.loading.engines import LoadRequest, load_reference, select_engines
    from mtr_dyn.validation.results import RobotResult

    impl = DEFAULT if implementations is None else implementations
    links = jacobian_links(robot)
    zeros = np.zeros_like(v)
    values = {"mtr_dyn": _subset(
        impl.evaluate_ours(robot, q, v, zeros, zeros, with_derivatives=False)
    )}
    res = RobotResult(src.name, src.source, robot.nq, robot.nv, "error", None)
    with captured_engine_messages() as messages:
        req = LoadRequest(src, robot, res, True, [], messages, conventions=impl.conventions)
        for name in select_engines(engines):
            eng = load_reference(name, req, impl.reference_loaders)
            if eng is None:
                continue
            try:
                values[name] = _subset(
                    evaluate.evaluate_engine(eng, links, q, v, zeros, zeros, False)
                )
            except (MtrDynError, ValueError, KeyError, RuntimeError) as exc:
                res.engines_absent[name] = f"{name} failed: {exc}"
    return values, dict(res.engines_absent)


def _subset(allv: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    return {k: np.asarray(allv[k], dtype=float) for k in REF_QUANTITIES}


def _rel_path(target: Path, base: Path) -> str:
    """``target`` relative to the reference folder (the pair moves together in git)."""
    try:
        return os.path.relpath(target.resolve(), base.resolve())
    except ValueError:  # another drive
        return str(target.resolve())


def build_document(
    model: str | Path,
    directory: str | Path,
    *,
    srdf: str | Path | None = None,
    floating_base: bool = False,
    samples: int = 4,
    seed: int = 0,
    engines: Sequence[str] | None = None,
    command: str = "",
    implementations: Implementations | None = None,
    name: str | None = None,
) -> dict[str, Any]:
    """The reference document of one model file (ours and the engines as
    ``implementations`` computes them; None: the real ones), its robot named ``name``
    (None: by the model)."""
    from mtr_dyn.validation.document import versions
    from mtr_dyn.validation.evaluate import jacobian_links
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.references.budget import fit_to_budget
    from mtr_dyn.validation.references.frozen import sha256_text
    from mtr_dyn.validation.sampling import robot_seed, sample_states

    impl = DEFAULT if implementations is None else implementations
    src = _source(model, srdf, floating_base, name)
    robot = impl.load_source_model(src)
    rseed = robot_seed(seed, src.name)
    q, v, _ = sample_states(robot, samples, rseed)
    values, absent = compute_values(src, robot, q, v, engines, impl)
    d = Path(directory)
    return fit_to_budget({  # leaf-link Jacobians, states cut to the size budget
        "format": USER_FORMAT,
        "robot": src.name,
        "provenance": {
            "versions": versions(),
            "model_kind": src.source,
            "model_file": _rel_path(Path(src.urdf_path), d),
            "model_sha256": sha256_text(src.urdf_path),
            "srdf_file": _rel_path(Path(src.srdf_path), d) if src.srdf_path else None,
            "srdf_sha256": sha256_text(src.srdf_path) if src.srdf_path else None,
            "seed": seed,
            "robot_seed": rseed,
            "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "command": command,
        },
        "layout": {
            "floating_base": src.floating_base,
            "nq": robot.nq,
            "nv": robot.nv,
            "dof_names": list(robot.dof_names),
            "jacobian_links": jacobian_links(robot),
        },
        "bodies": compact_bodies(robot),
        "states": {"q": q.tolist(), "v": v.tolist()},
        "values": {e: {k: val.tolist() for k, val in by.items()} for e, by in values.items()},
        "engines_absent": absent,
    }, robot)


# ------------------------------------------------------------------ comparison --
def compare_documents(
    old: Mapping[str, Any],
    now_values: Mapping[str, Mapping[str, Any]],
    now_bodies: Sequence[Mapping[str, Any]],
    now_sha: Mapping[str, str | None],
    tolerance: Any,
    now_versions: Mapping[str, str] | None = None,
) -> list[Drift]:
    """Drifts of recomputed values/bodies/hashes against a frozen document.

    ``tolerance(quantity) -> float``. A changed model file turns every moved value into
    a ``model_file`` drift at the body that changed; otherwise a moved engine value is
    an ``engine`` drift and a moved value of ours an ``ours`` drift."""
    robot, prov, lay = old["robot"], old["provenance"], old["layout"]
    drifts: list[Drift] = []
    changed_files = [
        (label, prov[key], now_sha[key])
        for label, key in (("model file", "model_sha256"), ("SRDF", "srdf_sha256"))
        if prov.get(key) != now_sha.get(key)
    ]
    body_where = None
    if changed_files:
        changes = body_changes(old.get("bodies", []), now_bodies)
        body_where = changes[0][0] if changes else None
        what = "; ".join(f"body {b}: {p} changed by {r:.3e} relative" for b, p, r in changes[:3])
        for label, was, now in changed_files:
            drifts.append(Drift(
                robot, "model_file", None, None, changes[0][2] if changes else None,
                body_where, f"the {label} changed (sha256 {str(now)[:12]}..., frozen "
                f"{str(was)[:12]}...); {what or 'no body mass, com or inertia changed'}",
            ))
    old_versions = prov.get("versions", {})
    for engine, by_q in now_values.items():
        stored_by_q = old["values"].get(engine)
        if stored_by_q is None:
            continue
        for quantity, now in by_q.items():
            stored = np.asarray(stored_by_q[quantity], dtype=float)
            err = relative_error(stored, np.asarray(now, dtype=float))
            tol = tolerance(quantity)
            if err <= tol:
                continue
            place = worst_place(quantity, stored, now, lay["dof_names"], lay["jacobian_links"])
            if changed_files:
                drifts.append(Drift(robot, "model_file", engine, quantity, err,
                                    body_where or place,
                                    f"follows the model file change; worst entry {place} "
                                    f"(tolerance {tol:.0e})"))
                continue
            kind = "ours" if engine == "mtr_dyn" else "engine"
            ver = ""
            if now_versions and engine in now_versions and engine != "mtr_dyn":
                was = old_versions.get(engine)
                if was != now_versions[engine]:
                    ver = f"; {engine} {was} -> {now_versions[engine]}"
                else:
                    ver = f"; same {engine} version {was}"
            detail = (
                f"{engine} gives other values at the same model file (tolerance {tol:.0e}){ver}"
            )
            drifts.append(Drift(robot, kind, engine, quantity, err, place, detail))
    return drifts


def _tolerance_fn(doc: Mapping[str, Any], rtol: float | None):
    from mtr_dyn.validation.results import TOLERANCES

    own = doc.get("tolerances") or {}

    def tol(quantity: str) -> float:
        if quantity in own:
            return float(own[quantity])
        return float(rtol) if rtol is not None else TOLERANCES[quantity]

    return tol


# ------------------------------------------------------------------ public calls --
def load_user_reference(path: Path) -> dict[str, Any]:
    """A format-2 reference file, its structure checked (ReferenceFileError)."""
    from mtr_dyn.validation.references.frozen import load_json

    doc = load_json(path)
    if doc.get("format") != USER_FORMAT:
        raise ReferenceFileError(f"format is {doc.get('format')!r}, expected {USER_FORMAT}",
                                 file=path, key="format")
    for key in ("robot", "provenance", "layout", "states", "values"):
        if key not in doc:
            raise ReferenceFileError(f"missing; expected the {key} of a reference",
                                     file=path, key=key)
    for key in ("model_file", "model_sha256"):
        if key not in doc["provenance"]:
            raise ReferenceFileError("missing", file=path, key=f"provenance.{key}")
    tol = doc.get("tolerances")
    if tol is not None:
        from mtr_dyn.validation.results import TOLERANCES

        if not isinstance(tol, dict):
            raise ReferenceFileError("expected {quantity: positive number}", file=path,
                                     key="tolerances")
        bad = [k for k, val in tol.items() if not _positive(val) or k not in TOLERANCES]
        if bad:
            raise ReferenceFileError(
                f"expected {{quantity: positive number}}; bad entry {bad[:1]}",
                file=path, key="tolerances")
        if not isinstance(doc.get("tolerance_reason"), str) or not doc["tolerance_reason"]:
            raise ReferenceFileError("missing; own tolerances need a one-line reason",
                                     file=path, key="tolerance_reason")
    return doc


def _positive(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0


def verify_document(
    doc: Mapping[str, Any],
    path: Path,
    rtol: float | None,
    implementations: Implementations | None = None,
) -> list[Drift]:
    """Recompute one frozen model at its stored states and compare (drift list), with
    ``implementations`` (None: the real ones)."""
    from mtr_dyn.validation.document import versions
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.references.budget import stored_jacobian_rows
    from mtr_dyn.validation.references.frozen import sha256_text

    impl = DEFAULT if implementations is None else implementations

    prov, lay = doc["provenance"], doc["layout"]
    model = (path.parent / prov["model_file"]).resolve()
    if not model.is_file():
        raise ReferenceFileError(f"the model file {model} does not exist", file=path,
                                 key="provenance.model_file")
    srdf = (path.parent / prov["srdf_file"]).resolve() if prov.get("srdf_file") else None
    src = _source(model, srdf, bool(lay.get("floating_base")))
    src = type(src)(**{**src.__dict__, "name": doc["robot"]})
    robot = impl.load_source_model(src)
    if robot.nv != lay["nv"] or robot.nq != lay["nq"]:
        return [Drift(doc["robot"], "model_file", None, None, None, None,
                      f"the model now has nq {robot.nq}, nv {robot.nv}; frozen "
                      f"nq {lay['nq']}, nv {lay['nv']}")]
    q, v = np.asarray(doc["states"]["q"], float), np.asarray(doc["states"]["v"], float)
    engines = [e for e in doc["values"] if e != "mtr_dyn"]
    values, _ = compute_values(src, robot, q, v, engines, impl)
    values = stored_jacobian_rows(values, robot, lay["jacobian_links"])  # budget.py
    sha = {"model_sha256": sha256_text(model),
           "srdf_sha256": sha256_text(srdf) if srdf else None}
    drifts = compare_documents(doc, values, compact_bodies(robot), sha,
                               _tolerance_fn(doc, rtol), versions())
    for engine in engines:
        if engine not in values:
            drifts.append(Drift(doc["robot"], "engine", engine, None, None, None,
                                f"{engine} gave no values now (it did when frozen)"))
    return drifts


def verify(directory: str | Path, *, rtol: float | None = None,
           robots: Sequence[str] | None = None,
           implementations: Implementations | None = None) -> DriftReport:
    """Verify every reference file of ``directory`` (format 2: any model; format 1: the
    built-in robots, verified as before and printed); returns the drift report.
    ``implementations``: what the format-2 files are recomputed with (None: the real
    ours and engines; a test hands a drifted one)."""
    from mtr_dyn.validation.references import frozen as builtin
    from mtr_dyn.validation.references.dirs import duplicate_robots, reference_files

    report = DriftReport()
    if rtol is not None and not (isinstance(rtol, (int, float)) and rtol > 0):
        report.errors.append(f"--rtol is {rtol!r}, expected a positive number")
        return report
    try:
        files = reference_files(directory, robots)
    except ReferenceFileError as exc:
        report.errors.append(str(exc))
        return report
    report.errors += duplicate_robots(files)  # dirs.py: two files of one robot
    now = None
    for path in files:
        try:
            doc = builtin.load_json(path)
            if doc.get("format") == builtin.FORMAT:
                if now is None:
                    from mtr_dyn.validation.document import versions

                    now = versions()
                code, _ = builtin._verify_file(path, now)
                report.builtin_codes.append(code)
                report.robots.append(str(doc.get("robot", path.stem)))
                continue
            doc = load_user_reference(path)
            report.robots.append(doc["robot"])
            if doc.get("tolerances"):
                report.tolerances[doc["robot"]] = {"values": doc["tolerances"],
                                                   "reason": doc["tolerance_reason"]}
            report.drifts += verify_document(doc, path, rtol, implementations)
        except (MtrDynError, OSError, KeyError, TypeError, ValueError, AttributeError,
                IndexError) as exc:
            named = isinstance(exc, ReferenceFileError) and exc.file
            report.errors.append(str(exc) if named else f"{path}: {exc}")
    return report


def freeze(
    model: str | Path,
    directory: str | Path,
    *,
    srdf: str | Path | None = None,
    floating_base: bool = False,
    samples: int = 4,
    seed: int = 0,
    force: bool = False,
    rtol: float | None = None,
    engines: Sequence[str] | None = None,
    command: str = "",
    implementations: Implementations | None = None,
    name: str | None = None,
) -> FreezeReport:
    """Freeze ``model`` into ``directory/<name>.json`` (atomic write), ``name`` the
    robot's (None: the model's own, ``<robot name>``/``<mujoco model>``, else the stem).

    An existing file with other values (beyond ``rtol``, default
    :data:`SAME_VALUES_RTOL`) or another model hash is replaced only with ``force``;
    the same values leave the file untouched. Own tolerances of the old file are kept.
    """
    from mtr_dyn.validation.references.budget import reference_text
    from mtr_dyn.validation.references.dirs import check_writable_folder, reference_path

    d = Path(directory)
    check_writable_folder(d)
    doc = build_document(model, d, srdf=srdf, floating_base=floating_base, samples=samples,
                         seed=seed, engines=engines, command=command,
                         implementations=implementations, name=name)
    path = reference_path(d, doc["robot"])
    changes: list[Drift] = []
    if path.exists():
        old = load_user_reference(path)
        for key in ("tolerances", "tolerance_reason"):
            if key in old:
                doc[key] = old[key]
        tol = SAME_VALUES_RTOL if rtol is None else float(rtol)
        same_states = old["states"] == doc["states"]
        sha = {k: doc["provenance"][k] for k in ("model_sha256", "srdf_sha256")}
        changes = compare_documents(old, doc["values"], doc["bodies"], sha, lambda _q: tol)
        if not same_states:
            changes.append(Drift(doc["robot"], "model_file", None, None, None, None,
                                 "the states differ (another seed or sample count)"))
        added = sorted(set(doc["values"]) - set(old["values"]))
        if added:
            changes.append(Drift(doc["robot"], "engine", ",".join(added), None, None, None,
                                 "engines frozen now that were absent before"))
        if not changes:
            return FreezeReport(path, False)
        if not force:
            return FreezeReport(path, False, changes, refused=True)
    d.mkdir(exist_ok=True)
    write_text_atomic(path, reference_text(doc))  # budget.py: rows of numbers on one line
    return FreezeReport(path, True, changes)


__all__ = ["USER_FORMAT", "FreezeReport", "build_document", "freeze", "verify"]
