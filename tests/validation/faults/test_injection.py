"""Sensitivity: each textbook mistake of mtr_dyn.faults is caught by the cross-check.

The unmodified code agrees with every engine on every robot the faults use; each
fault, injected alone, makes at least one of its own quantities fail against an
engine, and each reference engine that can see the fault catches it in its pair
mtr_dyn~engine (one column per reference). The table (fault, robot, quantity, pair,
orders above tolerance, per-reference columns) is written to
tests/artifacts/fault_injection.json for the closing note and the report.
"""

from __future__ import annotations

import json
import os
import tempfile

import numpy as np
import pytest
from helpers.paths import TESTS

from mtr_dyn import validation as cc
from mtr_dyn.validation.faults import injection as faults

pytestmark = pytest.mark.engines

SAMPLES = 4
SEED = 0
ARTIFACT = TESTS / "artifacts" / "fault_injection.json"
ROBOTS = sorted({r for f in faults.FAULTS for r in f.robots})
# lecture_mass_gravity without a mistake against the library: both sum the same
# per-body terms (a few flops each) over at most ~30 bodies; 1e-13 relative
# (Frobenius / 2-norm) is ~450 eps, far below any mistake (≥ 1e-6 here).
SAME_FORMULA_RTOL = 1e-13
# A mistake must show at least this many orders above the 1e-10 tolerance: an error
# of 1e-6 relative, i.e. a formula slip and not round-off (see validation.TOLERANCES).
MIN_ORDERS = 4.0
# Against a finite-difference reference (MuJoCo's derivatives, MUJOCO_FD_RTOL = 1e-5,
# five orders above 1e-10) a caught derivative fault must still be 3 orders above
# that tolerance: 1e-2 relative, a formula slip and not finite-difference error.
MIN_FD_ORDERS = 3.0
#: (fault, reference engine) pairs where the engine cannot see the fault by
#: construction; everywhere else a loaded reference must catch it. Where an engine is
#: listed, its column must say "missed" (or "not compared"), never "caught": a change
#: shows here.
INVISIBLE: dict[tuple[str, str], str] = {
    **{("continuous_from_cos", e): "the mistake is in the map to Pinocchio's (cos θ, sin θ); "
       "this engine stores a continuous joint's θ" for e in ("mujoco", "drake", "idyntree")},
    **{("joints_by_position", e): "this engine's joint order on a1 is ours: by position and "
       "by name give the same map (measured; iDynTree's and Pinocchio's differ, and catch it)"
       for e in ("mujoco", "drake")},
    **{("loader_root_rotation_ignored", e): "the as-loaded row builds this engine with our "
       "model's gravity, which the fault changes" for e in ("mujoco", "drake", "idyntree")},
}


#: Robots of the table that Pinocchio's MJCF parser reads only in part: it keeps the
#: world's first subtree (measured, pin 4.1.0), so a forest's row is "disagree" by
#: structure, with no failed comparison, and Pinocchio compares nothing there.
FIRST_SUBTREE_ONLY = {"dm_control/ball_in_cup"}


#: Faults seen only in the derivatives: they need an engine's derivatives to be caught.
DERIVATIVE_FAULTS = {"dD_term_dropped"}


def _needs_engine_derivatives(fault: str) -> None:
    from mtr_dyn.engines.pinocchio.adapter import PinocchioRobot

    if fault in DERIVATIVE_FAULTS and not hasattr(PinocchioRobot, "inverse_dynamics_derivatives"):
        pytest.skip("Pinocchio's adapter has no derivatives yet (the engines side of issue 14); "
                    "tests/validation/test_check_derivatives.py catches it against exact fake ones")


def _finite_differences(engine: str, col: dict) -> bool:
    """Whether ``col`` (a by_reference column) is a derivative compared with an engine
    whose derivatives are finite differences (MuJoCo's adapter says so)."""
    from mtr_dyn.engines.mujoco.adapter import MujocoRobot
    from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES

    method = getattr(MujocoRobot, "derivative_method", None)
    fd = engine == "mujoco" and method == "finite differences"
    return fd and col.get("quantity") in DERIVATIVE_QUANTITIES


@pytest.fixture(scope="module")
def table() -> list[dict]:
    rows = faults.run_fault_injection(samples=SAMPLES, seed=SEED)
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=ARTIFACT.parent, suffix=".json.tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump({"samples": SAMPLES, "seed": SEED, "faults": rows}, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, ARTIFACT)
    return rows


