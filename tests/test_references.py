"""mtr_dyn.references, the public face of the frozen references: freeze a small model,
verify it unchanged, edit one mass in the file and verify names the drift at that body.

The model is the hand-worked two-link arm (tests/helpers/two_link.py), frozen with ours
only (``engines=[]``) so the round trip needs no engine; the edit is made in the file's
text, so the expected body is known without the code under test.
"""

from __future__ import annotations

import json

from helpers import two_link

from mtr_dyn import references

#: The edited mass: 2 % of the upper link, far above any frozen tolerance (~1e-10).
MASS_FACTOR = 1.02


def _freeze(tmp_path):
    urdf = tmp_path / "two_link.urdf"
    urdf.write_text(two_link.URDF)
    refs = tmp_path / "refs"
    report = references.freeze(urdf, refs, samples=2, seed=0, engines=[])
    return urdf, refs, report


def test_all_names_exist():
    assert references.__all__, "the public face lists its names"
    for name in references.__all__:
        assert hasattr(references, name), name
    assert {"freeze", "verify", "DriftReport"} <= set(references.__all__)


def test_freeze_writes_one_file_and_verify_finds_it_unchanged(tmp_path):
    _, refs, report = _freeze(tmp_path)
    assert report.written and report.exit_code == 0
    assert report.path.parent == refs and report.path.suffix == ".json"
    json.loads(report.path.read_text())  # a JSON document
    assert [p.name for p in refs.iterdir()] == [report.path.name]
    drift = references.verify(refs)
    assert isinstance(drift, references.DriftReport)
    assert drift.exit_code == 0, [str(d) for d in drift.drifts] + drift.errors
    assert drift.drifts == [] and drift.errors == []


def test_freezing_again_leaves_the_file_untouched(tmp_path):
    urdf, refs, first = _freeze(tmp_path)
    before = first.path.read_bytes()
    again = references.freeze(urdf, refs, samples=2, seed=0, engines=[])
    assert not again.written and again.exit_code == 0
    assert first.path.read_bytes() == before


def test_an_edited_mass_is_drift_at_that_body(tmp_path):
    urdf, refs, _ = _freeze(tmp_path)
    old = f'<mass value="{two_link.M1}"/>'
    text = urdf.read_text()
    assert text.count(old) == 1  # the upper link's mass, and only it
    urdf.write_text(text.replace(old, f'<mass value="{two_link.M1 * MASS_FACTOR!r}"/>'))
    drift = references.verify(refs)
    assert drift.exit_code == 1
    assert drift.drifts, "a moved mass must be reported"
    file_drifts = [d for d in drift.drifts if d.kind == "model_file"]
    assert file_drifts and all(isinstance(d, references.Drift) for d in file_drifts)
    assert any(d.where == "upper" for d in file_drifts), [str(d) for d in file_drifts]
    assert any("upper" in str(d) and "mass" in str(d) for d in file_drifts)


def test_a_folder_without_references_is_bad_input(tmp_path):
    (tmp_path / "empty").mkdir()
    drift = references.verify(tmp_path / "empty")
    assert drift.errors and drift.exit_code == 2  # refused in words, not verified as empty
