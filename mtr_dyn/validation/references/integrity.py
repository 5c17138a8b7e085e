"""Does a frozen reference file (format 3) say what it means? Its checks against itself,
its stored model and the installed engines, each a ``reference_file`` :class:`Drift`
whose ``where`` is the key it names.

* ``values``: not empty; ``values.mtr_dyn`` there; every quantity of each engine there;
* ``model`` rebuilds (:func:`~mtr_dyn.model.canonical.robot_from_canonical`) and hashes
  to ``provenance.dynamics_sha256``;
* ``bodies`` is the stored model's body table;
* ``layout`` (``floating_base``, nq, nv, ``dof_names``, ``jacobian_links``) is the
  stored model's (the base decides how the model file is read again); a swapped
  pair of names is named;
* ``robot`` is the file's name and, without ``--name`` (``provenance.name_given``
  false), the model's own name;
* ``provenance.versions.<engine>`` is the installed version of each engine with values;
* each installed engine is in ``values`` or ``engines_absent``, and an engine claimed
  absent does not load the model now;
* ``values.mtr_dyn`` is what ours computes from the stored model at the stored states
  (:func:`ours_reproduced`; this catches a model, hash and body table edited together).

Every function here is pure: it takes what was read and computed, and returns drifts.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from mtr_dyn.validation.references.drift import Drift, body_changes, relative_error
from mtr_dyn.validation.references.schema import REF_QUANTITIES, short_repr

OURS = "mtr_dyn"
KIND = "reference_file"
REFREEZE = "re-freeze it (mtr-dyn references update --urdf/--mjcf ... --force)"


def _fail(robot: str, key: str, detail: str) -> Drift:
    return Drift(robot, KIND, None, None, None, key, detail)


def values_present(robot: str, values: Mapping[str, Any]) -> list[Drift]:
    """``values`` not empty, ours there, and every frozen quantity in each engine's."""
    if not values:
        return [_fail(robot, "values", "is empty: nothing would be compared")]
    out = []
    if OURS not in values:
        out.append(_fail(robot, f"values.{OURS}", "missing; our values are what the "
                         "stored model is checked against"))
    for engine, by_q in values.items():
        out += [_fail(robot, f"values.{engine}.{q}", "missing")
                for q in REF_QUANTITIES if q not in by_q]
    return out


def swapped_pair(stored: Sequence[str], expected: Sequence[str]) -> tuple[str, str] | None:
    """The two names whose places are exchanged, when that is the only difference."""
    wrong = [i for i, (a, b) in enumerate(zip(stored, expected, strict=False)) if a != b]
    if len(stored) != len(expected) or len(wrong) != 2:
        return None
    i, j = wrong
    if stored[i] == expected[j] and stored[j] == expected[i]:
        return expected[i], expected[j]
    return None


def layout_matches(robot: str, layout: Mapping[str, Any], model: Any,
                   links: Sequence[str]) -> list[Drift]:
    """``layout.floating_base``, ``nq``, ``nv``, ``dof_names`` and ``jacobian_links``
    against the stored model's (``links``: its Jacobian links)."""
    out = []
    for key, want in (("floating_base", model.floating_base), ("nq", model.nq),
                      ("nv", model.nv)):
        if layout.get(key) != want:
            out.append(_fail(robot, f"layout.{key}",
                             f"is {layout.get(key)!r}, the stored model has {want}"))
    for key, want in (("dof_names", list(model.dof_names)), ("jacobian_links", list(links))):
        have = list(layout.get(key) or [])
        if have == want:
            continue
        pair = swapped_pair(have, want)
        if pair is not None:
            detail = (f"{pair[0]!r} and {pair[1]!r} are swapped against the stored model's "
                      "order (reports would name the wrong joint)")
        else:
            detail = f"is {short_repr(have, 120)}, the stored model has {short_repr(want, 120)}"
        out.append(_fail(robot, f"layout.{key}", detail))
    return out