def test_catalogue_covers_the_issue():
    names = {f.name for f in faults.FAULTS}
    assert names == {
        "christoffel_index_slip", "pinv_transposed_svd", "inertia_not_rotated",
        "inertia_about_origin", "inertial_rpy_ignored", "gravity_sign", "z_i_for_z_im1",
        "quaternion_wxyz", "base_velocity_world", "armature_ignored",
        "continuous_from_cos", "joints_by_position", "mjcf_quat_xyzw", "dD_term_dropped",
        "loader_root_rotation_ignored", "ball_velocity_parent_frame", "forest_trees_chained",
    }
    for f in faults.FAULTS:
        assert f.robots and f.quantities and f.description


@pytest.mark.parametrize("robot", ROBOTS)
def test_unmodified_code_passes(robot):
    (row,) = faults.run_baseline([robot], SAMPLES, SEED)
    assert row["status"] == ("disagree" if robot in FIRST_SUBTREE_ONLY else "agree"), row
    assert not row["caught"], row["failed"]


@pytest.mark.parametrize("robot", ["panda", "solo12", "talos_arm", "tiago_pro"])
def test_lecture_reimplementation_is_the_library(robot):
    """Without a mistake, the faults' own D, g, J equal the library's to round-off, so a
    formula fault differs from the library by the mistake alone."""
    src = cc.standard_sources([robot])[0]
    model = cc.load_source_model(src)
    q, v, a = cc.sample_states(model, 3, 1)
    out = cc.evaluate_ours(model, q, v, a, np.zeros_like(v))
    D, g, J = faults.lecture_mass_gravity(model, q)
    for mine, theirs in ((D, out["mass_matrix"]), (g, out["gravity"]), (J, out["jacobian"])):
        err = np.linalg.norm(mine - theirs) / np.linalg.norm(theirs)
        assert err <= SAME_FORMULA_RTOL


@pytest.mark.parametrize("fault", [f.name for f in faults.FAULTS])
def test_fault_is_caught_by_its_quantity(table, fault):
    _needs_engine_derivatives(fault)
    rows = [r for r in table if r["fault"] == fault]
    assert rows
    for row in rows:
        assert row.get("error") is None, row
        assert row["caught"], row
        assert row["caught_by_expected"], (row["failed"], row["expected_quantities"])
        assert row["caught_by_quantity"] in row["expected_quantities"] + [
            q for q, _ in row["failed"]
        ]
        assert row["orders_above_tolerance"] >= MIN_ORDERS, row


def test_one_column_per_reference_engine(table):
    """Every row has a column for each reference engine; a loaded engine's column says
    caught or missed (or that its pair compared none of the fault's quantities), an
    engine that gave no values says not compared with the reason."""
    for row in table:
        if row["robot"] is None:
            continue
        cols = row["by_reference"]
        assert set(faults.REFERENCES) <= set(cols), row["fault"]
        for engine, col in cols.items():
            assert col["pair"] == f"mtr_dyn~{engine}"
            if engine not in row["engines_loaded"]:
                assert col["state"] == "not compared" and col["reason"], (row["fault"], col)
            elif col["state"] == "not compared":
                assert "compared none of the fault's quantities" in col["reason"], col
            else:
                assert col["state"] in ("caught", "missed"), col


def test_reference_columns_agree_with_the_failed_comparisons(table):
    """A column says caught exactly when a comparison of its pair failed, with the
    orders of the worst failing one (the table's own numbers, not a second opinion)."""
    for row in table:
        if row["robot"] is None:
            continue
        failed_pairs = {p for _, p in row["failed"]}
        for engine, col in row["by_reference"].items():
            assert (col["state"] == "caught") == (col["pair"] in failed_pairs), (row, engine)
            if col["state"] == "caught":
                assert [col["quantity"], col["pair"]] in row["failed"]
                assert col["orders_above_tolerance"] == pytest.approx(
                    np.log10(col["max_rel"] / col["tolerance"]))


