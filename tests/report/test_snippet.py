"""report/snippet.py: the reproduction snippet is valid Python; run on the two-link arm
of tests/helpers/two_link.py it gives the hand-worked mass matrix from both engines."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest
from helpers import two_link as arm

from mtr_dyn.report.snippet import snippet


def _row(urdf_path: str, floating: bool = False) -> dict:
    return {"name": "two_link", "floating_base": floating, "urdf_path": urdf_path,
            "joint_names": list(arm.JOINTS), "conventions": {"armature": {}}, "findings": []}


def _worst(q, nv: int) -> dict:
    return {"q": list(q), "v": [0.1] * nv, "a": [0.2] * nv, "pair": "pinocchio~mujoco",
            "max_rel": 3e-9, "sample": 1}


@pytest.mark.parametrize("floating", [False, True])
def test_the_snippet_compiles_and_says_what_it_reproduces(floating: bool) -> None:
    nq, nv = (9, 8) if floating else (2, 2)
    q = [0.0] * nq
    if floating:
        q[6] = 1.0
    text = snippet(_row("arm.urdf", floating), "mass_matrix", _worst(q, nv))
    compile(text, "<snippet>", "exec")
    assert "# worst: mass_matrix, pinocchio~mujoco, relative error 3.000e-09, sample 1" in text
    assert ("pin.JointModelFreeFlyer()" in text) == floating
    assert "urdf = 'arm.urdf'" in text


def test_a_pair_with_an_engine_it_does_not_call_says_so() -> None:
    w = {**_worst([0.0, 0.0], 2), "pair": "mtr_dyn~drake"}
    text = snippet(_row("arm.urdf"), "gravity", w)
    compile(text, "<snippet>", "exec")
    assert "drake: not reproduced here" in text


@pytest.mark.engines
def test_the_snippet_runs_and_gives_the_hand_worked_mass_matrix(tmp_path) -> None:
    q = np.array([0.4, -1.1])
    text = snippet(_row(arm.write(tmp_path)), "mass_matrix", _worst(q, 2))
    ns: dict = {}
    with contextlib.redirect_stdout(io.StringIO()) as out:
        exec(compile(text, "<snippet>", "exec"), ns)  # noqa: S102 - the code under test
    np.testing.assert_allclose(ns["M"], arm.mass_matrix(q), rtol=1e-12)
    np.testing.assert_allclose(ns["M_mj"], arm.mass_matrix(q), rtol=1e-10)
    assert "M (Pinocchio):" in out.getvalue() and "M (MuJoCo):" in out.getvalue()