def bodies_match(robot: str, stored: Sequence[Mapping[str, Any]],
                 of_model: Sequence[Mapping[str, Any]]) -> list[Drift]:
    """The stored body table against the one of the stored model."""
    out = []
    for body, prop, rel in body_changes(of_model, stored):  # relative to the model's
        if rel == float("inf"):  # a body in one table only
            what = f"is {'not in the stored model' if prop == 'added' else 'missing'}"
        else:
            what = f"{prop} differs from the stored model's by {rel:.3e} relative"
        out.append(_fail(robot, "bodies", f"body {body!r} {what}"))
    return out


def name_matches(robot: str, file_robot: str, name_given: bool, own: str | None) -> list[Drift]:
    """``robot`` against the file's name (``file_robot``: the robot that file name is
    for) and, when no name was given, the model's own name ``own`` (None: unknown)."""
    out = []
    if robot != file_robot:
        out.append(_fail(robot, "robot", f"is {robot!r}, but the file is named for "
                         f"{file_robot!r}"))
    if not name_given and own is not None and own != robot:
        out.append(_fail(robot, "robot", f"is {robot!r}, but the model's own name is "
                         f"{own!r} and no --name was given (provenance.name_given false)"))
    return out


def versions_match(robot: str, stored: Mapping[str, Any], installed: Mapping[str, str],
                   engines: Sequence[str]) -> list[Drift]:
    """``provenance.versions.<engine>`` of each engine with values against the installed
    one (an engine not installed now is reported by its missing values instead)."""
    return [
        _fail(robot, f"provenance.versions.{e}",
              f"is {stored.get(e)!r}, the installed {e} is {installed[e]}; after an engine "
              f"upgrade, {REFREEZE}")
        for e in engines
        if e != OURS and e in installed and stored.get(e) != installed[e]
    ]


def engines_accounted(robot: str, values: Mapping[str, Any], absent: Mapping[str, str],
                      installed: Sequence[str], loads_now: Sequence[str],
                      not_selected: str) -> list[Drift]:
    """Each installed engine in ``values`` or ``engines_absent``; an engine claimed absent
    that ``loads_now`` (it gave values today) is a FAIL, unless the file says it was
    left out on purpose (``not_selected``, the reason a freeze with ``engines=`` writes)."""
    out = []
    for e in installed:
        if e not in values and e not in absent:
            out.append(_fail(robot, f"values.{e}", f"missing: {e} is installed, and the file "
                             "has neither its values nor why it is absent (engines_absent)"))
        elif (e in absent and e not in values and e in loads_now
              and absent[e] != not_selected):
            out.append(_fail(robot, f"engines_absent.{e}",
                             f"says {short_repr(absent[e], 120)}, but {e} is installed and loads "
                             f"the model now; {REFREEZE}"))
    return out


def ours_reproduced(robot: str, stored: Mapping[str, Any], recomputed: Mapping[str, Any],
                    tolerance: Callable[[str], float]) -> list[Drift]:
    """``values.mtr_dyn`` against ours recomputed from the stored model at the stored
    states: a quantity beyond its tolerance means the stored model (with its hash and
    body table) or our values were edited, or ours changed."""
    out = []
    for q in REF_QUANTITIES:
        if q not in stored or q not in recomputed:
            continue
        err = relative_error(np.asarray(stored[q], float), np.asarray(recomputed[q], float))
        if err > tolerance(q):
            out.append(_fail(robot, f"values.{OURS}",
                             f"{q}: ours recomputed from the stored model differ by "
                             f"{err:.3e} relative (tolerance {tolerance(q):.0e}): the stored "
                             "model or values were edited, or ours changed"))
    return out


__all__ = [
    "bodies_match",
    "engines_accounted",
    "layout_matches",
    "name_matches",
    "ours_reproduced",
    "swapped_pair",
    "values_present",
    "versions_match",
]
