"""validation/references/budget.py: what a reference file of any model stores (the
Jacobians of the leaf links, as many states as fit the byte budget) and its text."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from helpers.long_chain import write_chain_urdf

import mtr_dyn
from mtr_dyn.validation.references.budget import (
    REFERENCE_BYTES_BUDGET,
    budget_note,
    document_bytes,
    fit_to_budget,
    keep_jacobian_links,
    leaf_links,
    link_rows,
    reference_text,
    states_within,
)

#: issue 23: a 260-dof chain's reference file was 191 MB; it must stay under 10 MB.
LONG_CHAIN_DOF = 260
ISSUE_BOUND_BYTES = 10_000_000


def test_leaf_links_of_a_hand_drawn_tree():
    # base(0) -> a(1) -> b(2), a(1) -> c(3) -> d(4): the leaves are b and d.
    bodies = ["base", "a", "b", "c", "d"]
    parents = [0, 1, 1, 3]  # of the children 1, 2, 3, 4
    assert leaf_links(bodies, parents, ["a", "b", "c", "d"]) == ["b", "d"]
    # A fixed-base robot without joints has no moving link.
    assert leaf_links(["base"], [], []) == []


def test_link_rows_are_six_per_link_in_the_kept_order():
    assert link_rows(["a", "b", "c"], ["c", "a"]) == [12, 13, 14, 15, 16, 17, 0, 1, 2, 3, 4, 5]


def test_keep_jacobian_links_cuts_the_rows_and_nothing_else():
    jac = np.arange(2 * 18 * 3, dtype=float).reshape(2, 18, 3)  # 2 states, 3 links, nv 3
    values = {"mtr_dyn": {"jacobian": jac.tolist(), "gravity": [[1.0, 2.0, 3.0]] * 2}}
    out = keep_jacobian_links(values, ["a", "b", "c"], ["b"])
    assert np.array_equal(np.asarray(out["mtr_dyn"]["jacobian"]), jac[:, 6:12, :])
    assert out["mtr_dyn"]["gravity"] == values["mtr_dyn"]["gravity"]
    assert keep_jacobian_links(values, ["a", "b", "c"], ["a", "b", "c"]) is values
    # A link the model no longer has: left as it is (verify then reports the shape).
    assert keep_jacobian_links(values, ["a", "b", "c"], ["z"]) is values


def test_reference_text_is_the_same_json_with_rows_on_one_line():
    doc = {"a": [[1.5, -2.0], [3.0, 1e-300]], "b": {"c": "x", "d": []}, "e": True}
    text = reference_text(doc)
    assert json.loads(text) == doc and text.endswith("}\n")
    assert "  [1.5, -2.0],\n" in text  # one row, one line
    with pytest.raises(ValueError):
        reference_text({"a": [float("nan")]})


def _document(states: int, nv: int, links: list[str]) -> dict:
    rng = np.random.default_rng(0)
    rows = 6 * len(links)
    value = {"mass_matrix": rng.standard_normal((states, nv, nv)).tolist(),
             "jacobian": rng.standard_normal((states, rows, nv)).tolist()}
    return {"layout": {"jacobian_links": links},
            "states": {"q": rng.standard_normal((states, nv)).tolist(),
                       "v": rng.standard_normal((states, nv)).tolist()},
            "values": {"mtr_dyn": value, "pinocchio": dict(value)}}


def test_states_within_keeps_as_many_as_fit_and_at_least_one():
    doc = _document(4, 6, ["a"])
    total = document_bytes(doc)
    assert states_within(doc, total) == 4
    two = document_bytes({**doc, "states": {k: v[:2] for k, v in doc["states"].items()},
                          "values": {e: {k: v[:2] for k, v in by.items()}
                                     for e, by in doc["values"].items()}})
    assert states_within(doc, two) == 2
    assert states_within(doc, 10) == 1


class _Chain:
    """The parts of a Robot :func:`fit_to_budget` reads: a chain base - l1 - l2 - l3."""

    bodies = [type("B", (), {"name": n})() for n in ("base", "l1", "l2", "l3")]
    joints = [type("J", (), {"parent": p})() for p in (0, 1, 2)]


def test_fit_to_budget_keeps_the_leaf_and_says_what_it_kept():
    doc = _document(4, 3, ["l1", "l2", "l3"])
    small = fit_to_budget(doc, _Chain(), budget=10)
    assert small["layout"]["jacobian_links"] == ["l3"]
    assert np.asarray(small["values"]["pinocchio"]["jacobian"]).shape == (1, 6, 3)
    assert np.array_equal(np.asarray(small["values"]["mtr_dyn"]["jacobian"])[0],
                          np.asarray(doc["values"]["mtr_dyn"]["jacobian"])[0, 12:18])
    assert len(small["states"]["q"]) == len(small["states"]["v"]) == 1
    assert small["stored"]["states_kept"] == 1 and small["stored"]["states_sampled"] == 4
    assert budget_note(small).startswith("kept 1 of 4 states: the file would exceed 10 bytes")
    roomy = fit_to_budget(doc, _Chain())
    assert len(roomy["states"]["q"]) == 4 and budget_note(roomy) is None


@pytest.mark.engines
def test_a_kinematic_change_above_the_leaf_still_moves_its_jacobian(tmp_path):
    """The leaf-only claim of the module: the origin of the second of three joints
    moved sideways (1 cm along y, across the first joint's z axis) shows in the stored
    Jacobian of the last link, the only one stored."""
    urdf = write_chain_urdf(tmp_path, 3)
    refs = tmp_path / "refs"
    assert mtr_dyn.references.freeze(urdf, refs, engines=[]).written
    assert json.loads((refs / "chain.json").read_text())["layout"]["jacobian_links"] == ["l3"]
    text = urdf.read_text()
    first, second, rest = text.split('<origin xyz="0.1 0 0"/>', 2)
    urdf.write_text(first + '<origin xyz="0.1 0 0"/>' + second + '<origin xyz="0.1 0.01 0"/>'
                    + rest)
    report = mtr_dyn.references.verify(refs)
    assert report.exit_code == 1
    assert "jacobian" in {d.quantity for d in report.drifts}


@pytest.mark.engines
def test_a_long_chain_reference_stays_under_the_budget(tmp_path):
    """issue 23: 260 dof, every installed engine: 189,810,193 bytes before the budget
    (every link's Jacobian at 4 states, a number per line); it verifies clean after."""
    urdf = write_chain_urdf(tmp_path, LONG_CHAIN_DOF)
    refs = tmp_path / "refs"
    report = mtr_dyn.references.freeze(urdf, refs)
    path = refs / "chain.json"
    size = path.stat().st_size
    assert report.written and size <= REFERENCE_BYTES_BUDGET < ISSUE_BOUND_BYTES
    doc = json.loads(path.read_text())
    assert doc["layout"]["jacobian_links"] == [f"l{LONG_CHAIN_DOF}"]
    assert doc["stored"]["states_kept"] >= 1
    assert len(doc["states"]["q"]) == doc["stored"]["states_kept"]
    assert mtr_dyn.references.verify(refs).exit_code == 0


def test_the_helper_chain_has_the_dof_it_says(tmp_path):
    urdf = write_chain_urdf(tmp_path, 5)
    assert len(re.findall(r'type="revolute"', urdf.read_text())) == 5
    assert mtr_dyn.load_urdf(str(urdf)).nv == 5
    assert Path(urdf).stem == "chain"
