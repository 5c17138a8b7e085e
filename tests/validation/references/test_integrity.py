"""validation/references/integrity.py: each check of a reference file against itself,
its stored model and the installed engines, on hand-made inputs (the end-to-end
tamperings are in test_user.py)."""

from __future__ import annotations

import numpy as np

from mtr_dyn.io.textbook import textbook_arms
from mtr_dyn.validation.references import integrity

ROBOT = "arm"


def _keys(drifts) -> list[str]:
    assert all(d.kind == "reference_file" for d in drifts)
    return [d.where for d in drifts]


def test_values_present_names_each_missing_key() -> None:
    assert _keys(integrity.values_present(ROBOT, {})) == ["values"]
    full = dict.fromkeys(("mass_matrix", "bias_forces", "gravity", "jacobian"), [])
    assert integrity.values_present(ROBOT, {"mtr_dyn": full, "x": full}) == []
    partial = {"x": {k: v for k, v in full.items() if k != "gravity"}}
    assert _keys(integrity.values_present(ROBOT, partial)) == ["values.mtr_dyn",
                                                              "values.x.gravity"]


def test_swapped_pair_is_only_an_exchange() -> None:
    assert integrity.swapped_pair(["b", "a", "c"], ["a", "b", "c"]) == ("a", "b")
    assert integrity.swapped_pair(["a", "c", "b"], ["a", "b", "c"]) == ("b", "c")
    assert integrity.swapped_pair(["c", "a", "b"], ["a", "b", "c"]) is None  # a rotation
    assert integrity.swapped_pair(["a", "x", "c"], ["a", "b", "c"]) is None  # a rename
    assert integrity.swapped_pair(["b", "a"], ["a", "b", "c"]) is None


def test_layout_matches_the_model() -> None:
    robot = textbook_arms()["anthropomorphic_3r"]
    dofs = list(robot.dof_names)
    lay = {"floating_base": False, "nq": robot.nq, "nv": robot.nv, "dof_names": dofs,
           "jacobian_links": ["l1"]}
    assert integrity.layout_matches(ROBOT, lay, robot, ["l1"]) == []
    bad = {**lay, "floating_base": True, "nv": 4, "dof_names": [dofs[1], dofs[0], dofs[2]],
           "jacobian_links": []}
    found = integrity.layout_matches(ROBOT, bad, robot, ["l1"])
    assert _keys(found) == ["layout.floating_base", "layout.nv", "layout.dof_names",
                            "layout.jacobian_links"]
    assert f"{dofs[0]!r} and {dofs[1]!r} are swapped" in found[2].detail


def test_bodies_match_names_the_body_and_the_relative_change() -> None:
    row = {"body": "b", "mass": 2.0, "com": [0.0, 0.0, 0.0], "inertia": [1.0, 0, 0, 1.0, 0, 1.0]}
    (found,) = integrity.bodies_match(ROBOT, [{**row, "mass": 3.0}], [row])
    assert found.where == "bodies" and "body 'b' mass" in found.detail
    assert "5.000e-01 relative" in found.detail  # 1 kg on the model's 2 kg
    (gone,) = integrity.bodies_match(ROBOT, [], [row])
    assert "body 'b' is missing" in gone.detail
    assert integrity.bodies_match(ROBOT, [row], [row]) == []


def test_name_matches_the_file_and_the_model_unless_given() -> None:
    assert integrity.name_matches("a", "a", False, "a") == []
    assert _keys(integrity.name_matches("b", "a", False, "a")) == ["robot", "robot"]
    assert integrity.name_matches("left", "left", True, "a") == []  # --name given
    assert _keys(integrity.name_matches("left", "left", False, "a")) == ["robot"]


def test_versions_match_the_installed_ones() -> None:
    installed = {"pinocchio": "4.1.0", "mtr_dyn": "0.2.0"}
    stored = {"pinocchio": "3.0.0", "mtr_dyn": "0.1.0", "mujoco": "1.0"}
    (found,) = integrity.versions_match(ROBOT, stored, installed,
                                        ["mtr_dyn", "pinocchio", "mujoco"])
    assert found.where == "provenance.versions.pinocchio" and "re-freeze" in found.detail


def test_engines_accounted_for() -> None:
    values = {"mtr_dyn": {}, "p": {}}
    absent = {"m": "refused the model", "d": "left out"}
    found = integrity.engines_accounted(ROBOT, values, absent, ["p", "m", "d", "i"],
                                        ["p", "m", "d"], not_selected="left out")
    # m: claimed absent but loads now; d: left out on purpose; i: unaccounted for.
    assert _keys(found) == ["engines_absent.m", "values.i"]


def test_ours_reproduced_within_the_tolerance() -> None:
    stored = {"gravity": [[1.0, 2.0]]}
    assert integrity.ours_reproduced(ROBOT, stored, {"gravity": np.array([[1.0, 2.0]])},
                                     lambda _q: 1e-10) == []
    (found,) = integrity.ours_reproduced(ROBOT, stored, {"gravity": np.array([[1.0, 3.0]])},
                                         lambda _q: 1e-10)
    assert found.where == "values.mtr_dyn" and "gravity" in found.detail
