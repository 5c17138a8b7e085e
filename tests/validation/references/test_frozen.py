"""The frozen references: our formulas against stored engine values (no engine needed),
and ``references verify`` / ``update`` with the engines (marked ``engines``)."""

from __future__ import annotations

import importlib.metadata
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from helpers.paths import ROOT

from mtr_dyn.validation.references import frozen as refs

REF_DIR = ROOT / "references"
REF_FILES = sorted(REF_DIR.glob("*.json"))
#: Ours vs the engines: the cross-check's agreement threshold (round-off of float64 over
#: a tree of ~40 bodies is ~1e-14; a modelling or formula slip is 1e-6 or more).
OURS_RTOL = refs.OURS_RTOL
ENGINE_MODULES = ("pinocchio", "mujoco")


def _have_robot_data() -> bool:
    try:
        importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return False
    return True


def test_the_ci_subset_is_stored():
    assert {p.stem for p in REF_FILES} >= set(refs.CI_ROBOTS)
    assert sum(p.stat().st_size for p in REF_FILES) < 5 * 2**20


@pytest.mark.parametrize("path", REF_FILES, ids=[p.stem for p in REF_FILES])
def test_provenance_is_complete(path):
    doc = refs.load_reference(path)
    prov = doc["provenance"]
    for key in ("versions", "urdf_sha256", "urdf_file", "seed", "date", "command"):
        assert prov.get(key), f"{path.name}: provenance lacks {key}"
    for key in ("pinocchio", "mujoco", "numpy", "mtr_dyn", "example-robot-data"):
        assert key in prov["versions"], f"{path.name}: no version of {key}"
    assert doc["layout"]["joint_names"]
    n = len(doc["states"]["q"])
    for engine in refs.REF_ENGINES:
        for quantity in refs.REF_QUANTITIES:
            assert len(doc["values"][engine][quantity]) == n


@pytest.mark.skipif(not _have_robot_data(), reason="needs the URDF files of example-robot-data")
@pytest.mark.parametrize("path", REF_FILES, ids=[p.stem for p in REF_FILES])
def test_ours_matches_stored_engine_values(path):
    """Our M, bias, gravity and Jacobians at the stored states, against both engines."""
    ((rows, problems),) = refs.check_ours_against(REF_DIR, [path.stem], rtol=OURS_RTOL)
    assert not problems, "\n".join(problems) + "\n(run `mtr-dyn references update`)"
    assert {(r.quantity, r.engine) for r in rows} == {
        (q, e) for q in refs.REF_QUANTITIES for e in refs.REF_ENGINES
    }
    bad = [str(r) for r in rows if not r.max_rel <= OURS_RTOL]
    assert not bad, "\n".join(bad)


@pytest.mark.skipif(not _have_robot_data(), reason="needs the URDF files of example-robot-data")
def test_ours_needs_no_engine():
    """The no-engine path imports neither engine (checked in a fresh interpreter, since
    other test modules of the session may have imported them)."""
    code = (
        "import sys\n"
        "from mtr_dyn.validation.references.frozen import check_ours_against\n"
        f"check_ours_against({str(REF_DIR)!r})\n"
        f"print([m for m in {ENGINE_MODULES!r} if m in sys.modules])\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out.strip() == "[]", f"the no-engine path imported {out.strip()}"


def test_changed_urdf_is_reported(tmp_path):
    src = REF_DIR / "double_pendulum_continuous.json"
    doc = json.loads(src.read_text())
    doc["provenance"]["urdf_sha256"] = "0" * 64
    (tmp_path / src.name).write_text(json.dumps(doc))
    if not _have_robot_data():
        pytest.skip("needs the URDF files of example-robot-data")
    ((_, problems),) = refs.check_ours_against(tmp_path)
    assert problems and "changed" in problems[0] and "URDF" in problems[0]


def test_moved_value_is_named():
    stored = {"pinocchio": {"gravity": [[1.0, 2.0]]}}
    _, moved = refs.compare_values(
        "r", stored, {"pinocchio": {"gravity": np.array([[1.0, 2.0 + 1e-6]])}}, 1e-12
    )
    assert len(moved) == 1 and "r: gravity from pinocchio moved" in str(moved[0])


# ------------------------------------------------------------------ with engines --
@pytest.mark.engines
def test_verify_committed_references(capsys):
    assert refs.verify(REF_DIR) == 0
    assert "0 with problems" in capsys.readouterr().out


@pytest.mark.engines
def test_verify_reports_a_perturbed_value(tmp_path, capsys):
    src = REF_DIR / "ur5.json"
    doc = json.loads(src.read_text())
    doc["values"]["mujoco"]["bias_forces"][1][2] *= 1 + 1e-9
    (tmp_path / src.name).write_text(json.dumps(doc))
    assert refs.verify(tmp_path) != 0
    out = capsys.readouterr().out
    assert "ur5: bias_forces from mujoco moved" in out
    assert "pinocchio moved" not in out


@pytest.mark.engines
def test_interrupted_update_keeps_the_old_file(tmp_path, monkeypatch):
    name = "double_pendulum_continuous"
    shutil.copy(REF_DIR / f"{name}.json", tmp_path / f"{name}.json")
    before = (tmp_path / f"{name}.json").read_bytes()
    real_dumps = json.dumps
    calls = {"n": 0}

    def dumps_then_fail(obj, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 20:
            raise KeyboardInterrupt("interrupted midway")
        return real_dumps(obj, *args, **kwargs)

    monkeypatch.setattr(refs.json, "dumps", dumps_then_fail)
    with pytest.raises(KeyboardInterrupt):
        refs.update(tmp_path, [name])
    assert calls["n"] > 20, "the interruption never happened"
    assert (tmp_path / f"{name}.json").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == [f"{name}.json"], "temporary file left"


@pytest.mark.engines
def test_interrupted_write_keeps_the_old_file(tmp_path, monkeypatch):
    """The rename never happens: the old file stays and no temporary is left."""
    import os

    name = "double_pendulum_continuous"
    shutil.copy(REF_DIR / f"{name}.json", tmp_path / f"{name}.json")
    before = (tmp_path / f"{name}.json").read_bytes()

    def no_replace(*_a, **_k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", no_replace)
    with pytest.raises(OSError, match="disk full"):
        refs.update(tmp_path, [name])
    assert (tmp_path / f"{name}.json").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == [f"{name}.json"]


@pytest.mark.engines
def test_update_then_verify_round_trip(tmp_path):
    assert refs.update(tmp_path, ["double_pendulum_continuous", "a1"]) == 0
    assert refs.verify(tmp_path) == 0
