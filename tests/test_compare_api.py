"""``mtr_dyn.compare(a, b)``: the public face of model against model (issue 23)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from helpers.model_pairs import arm_urdf, write

import mtr_dyn
from mtr_dyn.errors import ModelError


def test_compare_is_public() -> None:
    assert "compare" in mtr_dyn.__all__ and callable(mtr_dyn.compare)


def test_compare_names_an_edit_and_exits_one(tmp_path: Path) -> None:
    a = write(tmp_path / "a.urdf", arm_urdf())
    b = write(tmp_path / "b.urdf", arm_urdf(l3_mass="0.75"))
    result = mtr_dyn.compare(a, b, samples=3, seed=1)
    assert result.exit_code == 1 and result.status == "different"
    assert [(d.difference.name, d.difference.field) for d in result.differences] == [
        ("l3", "mass")]
    assert result.to_json()["seed"] == 1 and result.to_json()["states"] == 3


def test_compare_takes_robots_and_the_same_is_equivalent(tmp_path: Path) -> None:
    robot = mtr_dyn.load_urdf(write(tmp_path / "a.urdf", arm_urdf()))
    result = mtr_dyn.compare(robot, robot, samples=2)
    assert result.exit_code == 0 and result.equivalent


def test_compare_refuses_a_bad_rtol(tmp_path: Path) -> None:
    a = write(tmp_path / "a.urdf", arm_urdf())
    with pytest.raises(ModelError, match="rtol"):
        mtr_dyn.compare(a, a, rtol=float("inf"))


def test_importing_mtr_dyn_does_not_import_the_comparison() -> None:
    code = ("import sys, mtr_dyn\n"
            "assert 'mtr_dyn.validation.model_compare' not in sys.modules\n"
            "assert 'mtr_dyn.validation' not in sys.modules\n")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_the_default_number_of_states_is_the_computation_s() -> None:
    from mtr_dyn import compare_api
    from mtr_dyn.validation import model_compare

    assert compare_api.DEFAULT_SAMPLES == model_compare.DEFAULT_SAMPLES
