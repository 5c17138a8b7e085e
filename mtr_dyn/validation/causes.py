"""Causes: which body of the model, in which implementation, makes a quantity differ.

A vote (:mod:`.vote`) says *who* is outvoted; the per-body table (:mod:`.bodies`) says
*which bodies* that implementation reads otherwise. This module ranks those bodies by
what their difference does to the dynamics, at the robot's own scale, and names the
element of the model file that is the cause.

**The score** (kg·m²) of a body's difference between two sources: the change of its
spatial inertia about a point at most ``L`` from its com (``L`` the robot's size, a
bound of every lever arm), to first order,

    ``score = ‖ΔI_c‖₂ + |Δm|·L² + 2·m̄·‖Δc‖·L``

(``I_p = I_c + m [c − p]ₓᵀ[c − p]ₓ``; ``m̄`` the larger mass). A relative measure would
rank a head inertia of 7.9e-67 kg·m² that differs by 8e-19 (ratio 1e48) above a torso
that gained 2 kg; this one ranks them 8e-19 against 2·L². A body scores only above the
floor :data:`CAUSE_RTOL` ``· M · L²`` (``M`` the robot's mass).

**The cause, not the symptom.** A link of mass 0 with a nonzero inertia, merged into
its parent body by a fixed joint, is the cause of that body's difference: Drake gives
such a link 1 kg (a sphere), iDynTree turns it into a frame and drops its inertia.
The cause record then names the link first, the body it sits on second.

A cause record (``RobotResult.causes``): ``id`` (``engine:kind:element``), ``engine``
(the implementation that differs), ``kind``, ``bodies`` (the cause first, then the
affected body), ``elements`` (tag, name, file, line of each), ``amount`` with its
``unit``, ``quantities`` (the failed votes it explains) and ``text`` (one line).
Pure functions over the body table, the model and the votes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from mtr_dyn.engines.base import MJCF_REFERENCE

#: The floor of a body's score, relative to the robot's ``M·L²``: the tightest
#: agreement tolerance of the compared quantities (1e-10) over 10. A body difference
#: below it moves the dynamics, at the robot's scale, by less than any quantity
#: resolves, so it cannot be what made one fail; the head inertia of 7.9e-67 kg·m²
#: (8e-19 off, on a 30 kg robot) is 13 orders below it.
CAUSE_RTOL = 1e-11
#: Smallest length (m) taken for the robot's size: a model whose bodies all sit at
#: the root (a point, a single body) still weighs a mass difference; 1 mm is the
#: com scale the table's own comparison uses (``bodies._differs``).
LENGTH_FLOOR = 1e-3
#: Mass (kg) Drake's parser gives a link of mass 0 (it makes it a 1 kg sphere, see
#: ``drake_importer_changed``); a body's mass difference of k times this, for k such
#: links on it, is that and nothing else.
DRAKE_MASSLESS_MASS = 1.0
#: Relative agreement of a mass difference with k × DRAKE_MASSLESS_MASS, and of an
#: inertia difference with the link's own tensor (a dropped link): the table's values
#: are combined from the same numbers, so they agree to round-off; 1e-6 leaves room
#: for the com shift of a combined body, and no other cause lands so close.
MATCH_RTOL = 1e-6
#: Quantities no body parameter changes (the Jacobians are kinematics only).
KINEMATIC_QUANTITIES: tuple[str, ...] = ("jacobian",)

Entry = Mapping[str, Any]


# ------------------------------------------------------------------ scale --
def robot_mass(body_table: Sequence[Mapping[str, Any]]) -> float:
    """The robot's mass M (kg): the sum of our bodies' masses in the table (the moving
    bodies; a fixed base is not in it)."""
    return float(sum(abs(row["mtr_dyn"]["mass"]) for row in body_table if "mtr_dyn" in row))


def robot_size(body_table: Sequence[Mapping[str, Any]]) -> float:
    """The robot's size L (m): the largest ``lever_arm`` of the table's rows (each
    body's com from the root at the neutral configuration, see :func:`lever_arms`),
    else the largest com offset or radius of gyration of a body, at least
    :data:`LENGTH_FLOOR`."""
    arms = [float(row["lever_arm"]) for row in body_table if row.get("lever_arm") is not None]
    local = []
    for row in body_table:
        e = row.get("mtr_dyn")
        if not e:
            continue
        local.append(float(np.linalg.norm(e["com"])))
        if e["mass"] > 0:
            local.append(float(np.sqrt(max(np.trace(np.asarray(e["inertia"])), 0.0) / e["mass"])))
    return max([*arms, *local, LENGTH_FLOOR])


def lever_arms(robot: Any) -> dict[str, float]:
    """Body name -> distance (m) of its com from the root body's origin at the neutral
    configuration, in the world frame."""
    from mtr_dyn.kinematics.forward import forward_kinematics_batch
    from mtr_dyn.model.configuration import neutral

    kin = forward_kinematics_batch(robot, neutral(robot, 1))
    root = kin.p[0, 0]
    return {
        body.name: float(np.linalg.norm(kin.com[0, b] - root))
        for b, body in enumerate(robot.bodies)
    }


def score(a: Entry, b: Entry, size: float) -> float:
    """The score (kg·m²) of the difference between two table entries (see the module
    docstring): ``‖ΔI_c‖₂ + |Δm| L² + 2 m̄ ‖Δc‖ L``."""
    dI = float(np.linalg.norm(np.asarray(a["inertia"]) - np.asarray(b["inertia"]), 2))
    dm = abs(float(a["mass"]) - float(b["mass"]))
    dc = float(np.linalg.norm(np.asarray(a["com"]) - np.asarray(b["com"])))
    m = max(abs(float(a["mass"])), abs(float(b["mass"])))
    return dI + dm * size**2 + 2.0 * m * dc * size


def floor(body_table: Sequence[Mapping[str, Any]]) -> float:
    """The score (kg·m²) a body must exceed to be a cause: CAUSE_RTOL · M · L²."""
    return CAUSE_RTOL * robot_mass(body_table) * robot_size(body_table) ** 2


# ---------------------------------------------------------------- ranking --
def ranked_bodies(
    body_table: Sequence[Mapping[str, Any]],
    odd: Sequence[str],
    majority: Sequence[str],
    aliases: Mapping[str, Sequence[str]] | None = None,
) -> list[tuple[float, str, str]]:
    """(score, body, engine) of the bodies whose model explains the minority ``odd``,
    the largest score first; only scores above :func:`floor`.

    A row's ``differs`` lists the sources that differ from mtr_dyn. A reference engine
    is explained by a row that lists it (or one of its ``aliases``: an as-loaded row's
    Pinocchio is the loader's model, column ``as_loaded``), scored against mtr_dyn;
    mtr_dyn by a row where every majority engine with a column differs from it, scored
    against the first of them.
    """
    aliases = aliases or {}
    size, least = robot_size(body_table), floor(body_table)
    found: list[tuple[float, int, str, str]] = []
    for i, row in enumerate(body_table):
        differs = set(row.get("differs") or ())
        if not differs:
            continue
        for name in odd:
            if name == "mtr_dyn":
                cols = [k for m in majority for k in aliases.get(m, (m,)) if k in row]
                if not (cols and set(cols) <= differs):
                    continue
                s = score(row["mtr_dyn"], row[cols[0]], size)
            else:
                keys = [k for k in aliases.get(name, (name,)) if k in differs and k in row]
                if not keys:
                    continue
                s = score(row["mtr_dyn"], row[keys[0]], size)
            if s > least:
                found.append((-s, i, row["body"], name))
    return [(-s, body, name) for s, _, body, name in sorted(found)]


# ----------------------------------------------------------------- causes --
LinkInertials = Mapping[str, tuple[float, Any]]
LineOf = Callable[[str, str], "int | None"]


def massless_with_inertia(link_inertials: LinkInertials) -> set[str]:
    """Links whose file gives mass 0 and a nonzero inertia (``link -> (mass, I)``)."""
    return {
        name for name, (m, I_) in link_inertials.items()
        if float(m) == 0.0 and np.any(np.asarray(I_, dtype=float) != 0.0)
    }


def _majority_entry(row: Mapping[str, Any], engine: str, majority: Sequence[str]) -> Entry:
    """The entry the odd ``engine`` is measured against: ours, or for ours the first
    majority column."""
    if engine != "mtr_dyn":
        return row["mtr_dyn"]
    return next((row[m] for m in majority if m in row), row["mtr_dyn"])


def _engine_entry(
    row: Mapping[str, Any], engine: str, aliases: Mapping[str, Sequence[str]]
) -> Entry | None:
    for k in aliases.get(engine, (engine,)):
        if k in row:
            return row[k]
    return None


def _massless_kind(
    odd: Entry, ref: Entry, links: Sequence[str], link_inertials: LinkInertials
) -> str | None:
    """What the odd entry made of the massless links with inertia ``links`` of one body
    (against the reference entry), or None when its difference is not theirs:
    ``massless_link_mass`` (its mass is k × DRAKE_MASSLESS_MASS more, Drake's sphere)
    or ``massless_link_inertia_dropped`` (same mass, and its inertia lacks the links'
    tensors: a massless link adds no parallel-axis term, so the traces, which no
    rotation changes, differ by the sum of the links' traces)."""
    k = len(links)
    dm = float(odd["mass"]) - float(ref["mass"])
    if abs(dm - k * DRAKE_MASSLESS_MASS) <= MATCH_RTOL * k * DRAKE_MASSLESS_MASS:
        return "massless_link_mass"
    own = sum(float(np.trace(np.asarray(link_inertials[n][1], dtype=float))) for n in links)
    d_trace = float(np.trace(np.asarray(odd["inertia"]) - np.asarray(ref["inertia"])))
    same_mass = abs(dm) <= MATCH_RTOL * max(abs(float(ref["mass"])), abs(float(odd["mass"])))
    if same_mass and own > 0 and abs(d_trace + own) <= MATCH_RTOL * own:
        return "massless_link_inertia_dropped"
    return None


_WHAT = {
    "massless_link_mass": "gives the massless link {link} (mass 0, inertia > 0 in the file) "
                          "{amount:.3g} kg",
    "massless_link_inertia_dropped": "drops the inertia of the massless link {link} "
                                     "({amount:.3g} kg·m², mass 0 in the file)",
    "mass_differs": "reads another mass for body {link}: {amount:.3g} kg·m² at the robot's "
                    "scale",
    "com_differs": "reads another centre of mass for body {link}: {amount:.3g} kg·m² at the "
                   "robot's scale",
    "inertia_differs": "reads another inertia for body {link}: {amount:.3g} kg·m²",
    "masses_scaled": "reads every body's mass as {amount:.6g} × ours (one factor), first "
                     "{link}",
}


def _body_kind(odd: Entry, ref: Entry, size: float) -> str:
    """Which term of the score is largest: mass, com or rotational inertia."""
    dI = float(np.linalg.norm(np.asarray(odd["inertia"]) - np.asarray(ref["inertia"]), 2))
    dm = abs(float(odd["mass"]) - float(ref["mass"])) * size**2
    m = max(abs(float(odd["mass"])), abs(float(ref["mass"])))
    dc = 2.0 * m * float(np.linalg.norm(np.asarray(odd["com"]) - np.asarray(ref["com"]))) * size
    return max((dm, "mass_differs"), (dc, "com_differs"), (dI, "inertia_differs"))[1]


def find_causes(
    body_table: Sequence[Mapping[str, Any]],
    votes: Sequence[Mapping[str, Any]],
    *,
    link_inertials: LinkInertials | None = None,
    aliases: Mapping[str, Sequence[str]] | None = None,
    file: str | None = None,
    tag: str = "link",
    line_of: LineOf | None = None,
    parser_differences: Sequence[tuple[str, str, str]] = (),
) -> list[dict[str, Any]]:
    """The causes of the votes' minorities, the largest score first (see the module
    docstring for the record).

    Args:
        body_table: the per-body table (rows with ``lever_arm`` give the robot's size).
        votes: the votes of :func:`.vote.votes`; each with a majority and a minority is
            explained, body by body, by :func:`ranked_bodies`.
        link_inertials: link -> (mass kg, inertia kg·m²) as the file writes them (a
            URDF's links; None: no link is known to be massless).
        aliases: engine -> its columns in the table (an as-loaded row).
        file: the model file; tag: its element tag of a body (``link``, ``body``).
        line_of: ``(tag, name) -> line`` in ``file`` (None: no lines).
        parser_differences: (engine, body, what) of an MJCF file that engine's parser
            builds otherwise than MuJoCo, the format's compiler (``engine_model_differs``
            findings: joint placements, armature); each is a cause of the votes where
            MuJoCo is in the majority, the engine outside it, and the table explains
            nothing of that engine (a Jacobian, a misplaced joint).
    """
    aliases = aliases or {}
    parser = parser_differences or ()
    massless = massless_with_inertia(link_inertials or {})
    rows = {row["body"]: row for row in body_table}
    size = robot_size(body_table)
    out: dict[str, dict[str, Any]] = {}
    order: list[tuple[float, str]] = []
    for v in votes:
        minority, groups = list(v.get("minority") or ()), v.get("groups") or []
        if not minority or not groups:
            continue
        majority = groups[0]
        ranked = ranked_bodies(body_table, minority, majority, aliases)
        _add_parser_causes(out, order, v["quantity"], minority, majority, ranked, parser)
        if v["quantity"] in KINEMATIC_QUANTITIES:
            continue
        for s, body, engine in ranked:
            row = rows[body]
            odd = _engine_entry(row, engine, aliases)
            if engine == "mtr_dyn":
                odd, ref = row["mtr_dyn"], _majority_entry(row, engine, majority)
            else:
                ref = row["mtr_dyn"]
            if odd is None:
                continue
            links = [n for n in row.get("links") or [body] if n in massless]
            for record in _records(engine, body, links, odd, ref, size, s, link_inertials or {}):
                cid = record["id"]
                if cid not in out:
                    out[cid] = record
                    order.append((-s, cid))
                if v["quantity"] not in out[cid]["quantities"]:
                    out[cid]["quantities"].append(v["quantity"])
    causes = _merge_scaled([out[cid] for _, cid in sorted(order, key=lambda t: t[0])],
                           body_table, aliases)
    for c in causes:
        c["elements"] = [
            {"tag": tag, "name": n, "file": file,
             "line": line_of(tag, n) if (line_of and file) else None}
            for n in dict.fromkeys(c["bodies"])
        ]
        if aliases and c["engine"] in aliases:  # an as-loaded row: the loader's model
            c["label"] = f"{c['engine']} (the loader's model)"
        c["text"] = cause_text(c)
    return causes


#: The reference of an MJCF file: its compiler defines the format (the registry's).
MJCF_AUTHOR = MJCF_REFERENCE.name


def _add_parser_causes(
    out: dict[str, dict[str, Any]], order: list[tuple[float, str]], quantity: str,
    minority: Sequence[str], majority: Sequence[str],
    ranked: Sequence[tuple[float, str, str]], parser: Sequence[tuple[str, str, str]],
) -> None:
    """Add the parser differences of the minority engines that the table does not
    explain to the causes of ``quantity`` (see :func:`find_causes`)."""
    if MJCF_AUTHOR not in majority:
        return
    explained = {engine for _, _, engine in ranked}
    for engine, body, what in parser:
        if engine not in minority or engine in explained:
            continue
        kind = "joint_placement_differs" if what.startswith("joint placement") else (
            "model_differs")
        cid = f"{engine}:{kind}:{body}"
        if cid not in out:
            out[cid] = _record(engine, kind, [body], None, "")
            out[cid]["what"] = what
            order.append((0.0, cid))  # after every cause the table scores
        if quantity not in out[cid]["quantities"]:
            out[cid]["quantities"].append(quantity)


def _records(
    engine: str, body: str, links: Sequence[str], odd: Entry, ref: Entry, size: float,
    s: float, link_inertials: LinkInertials,
) -> list[dict[str, Any]]:
    """One record per massless link with inertia on ``body`` whose handling explains
    the body's difference (the cause first, the body second), else one for the body."""
    kind = _massless_kind(odd, ref, links, link_inertials) if links else None
    if kind == "massless_link_mass":
        amount = (float(odd["mass"]) - float(ref["mass"])) / len(links)
        return [_record(engine, kind, _cause_first(n, body), amount, "kg") for n in links]
    if kind == "massless_link_inertia_dropped":
        return [
            _record(engine, kind, _cause_first(n, body),
                    float(np.linalg.norm(np.asarray(link_inertials[n][1], dtype=float), 2)),
                    "kg·m²")
            for n in links
        ]
    return [_record(engine, _body_kind(odd, ref, size), [body], s, "kg·m²")]


def _cause_first(link: str, body: str) -> list[str]:
    return [link] if link == body else [link, body]


#: Kinds of a body's own difference (no massless link behind it).
BODY_KINDS: tuple[str, ...] = ("mass_differs", "com_differs", "inertia_differs")


def mass_factor(
    body_table: Sequence[Mapping[str, Any]], engine: str,
    aliases: Mapping[str, Sequence[str]] | None = None,
) -> float | None:
    """The one factor by which ``engine`` reads every body's mass against ours, when it
    is the same (within MATCH_RTOL) for every body of mass > 0 in the table, not 1, and
    there are two such bodies or more; else None (a total-mass setting read otherwise,
    such as MJCF's ``settotalmass``, scales every mass by one factor)."""
    ratios = []
    for row in body_table:
        theirs = _engine_entry(row, engine, aliases or {})
        ours = row.get("mtr_dyn")
        if theirs is None or not ours or float(ours["mass"]) <= 0:
            continue
        ratios.append(float(theirs["mass"]) / float(ours["mass"]))
    if len(ratios) < 2:
        return None
    k = ratios[0]
    if abs(k - 1.0) <= MATCH_RTOL or any(abs(r - k) > MATCH_RTOL * abs(k) for r in ratios):
        return None
    return k


def _merge_scaled(
    found: list[dict[str, Any]], body_table: Sequence[Mapping[str, Any]],
    aliases: Mapping[str, Sequence[str]] | None,
) -> list[dict[str, Any]]:
    """One cause (``masses_scaled``) in place of an engine's several body causes when
    it reads every mass by one factor; the bodies in their order of score."""
    out: list[dict[str, Any]] = []
    merged: dict[str, dict[str, Any]] = {}
    for c in found:
        engine = c["engine"]
        several = sum(1 for d in found if d["engine"] == engine and d["kind"] in BODY_KINDS) > 1
        k = mass_factor(body_table, engine, aliases) if several else None
        if c["kind"] not in BODY_KINDS or k is None:
            out.append(c)
            continue
        if engine not in merged:
            merged[engine] = _record(engine, "masses_scaled", [c["bodies"][0]], k, "× ours")
            merged[engine]["bodies"] = []
            out.append(merged[engine])
        m = merged[engine]
        m["bodies"].append(c["bodies"][0])
        m["quantities"] += [q for q in c["quantities"] if q not in m["quantities"]]
    for m in merged.values():
        m["id"] = f"{m['engine']}:masses_scaled:{m['bodies'][0]}"
    return out


def _record(
    engine: str, kind: str, bodies: list[str], amount: float | None, unit: str
) -> dict:
    return {
        "id": f"{engine}:{kind}:{bodies[0]}",
        "engine": engine,
        "kind": kind,
        "bodies": bodies,
        "elements": [],
        "amount": None if amount is None else float(amount),
        "unit": unit,
        "quantities": [],
        "text": "",
    }


def cause_text(c: Mapping[str, Any], quantities: bool = True) -> str:
    """One line: ``drake gives the massless link 'FL_FOOT' (...) 1 kg, on body
    'FL_LOWER_LEG': explains mass_matrix, gravity`` (``quantities=False``: without the
    list)."""
    if c.get("what"):
        return f"{c['engine']} builds otherwise than MuJoCo's compiler: {c['what']}" + (
            f": explains {', '.join(c['quantities'])}" if quantities and c.get("quantities")
            else "")
    what = _WHAT.get(str(c["kind"]), "differs at {link}: {amount:.3g}")
    amount = c["amount"] if c["amount"] is not None else float("nan")
    said = what.format(link=repr(c["bodies"][0]), amount=amount)
    on = f", on body {c['bodies'][1]!r}" if len(c["bodies"]) > 1 else ""
    if c["kind"] == "masses_scaled":
        on = f" of {len(c['bodies'])} bodies"
    listed = c.get("quantities") if quantities else None
    explained = f": explains {', '.join(listed)}" if listed else ""
    return f"{c.get('label') or c['engine']} {said}{on}{explained}"


def explains(cause: Mapping[str, Any], quantity: str, pair: str) -> bool:
    """Whether ``cause`` explains the failed comparison of ``quantity`` on ``pair``:
    the quantity is one it explains and its engine is one of the pair."""
    return quantity in cause.get("quantities", ()) and cause.get("engine") in pair.split("~")


Failed = tuple[str, str]


def group_failures(
    found: Sequence[Mapping[str, Any]], failed: Sequence[Failed]
) -> tuple[list[tuple[Mapping[str, Any], list[Failed]]], list[Failed]]:
    """The failed ``(quantity, pair)`` comparisons grouped by cause: each cause (in
    order) with the comparisons it explains (a comparison two causes explain is under
    both), and the comparisons no cause explains (each keeps its own annotation)."""
    groups = [(c, [f for f in failed if explains(c, *f)]) for c in found]
    groups = [(c, fs) for c, fs in groups if fs]
    covered = {f for _, fs in groups for f in fs}
    return groups, [f for f in failed if f not in covered]


def cause_block(c: Mapping[str, Any], failed: Sequence[Failed]) -> str:
    """Lines under a cause's annotation: where, the bodies affected, and the failed
    quantities with their pairs."""
    where = [
        f"{e['tag']} {e['name']!r}" + (f" line {e['line']}" if e.get("line") else "")
        for e in c.get("elements") or ()
    ]
    per_q: dict[str, list[str]] = {}
    for q, p in failed:
        per_q.setdefault(q, []).append(p)
    lines = [cause_text(c, quantities=False)]
    if where:
        lines.append("elements: " + "; ".join(where))
    lines.append("bodies: " + ", ".join(c["bodies"]))
    lines.append("quantities: " + "; ".join(f"{q} ({', '.join(ps)})" for q, ps in per_q.items()))
    return "\n".join(lines)


__all__ = [
    "BODY_KINDS",
    "CAUSE_RTOL",
    "DRAKE_MASSLESS_MASS",
    "KINEMATIC_QUANTITIES",
    "LENGTH_FLOOR",
    "MATCH_RTOL",
    "cause_block",
    "cause_text",
    "explains",
    "find_causes",
    "floor",
    "group_failures",
    "lever_arms",
    "mass_factor",
    "massless_with_inertia",
    "ranked_bodies",
    "robot_mass",
    "robot_size",
    "score",
]
