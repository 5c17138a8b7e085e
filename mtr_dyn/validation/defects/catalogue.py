"""The catalogue of engine defects: each distinct defect a run found, grouped across
robots by its cause (engine, kind), with the robots and bodies it touches.

Pure functions over the document's result rows (``RobotResult.to_json()`` dicts). A row's
cause records (``row["causes"]``, the shape of :func:`cause_record`) are used where it
has them; otherwise they are derived from the findings that name an engine's reading of
the file (:func:`causes_from_findings`): the MJCF parser differences against MuJoCo's
compiled model (``engine_model_differs``), Drake's changes to URDF inertias
(``drake_importer_changed``), Pinocchio's dropped subtrees (``engine_structure_differs``)
and an as-loaded loader's body models (``body_model_differs`` against ``as_loaded``).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mtr_dyn.engines.base import AS_LOADED_ENGINE, DRAKE, IDYNTREE, MJCF_REFERENCE, PINOCCHIO

#: The engine name of an as-loaded loader's defects (``example_robot_data.load``), and the
#: distribution whose version the catalogue records for it.
LOADER = "example_robot_data"
LOADER_DISTRIBUTION = "example-robot-data-loaders"


@dataclass(frozen=True)
class DefectKind:
    """One kind of defect: what an engine does wrong, and how a reproducer measures it.

    Attributes:
        engine: the implementation at fault (an engine record's name, or :data:`LOADER`).
        kind: short identifier, unique per engine.
        summary: one line, true of every instance.
        reproducer: the reproducer template that measures it (``.reproducer.TEMPLATES``),
            None where the catalogue lists it without one.
        model_format: ``"urdf"`` or ``"mjcf"``: the file the defect is read from.
    """

    engine: str
    kind: str
    summary: str
    reproducer: str | None
    model_format: str


_MJ = MJCF_REFERENCE.title
KINDS: tuple[DefectKind, ...] = (
    DefectKind(DRAKE.name, "massless_link_mass",
               f"{DRAKE.title}'s URDF parser gives a link of mass 0 with a nonzero inertia "
               "a mass of 1 kg (and another inertia)", "body_mass", "urdf"),
    DefectKind(DRAKE.name, "settotalmass_ignored",
               f"{DRAKE.title}'s MJCF parser ignores <compiler settotalmass>: its masses are "
               f"not rescaled as {_MJ}'s compiler rescales them", "total_mass", "mjcf"),
    DefectKind(DRAKE.name, "body_mass",
               f"{DRAKE.title}'s MJCF parser gives bodies other masses than {_MJ}'s "
               "compiled model", "total_mass", "mjcf"),
    DefectKind(DRAKE.name, "body_inertia",
               f"{DRAKE.title}'s MJCF parser gives bodies another com or rotational inertia "
               f"than {_MJ}'s compiled model (same masses)", None, "mjcf"),
    DefectKind(DRAKE.name, "multi_joint_placement",
               f"{DRAKE.title}'s MJCF parser places every joint but the last of a body with "
               "several joints at its pos and axis in the parent body's frame",
               "joint_position", "mjcf"),
    DefectKind(DRAKE.name, "joint_placement",
               f"{DRAKE.title}'s MJCF parser places joints elsewhere than {_MJ}'s compiled "
               "model", "joint_position", "mjcf"),
    DefectKind(DRAKE.name, "unactuated_armature_dropped",
               f"{DRAKE.title}'s MJCF parser drops the armature of joints no actuator "
               "drives", "armature", "mjcf"),
    DefectKind(DRAKE.name, "actuator_ignored",
               f"{DRAKE.title}'s MJCF parser ignores <general> actuators, and with them the "
               "armature of the joints they drive", "armature", "mjcf"),
    DefectKind(DRAKE.name, "default_armature_dropped",
               f"{DRAKE.title}'s MJCF parser drops an armature a joint inherits from a "
               "<default> class two levels up", "armature", "mjcf"),
    DefectKind(DRAKE.name, "gravity",
               f"{DRAKE.title}'s MJCF parser reads another gravity than {_MJ}'s compiled "
               "model", "gravity", "mjcf"),
    DefectKind(DRAKE.name, "missing_body",
               f"{DRAKE.title}'s MJCF model lacks bodies of {_MJ}'s compiled model", None,
               "mjcf"),
    DefectKind(PINOCCHIO.name, "body_mass",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) gives bodies other "
               f"masses than {_MJ}'s compiled model", "total_mass", "mjcf"),
    DefectKind(PINOCCHIO.name, "settotalmass_ignored",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) ignores <compiler "
               f"settotalmass>: its masses are not rescaled as {_MJ}'s compiler rescales "
               "them", "total_mass", "mjcf"),
    DefectKind(PINOCCHIO.name, "body_inertia",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) gives bodies another "
               f"com or rotational inertia than {_MJ}'s compiled model (same masses)", None,
               "mjcf"),
    DefectKind(PINOCCHIO.name, "gravity",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) ignores the file's "
               f"gravity option: its gravity differs from {_MJ}'s compiled model", "gravity",
               "mjcf"),
    DefectKind(PINOCCHIO.name, "subtrees_dropped",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) keeps only the "
               "world's first subtree: the joints of the others are missing", "joint_count",
               "mjcf"),
    DefectKind(PINOCCHIO.name, "root_pose_dropped",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) drops the pos/quat of "
               "a jointless root body: the joints below it are placed as if that body were "
               "at the world origin", "axis_line", "mjcf"),
    DefectKind(PINOCCHIO.name, "joint_placement",
               f"{PINOCCHIO.title}'s MJCF parser (buildModelFromMJCF) places joints "
               f"elsewhere than {_MJ}'s compiled model", None, "mjcf"),
    DefectKind(IDYNTREE.name, "massless_link_inertia_dropped",
               f"{IDYNTREE.title}'s URDF parser drops the inertia of a link of mass 0 with "
               "a nonzero inertia (the link becomes a frame)", "link_inertia", "urdf"),
    DefectKind(PINOCCHIO.name, "missing_body",
               f"{PINOCCHIO.title}'s MJCF model lacks bodies of {_MJ}'s compiled model",
               None, "mjcf"),
    DefectKind(LOADER, "loader_body_model",
               "example_robot_data.load gives bodies other inertias than the URDF it "
               "reads", "loader_mass", "urdf"),
)
KINDS_BY_KEY: Mapping[tuple[str, str], DefectKind] = {(k.engine, k.kind): k for k in KINDS}

#: ``engine_model_differs`` details begin with "MuJoCo and <engine title>: ".
_PREFIX = {f"{_MJ} and {r.title}: ": r.name for r in (PINOCCHIO, DRAKE)}
_MASS_ZERO = re.compile(r"mass: URDF 0\.?0* ->")
_WHAT = re.compile(r"^(mass|com|inertia|gravity|armature|missing body|joint placement|"
                   r"body placement) of ")


def cause_record(engine: str, kind: str, body: str | None, text: str,
                 quantities: Sequence[str] = ()) -> dict[str, Any]:
    """A cause record in the shape the rows carry (``RobotResult.causes``): id, engine,
    kind, bodies, elements, amount, unit, quantities, text."""
    return {
        "id": f"{engine}:{kind}:{body or ''}",
        "engine": engine,
        "kind": kind,
        "bodies": [body] if body else [],
        "elements": [],
        "amount": None,
        "unit": "",
        "quantities": list(quantities),
        "text": text,
    }


def _mjcf_kind(engine: str, what: str, detail: str) -> str | None:
    """The defect kind of one ``engine_model_differs`` line of ``engine`` (its ``what``:
    mass, com, ...), None for a line that names no defect (body placement follows a
    joint placement; a comparison that could not be made)."""
    if what == "mass":
        return "settotalmass_ignored" if "settotalmass" in detail else "body_mass"
    if what in ("com", "inertia"):
        return "body_inertia"
    if what == "joint placement":
        if "dropped the pos/quat of the jointless root body" in detail:
            return "root_pose_dropped"
        return ("multi_joint_placement" if "parent body's frame" in detail
                else "joint_placement")
    if what == "armature":
        if "no actuator drives" in detail:
            return "unactuated_armature_dropped"
        if "ignored by Drake's parser" in detail:
            return "actuator_ignored"
        return "default_armature_dropped" if "<default> class" in detail else None
    if what == "gravity":
        return "gravity"
    if what == "missing body":
        return "missing_body"
    return None


def _finding_cause(row: Mapping[str, Any], f: Mapping[str, Any]) -> dict[str, Any] | None:
    kind, body, detail = f.get("kind"), f.get("body"), str(f.get("detail", ""))
    if kind == "drake_importer_changed" and _MASS_ZERO.search(detail):
        return cause_record(DRAKE.name, "massless_link_mass", body, detail)
    if kind == "engine_structure_differs":
        return cause_record(PINOCCHIO.name, "subtrees_dropped", None, detail)
    if kind == "body_model_differs" and row.get("source") == "as loaded" and (
            "; as_loaded mass" in detail):
        return cause_record(LOADER, "loader_body_model", body, detail)
    if kind != "engine_model_differs":
        return None
    for prefix, engine in _PREFIX.items():
        if detail.startswith(prefix):
            rest = detail[len(prefix):]
            what = _WHAT.match(rest)
            found = _mjcf_kind(engine, what.group(1), rest) if what else None
            return cause_record(engine, found, body, rest) if found else None
    return None


def _refine_settotalmass(causes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Pinocchio's mass lines carry no reason; where Drake's mass lines of the same row say
    that settotalmass rescales MuJoCo's masses, Pinocchio's mass differences of those
    bodies have that cause too (both parsers sum the geoms' masses alike, measured)."""
    rescaled = {b for c in causes if c["engine"] == DRAKE.name
                and c["kind"] == "settotalmass_ignored" for b in c["bodies"]}
    out = []
    for c in causes:
        if (c["engine"] == PINOCCHIO.name and c["kind"] == "body_mass"
                and c["bodies"] and c["bodies"][0] in rescaled):
            c = {**c, "kind": "settotalmass_ignored",
                 "id": f"{PINOCCHIO.name}:settotalmass_ignored:{c['bodies'][0]}"}
        out.append(c)
    return out


_MASS_KINDS = ("body_mass", "settotalmass_ignored")


def _fold(causes: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One cause per effect: a com or inertia difference of a body whose mass differs
    (same engine) follows from the mass (settotalmass rescales both; a mass from the
    geoms' density brings its inertia); Pinocchio's missing bodies, where it dropped
    subtrees, are the bodies of those subtrees."""
    massive = {(c["engine"], c["bodies"][0]) for c in causes
               if c["kind"] in _MASS_KINDS and c["bodies"]}
    dropped = [c for c in causes if c["kind"] == "subtrees_dropped"]
    out = []
    for c in causes:
        if c["kind"] == "body_inertia" and c["bodies"] and (
                (c["engine"], c["bodies"][0]) in massive):
            continue
        if c["kind"] == "missing_body" and c["engine"] == PINOCCHIO.name and dropped:
            dropped[0]["bodies"] += [b for b in c["bodies"] if b not in dropped[0]["bodies"]]
            continue
        out.append(c)
    return out


def causes_from_findings(row: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The engine-defect cause records that ``row``'s findings name, one per (engine,
    kind, body), in the order found (see :func:`_fold`)."""
    out: dict[str, dict[str, Any]] = {}
    for f in row.get("findings") or ():
        c = _finding_cause(row, f)
        if c is not None and c["id"] not in out:
            out[c["id"]] = c
    return _fold(_refine_settotalmass(list(out.values())))


def row_causes(row: Mapping[str, Any]) -> list[dict[str, Any]]:
    """``row``'s cause records of engine defects: those its findings name (the parser
    differences, whose kinds the reproducers measure), then the row's own records
    (``row["causes"]``, :mod:`mtr_dyn.validation.causes`) that add to them: a catalogued
    kind at another body, or, on a file no parser finding covers (a URDF), any cause of
    an implementation (not the model's own defects, which are findings)."""
    derived = causes_from_findings(row)
    seen = {(c["engine"], c["kind"], (c["bodies"] or [None])[0]) for c in derived}
    engines_named = {c["engine"] for c in derived}
    out = list(derived)
    for c in row.get("causes") or ():
        engine, kind = c.get("engine"), c.get("kind")
        if engine in (None, "model"):
            continue
        key = (engine, kind, (c.get("bodies") or [None])[0])
        known = (engine, kind) in KINDS_BY_KEY
        if key in seen or (not known and (row.get("source") == "mjcf"
                                          or engine in engines_named)):
            continue  # an MJCF difference is named by its parser finding above
        if row.get("source") == "as loaded" and engine == AS_LOADED_ENGINE:
            continue  # that column is the loader's model: its defect is the loader's, above
        seen.add(key)
        out.append(c)
    return out


def _version(engine: str, versions: Mapping[str, str]) -> str:
    return str(versions.get(LOADER_DISTRIBUTION if engine == LOADER else engine, "unknown"))


def _summary(engine: str, kind: str, texts: Sequence[str]) -> str:
    known = KINDS_BY_KEY.get((engine, kind))
    return known.summary if known else (texts[0] if texts else f"{engine}: {kind}")


def defect_id(engine: str, kind: str) -> str:
    """The defect's id: ``<engine>-<kind>``, letters, digits, ``_`` and ``-`` only (it
    names the bundle's folder)."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", f"{engine}-{kind}")


def catalogue(rows: Iterable[Mapping[str, Any]],
              versions: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """Each distinct engine defect of ``rows``, grouped across robots by (engine, kind).

    Returns one dict per defect, in order of first appearance: ``id``, ``engine``,
    ``version`` (from ``versions``, the document's), ``kind``, ``summary`` (one line),
    ``robots`` (names), ``bodies`` ({robot: [body]}), ``causes`` (cause ids, as
    ``robot/cause id``), ``reproducer`` (its template's name or None), ``format``
    (``urdf``/``mjcf``/None) and ``examples`` ({robot: the first cause's text}).
    """
    versions = versions or {}
    out: dict[tuple[str, str], dict[str, Any]] = {}
    for row in rows:
        name = str(row.get("name", ""))
        for c in row_causes(row):
            key = (str(c["engine"]), str(c["kind"]))
            known = KINDS_BY_KEY.get(key)
            d = out.setdefault(key, {
                "id": defect_id(*key), "engine": key[0],
                "version": _version(key[0], versions), "kind": key[1],
                "summary": _summary(*key, [str(c.get("text", ""))]),
                "robots": [], "bodies": {}, "causes": [],
                "reproducer": known.reproducer if known else None,
                "format": known.model_format if known else None,
                "examples": {}})
            if name not in d["robots"]:
                d["robots"].append(name)
                d["examples"][name] = str(c.get("text", ""))
            bodies = d["bodies"].setdefault(name, [])
            bodies += [b for b in c.get("bodies") or () if b not in bodies]
            d["causes"].append(f"{name}/{c['id']}")
    return list(out.values())


__all__ = ["KINDS", "KINDS_BY_KEY", "LOADER", "DefectKind", "catalogue", "cause_record",
           "causes_from_findings", "defect_id", "row_causes", "LOADER_DISTRIBUTION"]
