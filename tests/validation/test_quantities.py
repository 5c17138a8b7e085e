"""The table of quantities (``mtr_dyn.validation.quantities``) held to its laws.

Each law is a function that lists the violations of a table; every test runs it on the
real table (no violation) and on a table broken on purpose (a violation), so a law that
could never fail would fail here.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
from collections.abc import Sequence

import numpy as np
import pytest

from mtr_dyn.dynamics.terms import Terms, evaluate
from mtr_dyn.io.textbook import planar_elbow
from mtr_dyn.validation import quantities
from mtr_dyn.validation.quantities import TABLE, Quantity
from mtr_dyn.validation.sampling import sample_states


def _adapter_classes() -> dict[str, type]:
    """The four adapter classes (their modules import the engines lazily)."""
    from mtr_dyn.engines.drake.adapter import DrakeRobot
    from mtr_dyn.engines.idyntree.adapter import IDynTreeRobot
    from mtr_dyn.engines.mujoco.adapter import MujocoRobot
    from mtr_dyn.engines.pinocchio.adapter import PinocchioRobot

    return {"pinocchio": PinocchioRobot, "mujoco": MujocoRobot, "drake": DrakeRobot,
            "idyntree": IDynTreeRobot}


def _broken(name: str, **change: object) -> tuple[Quantity, ...]:
    """The table with one record changed."""
    return tuple(dataclasses.replace(r, **change) if r.name == name else r for r in TABLE)


def _small_batch() -> tuple:
    robot = planar_elbow()
    q, v, a = sample_states(robot, 3, 0)
    return robot, q, v, a, evaluate(robot, q, v, a).tau


# ----------------------------------------------------------------------- laws --
def unique_names(table: Sequence[Quantity]) -> list[str]:
    names = [r.name for r in table]
    return sorted({n for n in names if names.count(n) > 1})


def order_differs(table: Sequence[Quantity], observed: Sequence[str]) -> list[str]:
    names = [r.name for r in table]
    return [] if names == list(observed) else [f"table {names} != document {list(observed)}"]


def ours_missing(table: Sequence[Quantity], terms: Terms, batch: tuple) -> list[str]:
    """Ours must come from exactly one place, a Terms field (or a function of the
    Terms) or the derivatives, and give an array for the batch."""
    fields = {f.name for f in dataclasses.fields(Terms)}
    bad = []
    for r in table:
        if (r.terms is None) == (r.from_derivatives is None):
            bad.append(f"{r.name}: needs exactly one of terms, from_derivatives")
        elif isinstance(r.terms, str) and r.terms not in fields:
            bad.append(f"{r.name}: Terms has no field {r.terms!r}")
        else:
            value = r.ours(terms) if r.terms is not None else r.from_derivatives(*batch)
            if np.asarray(value).shape[:1] != (len(batch[1]),):
                bad.append(f"{r.name}: ours is not one value per sample")
    return bad


def methods_missing(table: Sequence[Quantity], classes: dict[str, type]) -> list[str]:
    """Every engine adapter has the record's method, taking the record's arguments."""
    bad = []
    for r in table:
        for engine, cls in classes.items():
            f = getattr(cls, r.method, None)
            if not callable(f):
                bad.append(f"{engine}: {cls.__name__} has no {r.method}")
                continue
            params = list(inspect.signature(f).parameters)[1:]  # without self
            if len(params) != len(r.arguments):
                bad.append(f"{engine}: {cls.__name__}.{r.method}{tuple(params)} is not called "
                           f"with {r.arguments}")
    return bad


def bad_kinds(table: Sequence[Quantity]) -> list[str]:
    """Arguments, stacking, scale, what it carries and fault groups are known names."""
    bad = []
    for r in table:
        bad += [f"{r.name}: argument {a!r}" for a in r.arguments if a not in quantities.ARGUMENTS]
        bad += [f"{r.name}: stack {r.stack!r}"] if r.stack not in quantities.STACKINGS else []
        bad += [f"{r.name}: floor {r.floor!r}"] if r.floor not in quantities.SCALES else []
        bad += [f"{r.name}: carries {r.carries!r}"] if r.carries not in quantities.CARRIES else []
        bad += [f"{r.name}: group {g!r}" for g in r.fault_groups
                if g not in quantities.FAULT_GROUPS]
    names = [r.name for r in table]
    bad += [f"group {g!r} is not a quantity of its own group" for g in quantities.FAULT_GROUPS
            if g not in names or g not in next(r for r in table if r.name == g).fault_groups]
    return bad


def bad_tolerances(table: Sequence[Quantity]) -> list[str]:
    return [f"{r.name}: tolerance {r.tolerance!r}" for r in table
            if not (isinstance(r.tolerance, float) and math.isfinite(r.tolerance)
                    and r.tolerance > 0)]


def bad_floors(floors: dict[str, float], table: Sequence[Quantity]) -> list[str]:
    """``compare.quantity_floors`` gives every quantity a finite floor >= 0."""
    bad = [f"{r.name}: no floor" for r in table if r.name not in floors]
    return bad + [f"{k}: floor {x!r}" for k, x in floors.items()
                  if not (math.isfinite(x) and x >= 0)]


def not_sentences(table: Sequence[Quantity]) -> list[str]:
    """Every reason is a sentence: a capital letter first, a full stop last, words."""

    def sentence(text: object) -> bool:
        return (isinstance(text, str) and len(text.split()) >= 3 and text[0].isupper()
                and text.rstrip().endswith("."))

    texts = [(f"{r.name}.{k}", getattr(r, k)) for r in table
             for k in ("tolerance_reason", "floor_reason")]
    texts += [(f"fault group {g}", t) for g, t in quantities.FAULT_GROUPS.items()]
    return [name for name, text in texts if not sentence(text)]


# ---------------------------------------------------------------------- tests --
def test_names_unique():
    assert unique_names(TABLE) == []
    assert unique_names(TABLE + TABLE[:1]) == [TABLE[0].name]


@pytest.mark.engines
def test_order_is_the_documents():
    """The order of the quantities in the document of a check of panda (its tolerances,
    and the comparisons of a pair): the table's."""
    from mtr_dyn.validation import results_document, sources_by_name
    from mtr_dyn.validation.check import check_robot

    res = check_robot(sources_by_name(["panda"])[0], samples=2, engines=("pinocchio",))
    doc = results_document([res.to_json()], 0, 2, engines=("pinocchio",))
    robot = doc["robots"][0]
    assert robot["not_compared"] == []  # so the pair's comparisons hold every quantity
    pair = [c["quantity"] for c in robot["comparisons"] if c["pair"] == "mtr_dyn~pinocchio"]
    assert order_differs(TABLE, pair) == []
    assert order_differs(TABLE, list(doc["tolerances"])) == []
    swapped = (TABLE[1], TABLE[0], *TABLE[2:])
    assert order_differs(swapped, pair)


