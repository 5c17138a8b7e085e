"""``mtr_dyn.report.fault_table``: the fault-injection table, one cell per reference
engine saying whether the pair ``mtr_dyn~<engine>`` caught the fault and by how many
orders over the tolerance; old rows without per-reference data say "not recorded"."""

from __future__ import annotations

from mtr_dyn.report.fault_table import fault_references, fault_rows, reference_cell


def _caught(orders: float) -> dict:
    return {"state": "caught", "quantity": "mass_matrix", "max_rel": 3e-4,
            "tolerance": 1e-10, "orders_above_tolerance": orders}


def test_the_columns_are_the_references_then_any_other_engine() -> None:
    rows = [{"by_reference": {"pinocchio": _caught(6.5), "tinyengine": _caught(1.0)}}, {}]
    refs = fault_references([])
    assert {"pinocchio", "mujoco", "drake"} <= set(refs) and "mtr_dyn" not in refs
    assert fault_references(rows) == [*refs, "tinyengine"]


def test_a_caught_cell_gives_the_orders_and_the_numbers_in_its_title() -> None:
    cell = reference_cell("mujoco", _caught(6.48))
    assert (cell["text"], cell["cls"]) == ("yes, 6.5", "caught")
    assert cell["title"].startswith("mtr_dyn~mujoco caught it: mass_matrix")
    assert "3.00e-04" in cell["title"] and "1.0e-10" in cell["title"]
    assert reference_cell("mujoco", _caught(float("inf")))["text"] == "yes, ∞"


def test_missed_not_compared_and_not_recorded_cells() -> None:
    missed = reference_cell("drake", {"state": "missed", "quantity": "gravity",
                                      "orders_above_tolerance": -2.0})
    assert (missed["text"], missed["cls"]) == ("no", "missed")
    assert "gravity, -2.0 orders" in missed["title"]
    nc = reference_cell("idyntree", {"state": "not_compared", "reason": "not installed"})
    assert (nc["text"], nc["cls"]) == ("not compared", "nc")
    assert nc["title"].endswith("not installed")
    assert reference_cell("idyntree", {"state": "?"})["title"].endswith("no reason given")
    assert reference_cell("drake", None) == {
        "text": "–", "cls": "nr", "title": "mtr_dyn~drake: not recorded in this table"}


def test_rows_have_one_cell_per_column_and_defaults_for_old_rows() -> None:
    rows = [
        {"fault": "sign of gravity", "robot": "panda", "caught": True,
         "caught_by_quantity": "gravity", "caught_by_pair": "mtr_dyn~pinocchio",
         "orders_above_tolerance": 9.04, "by_reference": {"pinocchio": _caught(9.04)}},
        {"description": "old row", "caught": False, "error": "engine refused"},
    ]
    out = fault_rows(rows)
    refs = fault_references(rows)
    assert [len(r["cells"]) for r in out] == [len(refs)] * 2
    first, old = out
    assert (first["description"], first["robot"], first["orders"]) == (
        "sign of gravity", "panda", "9.0")
    assert first["cells"][refs.index("pinocchio")]["cls"] == "caught"
    assert first["cells"][refs.index("mujoco")]["cls"] == "nr"
    assert (old["robot"], old["quantity"], old["pair"], old["orders"], old["note"]) == (
        "–", "–", "–", "–", "engine refused")
    assert old["caught"] is False and all(c["cls"] == "nr" for c in old["cells"])


def test_a_row_shows_the_body_the_check_named() -> None:
    (named, unnamed) = fault_rows([
        {"fault": "f", "robot": "r", "caught": True, "body": "link<1>"},
        {"fault": "g", "robot": "r", "caught": True},
    ])
    assert named["body"] == "link<1>" and unnamed["body"] == ""
