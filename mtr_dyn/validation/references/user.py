"""Frozen references of any model (a user's URDF or MJCF): ``refs/<name>.json``, the
name the model's own (``<robot name>``, ``<mujoco model>``; the file's stem when it has
none) as the row of ``mtr-dyn check`` on the file is named, or the one given (``--name``).

A file (``"format": 3``) holds the provenance (versions, the model file's path relative
to the file and its sha256, the SRDF's, every other file the model read with its sha256
(``included_files``: MJCF ``<include>``s, attached models, meshes), the
``dynamics_sha256`` of the parsed model, whether ``--name`` was given, seed, states),
the parsed ``model`` itself (:func:`~mtr_dyn.model.canonical.canonical_model`), the
per-body table of our model (mass, com, inertia per body), our values and each
installed engine's values (mass matrix, bias forces, gravity, link Jacobians) at the
seeded states, why each other installed engine is absent, and optionally named
``tolerances`` with a ``tolerance_reason``.

:func:`freeze` writes one file atomically; it never replaces values that differ
without ``force``. :func:`verify` recomputes and returns a :class:`DriftReport`: the
dynamics hash decides "model changed" (then each changed element is named, by
:func:`~mtr_dyn.model.diff.model_differences` of the stored model against today's);
a file whose bytes changed but whose dynamics did not verifies clean with a note; the
file's own consistency is checked (:mod:`.integrity`). Format 2 files (no dynamics
hash) are verified as before, with a note saying how to re-freeze them.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import math
import os
from collections.abc import Callable, Mapping, Sequence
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
    grouped_lines,
    relative_error,
    worst_place,
)
from mtr_dyn.validation.references.schema import (
    REF_QUANTITIES,
    USER_FORMATS,
    ReferenceFileError,
)

if TYPE_CHECKING:
    from mtr_dyn.validation.implementations import Implementations

#: The format written; :data:`.schema.USER_FORMATS` are those read (2 and this one).
USER_FORMAT = USER_FORMATS[-1]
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
            return "\n".join(lines + [f"     {line}" for line in grouped_lines(self.changes)])
        if not self.written:
            return f"unchanged {self.path}"
        head = f"wrote {self.path}"
        return "\n".join([head] + [f"     replaced: {line}"
                                   for line in grouped_lines(self.changes)])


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


#: Why an installed engine that ``engines=`` left out has no values in the file.
NOT_SELECTED = "not selected when frozen (engines=...)"


def unfrozen_engines(values: Mapping[str, Any], absent: Mapping[str, str]) -> dict[str, str]:
    """Why each reference engine neither frozen nor already absent has no values: not
    installed (how to install it), or :data:`NOT_SELECTED`."""
    from mtr_dyn.validation.engine_selection import engine_missing
    from mtr_dyn.validation.results import REFERENCE_ENGINES

    return {e: engine_missing(e) or NOT_SELECTED for e in REFERENCE_ENGINES
            if e not in values and e not in absent}


def included_files(src: Any, directory: Path) -> list[dict[str, str]]:
    """``[{file, sha256}]`` of every file the model reads besides the main one (an MJCF
    file's includes, attached models and meshes: :func:`~mtr_dyn.io.mjcf.reader.
    model_files`; a URDF reads none that its dynamics depend on), paths relative to
    ``directory``, sorted."""
    from mtr_dyn.validation.references.frozen import sha256_text
    from mtr_dyn.validation.sources import MJCF

    if src.source != MJCF:
        return []
    from mtr_dyn.io.mjcf.reader import model_files

    return [{"file": _rel_path(f, directory), "sha256": sha256_text(f)}
            for f in model_files(src.urdf_path)]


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
    from mtr_dyn.model.canonical import canonical_model, dynamics_sha256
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
    absent = {**absent, **unfrozen_engines(values, absent)}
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
            "dynamics_sha256": dynamics_sha256(robot),
            "included_files": included_files(src, d),
            "name_given": name is not None,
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
        "model": canonical_model(robot),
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


# ------------------------------------------------------- format 3: the dynamics --
def difference_line(d: Any) -> str:
    """One changed element, frozen -> now: ``joint 'j3' origin_translation changed by
    5.000e-03 m (frozen [1, 0, 0], now [1.005, 0, 0])`` (names as ``repr``: no control
    character of a file reaches the terminal)."""
    what = f"{d.element} {d.name!r}" if d.element != "model" else "model"
    by = "changed" if d.amount is None else f"changed by {d.amount:.3e} {d.unit}"
    return f"{what} {d.field} {by} (frozen {_short_value(d.a)}, now {_short_value(d.b)})"


def _short_value(value: Any, limit: int = 120) -> str:
    """A JSON value on one line: numbers to 10 significant digits (a 6-digit export's
    two sides do not print alike), cut at ``limit``."""
    if isinstance(value, float):
        text = f"{value:.10g}"
    elif isinstance(value, list):
        text = "[" + ", ".join(_short_value(x, limit) for x in value) + "]"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _file_changes(doc: Mapping[str, Any], path: Path, src: Any) -> list[str]:
    """What changed in the bytes of the files read: the model file, the SRDF, each
    included file (changed, gone, or new), as sentences."""
    from mtr_dyn.validation.references.frozen import sha256_text

    prov = doc["provenance"]
    out = []
    now = sha256_text(src.urdf_path)
    if now != prov["model_sha256"]:
        out.append(f"the model file's bytes changed (sha256 {now[:12]}..., frozen "
                   f"{str(prov['model_sha256'])[:12]}...)")
    if src.srdf_path and sha256_text(src.srdf_path) != prov.get("srdf_sha256"):
        out.append("the SRDF's bytes changed (sha256 "
                   f"{sha256_text(src.srdf_path)[:12]}..., frozen "
                   f"{str(prov.get('srdf_sha256'))[:12]}...)")
    stored = {f["file"]: f["sha256"] for f in prov.get("included_files") or []}
    current = {f["file"]: f["sha256"] for f in included_files(src, path.parent)}
    for name in sorted(set(stored) | set(current)):
        if name not in current:
            out.append(f"the included file {name!r} is no longer read")
        elif name not in stored:
            out.append(f"the model now reads the file {name!r}, not read when frozen")
        elif stored[name] != current[name]:
            out.append(f"the bytes of the included file {name!r} changed (sha256 "
                       f"{current[name][:12]}..., frozen {stored[name][:12]}...)")
    return out


def _stored_model(doc: Mapping[str, Any]) -> tuple[Any, list[Drift]]:
    """The stored ``model`` rebuilt, and the FAILs of its key or its hash."""
    from mtr_dyn.errors import ModelError
    from mtr_dyn.model.canonical import dynamics_sha256, robot_from_canonical

    robot = doc["robot"]
    try:
        model = robot_from_canonical(doc["model"], name=robot)
    except (ModelError, TypeError, KeyError, ValueError, IndexError) as exc:
        return None, [Drift(robot, "reference_file", None, None, None, "model",
                            f"does not rebuild a model: {exc}")]
    want = doc["provenance"]["dynamics_sha256"]
    if dynamics_sha256(model) != want:
        return model, [Drift(robot, "reference_file", None, None, None,
                             "provenance.dynamics_sha256",
                             f"is {str(want)[:12]}..., but the stored model hashes to "
                             f"{dynamics_sha256(model)[:12]}...: the model or the hash "
                             "was edited")]
    return model, []


def _value_drifts(doc: Mapping[str, Any], now_values: Mapping[str, Mapping[str, Any]],
                  tolerance: Callable[[str], float], model_changed: bool,
                  dynamics: str) -> list[Drift]:
    """Each stored quantity that moved beyond its tolerance: ``model_file`` (it follows
    the model change), else ``ours`` or ``engine`` (same model); details without the
    engine's name, so that alike drifts group across engines."""
    robot, lay = doc["robot"], doc["layout"]
    out = []
    for engine, by_q in now_values.items():
        stored_by_q = doc["values"].get(engine) or {}
        for quantity, now in by_q.items():
            if quantity not in stored_by_q:
                continue
            stored = np.asarray(stored_by_q[quantity], dtype=float)
            err = relative_error(stored, np.asarray(now, dtype=float))
            tol = tolerance(quantity)
            if err <= tol:
                continue
            place = worst_place(quantity, stored, now, lay["dof_names"], lay["jacobian_links"])
            if model_changed:
                kind, detail = "model_file", f"follows the model change (tolerance {tol:.0e})"
            else:
                kind = "ours" if engine == "mtr_dyn" else "engine"
                detail = (f"other values at the same model (dynamics sha256 "
                          f"{dynamics[:12]}...; tolerance {tol:.0e})")
            out.append(Drift(robot, kind, engine, quantity, err, place, detail))
    return out


@dataclass
class Verified:
    """One file's outcome: drifts, model differences (JSON), notes."""

    drifts: list[Drift] = field(default_factory=list)
    differences: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _missing_model(doc: Mapping[str, Any], path: Path) -> Drift | None:
    """The one drift of a model file that is gone (None: it is there)."""
    model = (path.parent / doc["provenance"]["model_file"]).resolve()
    if model.is_file():
        return None
    return Drift(doc["robot"], "model_file", None, None, None, "provenance.model_file",
                 f"the model file {model} does not exist: nothing to verify against")


def _stored_integrity(doc: Mapping[str, Any]) -> tuple[Any, list[Drift]]:
    """The stored model (None: it does not rebuild) and the FAILs of the file against
    it and the installed versions: values present, hash, body table, layout."""
    from mtr_dyn.validation.document import versions
    from mtr_dyn.validation.evaluate import jacobian_links
    from mtr_dyn.validation.references import integrity
    from mtr_dyn.validation.references.budget import robot_leaf_links

    robot = doc["robot"]
    fails = integrity.values_present(robot, doc["values"])
    stored, bad = _stored_model(doc)
    fails += bad
    if stored is not None:
        fails += integrity.bodies_match(robot, doc.get("bodies") or [], compact_bodies(stored))
        # a format-3 file stores the Jacobians of the leaf links (budget.py)
        links = robot_leaf_links(stored, jacobian_links(stored))
        fails += integrity.layout_matches(robot, doc["layout"], stored, links)
    installed = {k: v for k, v in versions().items() if v != "not installed"}
    fails += integrity.versions_match(robot, doc["provenance"].get("versions") or {},
                                      installed, list(doc["values"]))
    return stored, fails


def _model_change(doc: Mapping[str, Any], stored: Any, now: Any, now_hash: str,
                  files: Sequence[str]) -> Verified:
    """The dynamics hash of today's model against the stored one: the same, a note per
    file whose bytes changed; else one drift per changed element (``model_differences``
    of the stored model against today's) and per changed file."""
    from mtr_dyn.model.diff import model_differences

    robot, was = doc["robot"], str(doc["provenance"]["dynamics_sha256"])
    if now_hash == was:
        return Verified(notes=[f"{f}, its dynamics did not" for f in files])
    diffs = model_differences(stored, now) if stored is not None else []
    out = Verified(differences=[d.to_json() for d in diffs])
    out.drifts += [Drift(robot, "model_file", None, None, None, d.name,
                         f"the model changed: {difference_line(d)}") for d in diffs]
    out.drifts += [Drift(robot, "model_file", None, None, None, None, f) for f in files]
    if not diffs:
        why = "" if stored is not None else "; the stored model cannot say where"
        out.drifts.append(Drift(robot, "model_file", None, None, None, None,
                                f"the dynamics sha256 changed ({now_hash[:12]}..., frozen "
                                f"{was[:12]}...){why}"))
    return out


def verify_model(doc: Mapping[str, Any], path: Path, rtol: float | None,
                 implementations: Implementations | None = None) -> Verified:
    """Verify one format-3 file: its integrity (:mod:`.integrity`), the dynamics hash of
    today's model against the stored one (the element differences when it moved), and
    every value recomputed at the stored states."""
    from mtr_dyn.model.canonical import dynamics_sha256
    from mtr_dyn.validation.engine_selection import installed_engines
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.references import integrity
    from mtr_dyn.validation.references.dirs import reference_path

    impl = DEFAULT if implementations is None else implementations
    robot_name, prov, lay = doc["robot"], doc["provenance"], doc["layout"]
    tolerance = _tolerance_fn(doc, rtol)
    gone = _missing_model(doc, path)
    if gone is not None:  # one line: without the model nothing else is comparable
        return Verified([gone])
    stored, fails = _stored_integrity(doc)
    model = (path.parent / prov["model_file"]).resolve()
    srdf = (path.parent / prov["srdf_file"]).resolve() if prov.get("srdf_file") else None
    src = _source(model, srdf, bool(lay.get("floating_base")))
    file_robot = robot_name if reference_path(path.parent, robot_name) == path else path.stem
    fails += integrity.name_matches(robot_name, file_robot, bool(prov.get("name_given")),
                                    src.name)
    src = type(src)(**{**src.__dict__, "name": robot_name})
    now = impl.load_source_model(src)
    now_hash = dynamics_sha256(now)
    changed = now_hash != prov["dynamics_sha256"]
    out = _model_change(doc, stored, now, now_hash, _file_changes(doc, path, src))
    if now.nv != lay["nv"] or now.nq != lay["nq"]:
        out.drifts.append(Drift(robot_name, "model_file", None, None, None, None,
                                f"values not compared: the model now has nq {now.nq}, nv "
                                f"{now.nv}; frozen nq {lay['nq']}, nv {lay['nv']}"))
        out.drifts += fails
        return out
    q, v = np.asarray(doc["states"]["q"], float), np.asarray(doc["states"]["v"], float)
    installed = installed_engines()
    values, _ = compute_values(src, now, q, v, installed, impl)
    values = _stored_links(values, now, lay["jacobian_links"])
    if doc["values"]:
        fails += integrity.engines_accounted(robot_name, doc["values"],
                                             doc.get("engines_absent") or {}, installed,
                                             [e for e in values if e != "mtr_dyn"],
                                             NOT_SELECTED)
    if changed and stored is not None and "mtr_dyn" in doc["values"]:
        zeros = np.zeros_like(v)
        ours = _subset(impl.evaluate_ours(stored, q, v, zeros, zeros, with_derivatives=False))
        ours = _stored_links({"mtr_dyn": ours}, stored, lay["jacobian_links"])["mtr_dyn"]
        fails += integrity.ours_reproduced(robot_name, doc["values"]["mtr_dyn"], ours,
                                           tolerance)
    out.drifts += _value_drifts(doc, values, tolerance, changed, now_hash)
    out.drifts += [Drift(robot_name, "engine", e, None, None, None,
                         f"{e} gave no values now (it did when frozen)")
                   for e in doc["values"] if e != "mtr_dyn" and e not in values]
    out.drifts += fails
    return out


def _stored_links(values: dict[str, dict[str, Any]], robot: Any,
                  links: Sequence[str]) -> dict[str, dict[str, Any]]:
    """Recomputed values with each Jacobian cut to the links the file stores (the leaf
    links, :mod:`.budget`); as computed when a stored link is not the model's any more
    (the Jacobian's shape then shows the change)."""
    from mtr_dyn.validation.evaluate import jacobian_links
    from mtr_dyn.validation.references.budget import stored_jacobian_rows

    if not set(links) <= set(jacobian_links(robot)):
        return values
    return stored_jacobian_rows(values, robot, links)


# ------------------------------------------------------------------ public calls --
def load_user_reference(path: Path) -> dict[str, Any]:
    """A format-2 or format-3 reference file, its structure checked
    (ReferenceFileError)."""
    from mtr_dyn.validation.references.frozen import load_json

    doc = load_json(path)
    if doc.get("format") not in USER_FORMATS:
        raise ReferenceFileError(
            f"format is {doc.get('format')!r}, expected one of {list(USER_FORMATS)}",
            file=path, key="format")
    keys = ("robot", "provenance", "layout", "states", "values")
    for key in (*keys, "model") if doc["format"] == USER_FORMAT else keys:
        if key not in doc:
            raise ReferenceFileError(f"missing; expected the {key} of a reference",
                                     file=path, key=key)
    for key, kind in (("robot", str), ("provenance", dict), ("layout", dict),
                      ("states", dict), ("values", dict)):
        if not isinstance(doc[key], kind):
            raise ReferenceFileError(f"is {type(doc[key]).__name__}, expected "
                                     f"{'a string' if kind is str else 'an object'}",
                                     file=path, key=key)
    bad = [e for e, by in doc["values"].items() if not isinstance(by, dict)]
    if bad:
        raise ReferenceFileError("expected {quantity: array}", file=path,
                                 key=f"values.{bad[0]}")
    prov_keys = ["model_file", "model_sha256"]
    if doc["format"] == USER_FORMAT:
        prov_keys += ["dynamics_sha256", "included_files", "name_given"]
    for key in prov_keys:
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


def valid_rtol(rtol: Any) -> bool:
    """``--rtol``: a finite number strictly between 0 and 1 (a relative tolerance of 1
    or more accepts any value; 0 rejects round-off)."""
    return (isinstance(rtol, (int, float)) and not isinstance(rtol, bool)
            and math.isfinite(rtol) and 0 < rtol < 1)


#: The one-line note of a format-2 file.
FORMAT_2_NOTE = (
    "this file is format 2: it predates the dynamics hash, so a change of the model "
    "file's bytes alone counts as a change of the model; re-freeze it (mtr-dyn "
    "references update --urdf/--mjcf MODEL --dir DIR --force) to store format 3"
)


def verify_document(
    doc: Mapping[str, Any],
    path: Path,
    rtol: float | None,
    implementations: Implementations | None = None,
) -> list[Drift]:
    """Recompute one format-2 frozen model at its stored states and compare (drift
    list), with ``implementations`` (None: the real ones); as before format 3."""
    from mtr_dyn.validation.document import versions
    from mtr_dyn.validation.implementations import DEFAULT
    from mtr_dyn.validation.references.budget import stored_jacobian_rows
    from mtr_dyn.validation.references.frozen import sha256_text

    impl = DEFAULT if implementations is None else implementations

    prov, lay = doc["provenance"], doc["layout"]
    gone = _missing_model(doc, path)
    if gone is not None:
        return [gone]
    model = (path.parent / prov["model_file"]).resolve()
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
    """Verify every reference file of ``directory`` (format 3 and 2: any model; format
    1: the built-in robots, verified as before and printed); returns the drift report.
    ``rtol``: finite, in (0, 1) (else bad input). ``implementations``: what the files of
    any model are recomputed with (None: the real ours and engines; a test hands a
    drifted one)."""
    from mtr_dyn.validation.references import frozen as builtin
    from mtr_dyn.validation.references.dirs import duplicate_robots, reference_files

    report = DriftReport()
    if rtol is not None and not valid_rtol(rtol):
        report.errors.append(f"--rtol is {rtol!r}, expected a finite number in (0, 1)")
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
                # its own lines, kept for the report's text (printed here they came
                # before the report and were followed by a wrong "ok")
                with contextlib.redirect_stdout(io.StringIO()) as said:
                    code, _ = builtin._verify_file(path, now)
                report.builtin_codes.append(code)
                robot_name = str(doc.get("robot", path.stem))
                report.robots.append(robot_name)
                report.builtin_lines[robot_name] = said.getvalue().splitlines()
                continue
            doc = load_user_reference(path)
            name = doc["robot"]
            if doc["format"] == USER_FORMAT:
                done = verify_model(doc, path, rtol, implementations)
            else:
                done = Verified(verify_document(doc, path, rtol, implementations),
                                notes=[FORMAT_2_NOTE])
            report.robots.append(name)
            if doc.get("tolerances"):
                report.tolerances[name] = {"values": doc["tolerances"],
                                           "reason": doc["tolerance_reason"]}
            report.drifts += done.drifts
            if done.differences:
                report.differences[name] = done.differences
            if done.notes:
                report.notes[name] = done.notes
        except (MtrDynError, OSError, KeyError, TypeError, ValueError, AttributeError,
                IndexError) as exc:
            named = isinstance(exc, ReferenceFileError) and exc.file
            report.errors.append(str(exc) if named else f"{path}: {exc}")
    return report


def freeze_changes(old: Mapping[str, Any], new: Mapping[str, Any], rtol: float) -> list[Drift]:
    """What a re-freeze would replace: the format, the model's elements (by the dynamics
    hash), the states, and every value beyond ``rtol``."""
    from mtr_dyn.model.canonical import robot_from_canonical
    from mtr_dyn.model.diff import model_differences

    robot = new["robot"]
    if old.get("format") != new["format"]:
        return [Drift(robot, "model_file", None, None, None, None,
                      f"the file is format {old.get('format')}, this version writes "
                      f"format {new['format']}")]
    changes: list[Drift] = []
    old_hash, new_hash = old["provenance"]["dynamics_sha256"], new["provenance"]["dynamics_sha256"]
    changed = old_hash != new_hash
    if changed:
        try:
            diffs = model_differences(robot_from_canonical(old["model"], name=robot),
                                      robot_from_canonical(new["model"], name=robot))
        except MtrDynError:
            diffs = []
        changes += [Drift(robot, "model_file", None, None, None, d.name,
                          f"the model changed: {difference_line(d)}") for d in diffs]
        if not diffs:
            changes.append(Drift(robot, "model_file", None, None, None, None,
                                 "the model changed (dynamics sha256)"))
    if old["states"] != new["states"]:
        changes.append(Drift(robot, "model_file", None, None, None, None,
                             "the states differ (another seed or sample count)"))
    else:
        changes += _value_drifts(old, new["values"], lambda _q: rtol, changed, new_hash)
    return changes


def _same_files(old: Mapping[str, Any], new: Mapping[str, Any]) -> bool:
    """The same bytes of every file read (model, SRDF, included files) as frozen."""
    keys = ("model_sha256", "srdf_sha256", "included_files")
    return all(old["provenance"].get(k) == new["provenance"].get(k) for k in keys)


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
    :data:`SAME_VALUES_RTOL`), another dynamics hash, other states or another format
    is replaced only with ``force`` (:func:`freeze_changes`); the same values of the
    same model leave the file untouched, unless only the bytes of the files read
    changed (then it is rewritten with their new sha256). Own tolerances of the old
    file are kept.
    """
    from mtr_dyn.validation.references.budget import reference_text
    from mtr_dyn.validation.references.dirs import check_writable_folder, reference_path

    if rtol is not None and not valid_rtol(rtol):
        raise ReferenceFileError(f"rtol is {rtol!r}, expected a finite number in (0, 1)")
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
        changes = freeze_changes(old, doc, tol)
        added = sorted(set(doc["values"]) - set(old["values"]))
        if added:
            changes.append(Drift(doc["robot"], "engine", ",".join(added), None, None, None,
                                 "engines frozen now that were absent before"))
        if not changes and _same_files(old, doc):
            return FreezeReport(path, False)
        if changes and not force:
            return FreezeReport(path, False, changes, refused=True)
    d.mkdir(exist_ok=True)
    write_text_atomic(path, reference_text(doc))  # budget.py: rows of numbers on one line
    return FreezeReport(path, True, changes)


__all__ = ["USER_FORMAT", "FreezeReport", "build_document", "freeze", "verify"]