def test_ours_has_every_quantity():
    from mtr_dyn.validation.evaluate import evaluate_ours

    assert list(evaluate_ours(*_small_batch())) == [
        *(r.name for r in TABLE if r.derivative), *(r.name for r in TABLE if not r.derivative)
    ]


def test_ours_comes_from_terms_or_the_derivatives():
    batch = _small_batch()
    robot, q, v, a, tau = batch
    terms = evaluate(robot, q, v, a, tau)
    assert ours_missing(TABLE, terms, batch) == []
    assert ours_missing(_broken("gravity", terms="grav"), terms, batch) == [
        "gravity: Terms has no field 'grav'"
    ]
    assert ours_missing(_broken("jacobian", from_derivatives=lambda *x: 0), terms, batch)


def test_every_adapter_has_every_method():
    classes = _adapter_classes()
    assert methods_missing(TABLE, classes) == []
    assert methods_missing(_broken("gravity", method="gravity_vector"), classes)
    assert methods_missing(_broken("coriolis", arguments=("q",)), classes)


def test_known_kinds():
    assert bad_kinds(TABLE) == []
    assert bad_kinds(_broken("jacobian", stack="columnz", fault_groups=("nope",)))
    assert bad_kinds(_broken("coriolis", fault_groups=()))  # its own group lost


def test_tolerances_positive_and_finite():
    assert bad_tolerances(TABLE) == []
    assert bad_tolerances(_broken("gravity", tolerance=0.0))
    assert bad_tolerances(_broken("gravity", tolerance=math.inf))


def test_floors_non_negative():
    from mtr_dyn.validation.compare import quantity_floors

    robot, q, *_ = _small_batch()
    D = evaluate(robot, q, np.zeros_like(q)).D
    assert bad_floors(quantity_floors(robot, q, D), TABLE) == []
    assert bad_floors({"gravity": -1.0}, TABLE)


def test_reasons_are_sentences():
    assert not_sentences(TABLE) == []
    assert not_sentences(_broken("gravity", floor_reason="")) == ["gravity.floor_reason"]
    assert not_sentences(_broken("gravity", tolerance_reason="because")) == [
        "gravity.tolerance_reason"
    ]


def test_views_and_groups():
    """The old names are views of the table, and the faults' groups are the table's."""
    from mtr_dyn.validation import results
    from mtr_dyn.validation.faults import injection

    assert results.QUANTITIES == quantities.NAMES
    assert list(results.TOLERANCES.items()) == [(r.name, r.tolerance) for r in TABLE]
    assert results.DERIVATIVE_QUANTITIES == tuple(r.name for r in TABLE if r.derivative)
    known = set(quantities.NAMES) | {"pseudo_inverse"}  # the pseudo-inverse: its own check
    for fault in injection.FAULTS + injection.BALL_FAULTS:
        assert set(fault.quantities) <= known, fault.name
