"""The vote: per robot and quantity, which implementations agree, and which one is odd.

A pair comparison says only that two implementations differ, not which one is wrong.
With several independent implementations, the ones that agree outvote the others:

* the voters of a quantity are the implementations in at least one of its compared
  pairs; two agree when their pair ``passed`` (a pair not compared is not agreement);
* the majority is the largest group in which every pair agrees (a maximum clique of
  the agreement graph), when it is unique and has more than half the voters;
* verdicts: ``agree`` (all voters in one group), ``odd_one_out`` (all but one),
  ``minority`` (a majority, and two or more outside it), ``no_majority`` (no unique
  group of more than half, e.g. 2 + 2 + 1), ``too_few`` (fewer than
  :data:`MIN_VOTERS`: a pair that disagrees cannot say who is wrong);
* ``reference_decides``: an MJCF file (``source="mjcf"``) whose vote has no majority.
  MuJoCo's compiler defines the format (:data:`~mtr_dyn.engines.base.MJCF_REFERENCE`),
  so its compiled model breaks the tie: the vote names every implementation whose pair
  with MuJoCo failed (``minority``, ``reference``: the engine that decided). A URDF has
  no such author and keeps ``no_majority``.

Pure functions over :class:`~.results.Comparison` lists and the per-body table.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from mtr_dyn.engines.base import AS_LOADED_ENGINE, MJCF_REFERENCE
from mtr_dyn.validation.causes import ranked_bodies
from mtr_dyn.validation.results import IMPLEMENTATIONS, QUANTITIES, Comparison
from mtr_dyn.validation.sources import AS_LOADED

#: Fewest voters for a verdict on who is wrong: with two, a disagreement is symmetric.
MIN_VOTERS = 3
#: The verdict of a tie that the format's author breaks (an MJCF file: MuJoCo).
REFERENCE_DECIDES = "reference_decides"
VERDICTS: tuple[str, ...] = (
    "agree", "odd_one_out", "minority", "no_majority", "too_few", REFERENCE_DECIDES,
)
#: Verdicts that name who differs (``minority``), against a majority or the reference.
NAMING_VERDICTS: tuple[str, ...] = ("odd_one_out", "minority", REFERENCE_DECIDES)
#: Source kind (:data:`mtr_dyn.validation.sources.MJCF`, not imported: the vote sits
#: below the sources) whose format has an author whose compiled model breaks ties.
_MJCF_SOURCE = "mjcf"
_WORDS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five"}


def count_word(n: int) -> str:
    """``2 -> "two"`` up to five, digits beyond."""
    return _WORDS.get(n, str(n))


def label(name: str, source: str | None = None) -> str:
    """How a vote names an implementation: as it is, except an as-loaded row's Pinocchio,
    which is the model the robot's loader built (``pinocchio (the loader's model)``)."""
    if source == AS_LOADED and name == AS_LOADED_ENGINE:
        return f"{name} (the loader's model)"
    return name


def names_text(names: Sequence[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _ordered(names: Iterable[str]) -> list[str]:
    """Implementations in IMPLEMENTATIONS order (unknown names last, sorted)."""
    known = {n: i for i, n in enumerate(IMPLEMENTATIONS)}
    return sorted(set(names), key=lambda n: (known.get(n, len(known)), n))


def _largest_cliques(members: Sequence[str], agree: set[frozenset[str]]) -> list[list[str]]:
    """Every largest group of ``members`` in which each pair agrees (n <= 5: brute force)."""
    for size in range(len(members), 0, -1):
        found = [
            list(group)
            for group in itertools.combinations(members, size)
            if all(frozenset(p) in agree for p in itertools.combinations(group, 2))
        ]
        if found:
            return found
    return []


def _partition(members: Sequence[str], agree: set[frozenset[str]], first: list[str] | None):
    """Groups covering ``members``: ``first`` (if given), then largest cliques greedily."""
    groups = [first] if first else []
    rest = [m for m in members if not first or m not in first]
    while rest:
        group = _largest_cliques(rest, agree)[0]
        groups.append(group)
        rest = [m for m in rest if m not in group]
    return sorted(groups, key=len, reverse=True)  # stable: the majority stays first


def odd_bodies(
    body_table: Sequence[Mapping[str, Any]],
    odd: Sequence[str],
    majority: Sequence[str],
    aliases: Mapping[str, Sequence[str]] | None = None,
) -> list[str]:
    """Bodies whose model explains the minority ``odd``, the largest difference at the
    robot's scale first (:func:`.causes.ranked_bodies`: kg·m² against the robot's mass
    and size, above its floor; not the relative difference, where a 1e-66 inertia that
    is 1e-18 off outranks a 2 kg error).

    A row's ``differs`` lists the sources that differ from mtr_dyn. A reference engine
    is explained by a row that lists it (or one of its ``aliases``: an as-loaded row's
    Pinocchio is the loader's model, column ``as_loaded``); mtr_dyn by a row where
    every majority engine with a column differs from it.
    """
    return list(dict.fromkeys(
        body for _, body, _ in ranked_bodies(body_table, odd, majority, aliases)
    ))


def _reference_group(
    members: Sequence[str], agree: set[frozenset[str]], compared: set[frozenset[str]],
    reference: str,
) -> tuple[list[str], list[str]]:
    """(``reference`` and the members whose pair with it passed, the members whose pair
    with it was compared and failed); a member never compared with it is in neither."""
    with_ref = [m for m in members if m == reference or frozenset((m, reference)) in agree]
    differ = [
        m for m in members
        if m != reference and frozenset((m, reference)) in compared - agree
    ]
    return with_ref, differ


def vote(
    quantity: str,
    comparisons: Sequence[Comparison],
    body_table: Sequence[Mapping[str, Any]] = (),
    aliases: Mapping[str, Sequence[str]] | None = None,
    named: Mapping[str, Sequence[str]] | None = None,
    *,
    source: str | None = None,
) -> dict[str, Any] | None:
    """The vote on one quantity (see the module docstring), or None if no pair
    compared it. Keys as in the results JSON: quantity, verdict, groups, odd,
    minority, worst_pair, worst_rel, tolerance, body, amount, text, reference (the
    engine whose model broke a tie, else None).

    ``named``: engine -> bodies that a parser-difference finding names for it (what
    MuJoCo, the reference for an MJCF file, and that engine read differently: joint
    placements, armature), used where the inertia table explains nothing.
    ``source``: the row's source kind; ``"mjcf"`` lets MuJoCo break a tie (None: no
    format author, as for a URDF).
    """
    comps = [c for c in comparisons if c.quantity == quantity]
    if not comps:
        return None
    members = _ordered(n for c in comps for n in c.pair.split("~"))
    agree = {frozenset(c.pair.split("~")) for c in comps if c.passed}
    compared = {frozenset(c.pair.split("~")) for c in comps}
    worst = max(comps, key=lambda c: c.max_rel / c.tolerance)
    best = _largest_cliques(members, agree)
    n, k = len(members), len(best[0])
    majority: list[str] | None = None
    if n < MIN_VOTERS:
        verdict = "too_few"
    elif k == n:
        verdict, majority = "agree", best[0]
    elif len(best) == 1 and 2 * k > n:
        verdict, majority = ("odd_one_out" if n - k == 1 else "minority"), best[0]
    else:
        verdict = "no_majority"
    groups = _partition(members, agree, majority)
    minority = [m for m in members if majority is not None and m not in majority]
    reference = None
    if verdict == "no_majority" and source == _MJCF_SOURCE and MJCF_REFERENCE.name in members:
        with_ref, differ = _reference_group(members, agree, compared, MJCF_REFERENCE.name)
        if differ:  # a tie among implementations that all match MuJoCo names no one
            verdict, reference = REFERENCE_DECIDES, MJCF_REFERENCE.name
            majority, minority = with_ref, differ
    out: dict[str, Any] = {
        "quantity": quantity,
        "verdict": verdict,
        "groups": groups,
        "odd": minority[0] if verdict == "odd_one_out" else None,
        "minority": minority,
        "worst_pair": worst.pair,
        "worst_rel": worst.max_rel,
        "tolerance": worst.tolerance,
        "body": None,
        "amount": None,
        "text": "",
        "reference": reference,
    }
    extra = ""
    if minority and majority is not None:
        against = [
            c.max_rel
            for c in comps
            if len(set(c.pair.split("~")) & set(minority)) == 1
            and set(c.pair.split("~")) & set(majority)
        ]
        out["amount"] = min(against) if against else None
        bodies = odd_bodies(body_table, minority, majority, aliases)
        if not bodies and named and MJCF_REFERENCE.name in majority:
            bodies = list(dict.fromkeys(b for m in minority for b in named.get(m, ())))
        if bodies:
            out["body"] = bodies[0]
            more = f" and {len(bodies) - 1} more" if len(bodies) > 1 else ""
            extra = f", body {bodies[0]!r}{more}"
    out["text"] = _text(out, members, extra, source)
    return out


def _text(v: Mapping[str, Any], members: Sequence[str], extra: str, source: str | None) -> str:
    q, worst = v["quantity"], f"{v['worst_rel']:.1e} ({v['worst_pair']})"
    if v["verdict"] == "agree":
        return f"all {count_word(len(members))} agree: {q}, worst {worst}"
    if v["verdict"] == REFERENCE_DECIDES:
        groups = " | ".join("+".join(g) for g in v["groups"])
        amount = f", {v['amount']:.1e}" if v["amount"] is not None else ""
        return (
            f"{reference_words(v)}: {q}{extra}{amount} "
            f"(no majority among {count_word(len(members))}: {groups})"
        )
    if v["verdict"] in ("odd_one_out", "minority"):
        minority = v["minority"]
        verb = "differs" if len(minority) == 1 else "differ"
        others = count_word(len(members) - len(minority))
        amount = f", {v['amount']:.1e}" if v["amount"] is not None else ""
        shown = [label(m, source) for m in minority]
        return f"{names_text(shown)} {verb} from the other {others}: {q}{extra}{amount}"
    if v["verdict"] == "no_majority":
        groups = " | ".join("+".join(g) for g in v["groups"])
        return f"no majority among {count_word(len(members))}: {q}, groups {groups}, worst {worst}"
    a, b = members[0], members[-1]
    if len(v["groups"]) == 1:
        return f"too few to vote: {q} compared only by {a} and {b}, which agree"
    return (
        f"too few to vote: {q} compared only by {a} and {b}, which differ by {worst}: "
        "two cannot say which is wrong"
    )


def reference_words(v: Mapping[str, Any]) -> str:
    """``MuJoCo's compiler defines MJCF: pinocchio and drake differ from it`` (a
    ``reference_decides`` vote)."""
    minority = list(v["minority"])
    verb = "differs" if len(minority) == 1 else "differ"
    return f"{_reference_title(v)} defines MJCF: {names_text(minority)} {verb} from it"


def _reference_title(v: Mapping[str, Any]) -> str:
    """``MuJoCo's compiler`` for the vote's reference (the record's title)."""
    name = v.get("reference") or MJCF_REFERENCE.name
    title = MJCF_REFERENCE.title if name == MJCF_REFERENCE.name else name
    return f"{title}'s compiler"


def votes(
    comparisons: Sequence[Comparison],
    body_table: Sequence[Mapping[str, Any]] = (),
    aliases: Mapping[str, Sequence[str]] | None = None,
    named: Mapping[str, Sequence[str]] | None = None,
    *,
    source: str | None = None,
) -> list[dict[str, Any]]:
    """One vote per quantity that some pair compared, in QUANTITIES order (``source``:
    see :func:`vote`)."""
    out = [vote(q, comparisons, body_table, aliases, named, source=source) for q in QUANTITIES]
    return [v for v in out if v is not None]


def vote_cause(v: Mapping[str, Any] | None, pair: str) -> str | None:
    """What the vote says about a failed ``pair``, as a cause in a finding, or None."""
    if v is None:
        return None
    names = set(pair.split("~"))
    minority = list(v["minority"])
    if v["verdict"] in ("odd_one_out", "minority") and names & set(minority):
        others = count_word(sum(len(g) for g in v["groups"]) - len(minority))
        verb = "differs" if len(minority) == 1 else "differ"
        return f"{names_text(minority)} {verb} from the other {others}, which agree"
    if v["verdict"] == REFERENCE_DECIDES and names & set(minority):
        return reference_words(v) + " (no majority: " + " | ".join(
            "+".join(g) for g in v["groups"]) + ")"
    if v["verdict"] == "no_majority":
        return "no majority: " + " | ".join("+".join(g) for g in v["groups"])
    return None