@pytest.mark.parametrize("fault", [f.name for f in faults.FAULTS])
def test_fault_is_caught_by_each_reference_that_can_see_it(table, fault):
    _needs_engine_derivatives(fault)
    rows = [r for r in table if r["fault"] == fault]
    for row in rows:
        for engine, col in row["by_reference"].items():
            if engine not in row["engines_loaded"] or col["state"] == "not compared":
                continue
            if (fault, engine) in INVISIBLE:
                assert col["state"] == "missed", (engine, col, INVISIBLE[(fault, engine)])
            else:
                assert col["state"] == "caught", (engine, col)
                least = MIN_FD_ORDERS if _finite_differences(engine, col) else MIN_ORDERS
                assert col["orders_above_tolerance"] >= least, (engine, col)
        # Pinocchio sees every fault of the table (the pseudo-inverse is checked with it)
        # where it reads the whole model.
        if row["robot"] not in FIRST_SUBTREE_ONLY:
            assert row["by_reference"]["pinocchio"]["state"] == "caught", row


def test_patches_are_undone(table):
    """After the whole table has run, the library is the unmodified one (the faults
    wrap members of an Implementations; tests/validation/test_implementations.py)."""
    from mtr_dyn.engines import conventions
    from mtr_dyn.kinematics import pseudoinverse

    assert cc.evaluate.evaluate_ours.__module__ == "mtr_dyn.validation.evaluate"
    assert cc.sources.load_source_model.__module__ == "mtr_dyn.validation.sources"
    assert pseudoinverse.pinv.__module__ == "mtr_dyn.kinematics.pseudoinverse"
    assert conventions.index_by_name.__module__ == "mtr_dyn.engines.conventions.common"
    assert conventions.cos_sin_from_angle.__module__ == "mtr_dyn.engines.conventions.joints"
    assert conventions.pinocchio.cos_sin_from_angle is conventions.cos_sin_from_angle
    (row,) = faults.run_baseline(["panda"], SAMPLES, SEED)
    assert not row["caught"]


def test_pinv_fault_on_a_non_square_jacobian_is_a_failed_comparison():
    """On a 7-dof arm the notes' Uᵀ Σ⁺ V does not even fit: an infinite error, caught."""
    fault = next(f for f in faults.FAULTS if f.name == "pinv_transposed_svd")
    src = cc.standard_sources(["panda"])[0]
    comp = faults.pinv_comparison(src, SAMPLES, SEED, fault.implementations())
    assert not comp.passed and comp.max_rel == float("inf")
    assert faults.pinv_comparison(src, SAMPLES, SEED).passed


def test_unselected_robots_give_a_note():
    rows = faults.run_fault_injection(robots=["ur5"], samples=2, seed=SEED)
    by_fault = {r["fault"]: r for r in rows}
    assert by_fault["pinv_transposed_svd"]["caught"]
    assert by_fault["gravity_sign"]["robot"] is None
    assert "panda" in by_fault["gravity_sign"]["note"]


def _links_with_inertial_rpy(urdf_path: str) -> set[str]:
    """Links whose ``<inertial><origin rpy>`` is not zero, read from the file."""
    import xml.etree.ElementTree as ET

    out = set()
    for link in ET.parse(urdf_path).getroot().iter("link"):
        origin = link.find("inertial/origin")
        if origin is not None and any(float(x) for x in origin.get("rpy", "0 0 0").split()):
            out.add(link.get("name"))
    return out


def test_the_fault_table_names_the_body_the_fault_touched():
    """Issue 22: dropping the inertial rpy changes only the links that have one; on
    tiago_pro that is one link (read from the file here), and the check names it."""
    (src,) = cc.standard_sources(["tiago_pro"])
    expected = _links_with_inertial_rpy(src.urdf_path)
    assert len(expected) == 1
    rows = [r for r in faults.run_fault_injection(robots=["tiago_pro"], samples=2, seed=SEED)
            if r["fault"] == "inertial_rpy_ignored"]
    (row,) = rows
    assert set(row["touched_bodies"]) == expected
    assert row["body"] in expected


def test_every_body_the_table_names_is_one_its_fault_touched(table):
    named = [r for r in table if r.get("body")]
    assert {r["fault"] for r in named} >= {"inertial_rpy_ignored", "inertia_about_origin"}
    for row in named:
        assert row["body"] in row["touched_bodies"], row
    # A fault outside the model (a formula, a convention) touches no body and names none.
    for row in table:
        if row.get("robot") and not row.get("touched_bodies"):
            assert row.get("body") is None, row
