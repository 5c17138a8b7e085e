"""``mtr_dyn.validation.severities``: the severity table of the model findings, the
file and line given to each error and warning, and what ``--fail-on`` fails."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from helpers.report_docs import all_agree, robot
from hypothesis import given
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.io.urdf import load_urdf
from mtr_dyn.model.inertia import INERTIA_CHECK_RTOL, inertia_findings
from mtr_dyn.model.rotations import matrix_from_rpy
from mtr_dyn.validation.severities import (
    DEFAULT_FAIL_ON,
    SEVERITY_TABLE,
    fail_reasons,
    findings_of,
    invalid_text,
    model_findings,
    parse_fail_on,
    row_fails,
    severity_of,
)

# A one-link arm whose link breaks the triangle inequality (0.1 + 0.1 < 0.5 kg m²), a
# massless link with inertia fixed to it, and a revolute joint without <limit>.
INVALID_URDF = """<?xml version="1.0"?>
<robot name="bad_rod">
  <link name="base"/>
  <!-- the link breaking the triangle inequality -->
  <link name="rod">
    <inertial><origin xyz="0 0 0.2"/><mass value="1.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.5"/></inertial>
  </link>
  <link name="ghost">
    <inertial><mass value="0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="rod"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="fix" type="fixed"><parent link="rod"/><child link="ghost"/></joint>
</robot>
"""


def _line_of(text: str, needle: str) -> int:
    """1-based line of the first line holding ``needle`` (counted here, not parsed)."""
    return next(i for i, ln in enumerate(text.splitlines(), 1) if needle in ln)


def test_every_kind_in_the_table_is_one_a_reader_emits() -> None:
    # A kind no reader writes would be a dead row: look for it, quoted, in the sources
    # of the model and the readers.
    root = Path(mtr_dyn.__file__).parent
    text = "".join(p.read_text(encoding="utf-8")
                   for d in ("model", "io") for p in (root / d).rglob("*.py"))
    missing = [k for k in SEVERITY_TABLE if f'"{k}"' not in text]
    assert missing == []
    assert {s for s, _ in SEVERITY_TABLE.values()} <= {"error", "warning"}
    assert all(why for _, why in SEVERITY_TABLE.values())


def test_unlisted_kinds_are_info() -> None:
    assert severity_of("engine_log") == "info" and severity_of("massless_link") == "info"
    assert severity_of("inertia_triangle_inequality") == "error"


def test_reader_findings_get_severity_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad_rod.urdf"
    path.write_text(INVALID_URDF)
    robot_model = load_urdf(str(path))
    records = model_findings(robot_model.findings, str(path), "urdf")
    by_kind = {f.kind: f for f in records}
    tri = by_kind["inertia_triangle_inequality"]
    assert (tri.severity, tri.body, tri.file) == ("error", "rod", str(path))
    assert tri.line == _line_of(INVALID_URDF, '<link name="rod">')
    ghost = by_kind["nonpositive_mass"]  # a massless link with inertia
    assert (ghost.severity, ghost.line) == ("error", _line_of(INVALID_URDF, '<link name="ghost">'))
    limit = by_kind["missing_limit"]
    assert limit.severity == "warning" and limit.line == tri.line  # the joint's child link
    assert "rod" in invalid_text(records) and "ghost" in invalid_text(records)


def test_info_findings_carry_no_place(tmp_path: Path) -> None:
    path = tmp_path / "bad_rod.urdf"
    path.write_text(INVALID_URDF.replace("<link name=\"base\"/>",
                                         '<link name="base"/><link name="free"/>'
                                         '<joint name="f" type="fixed"><parent link="base"/>'
                                         '<child link="free"/></joint>'))
    records = model_findings(load_urdf(str(path)).findings, str(path), "urdf")
    info = [f for f in records if f.severity == "info"]
    assert all(f.file is None and f.line is None for f in info)


@given(
    negative=st.floats(1e-6, 10.0), b=st.floats(1e-3, 10.0), c=st.floats(1e-3, 10.0),
    rpy=st.tuples(*[st.floats(-3.0, 3.0)] * 3),
)
def test_a_negative_moment_always_breaks_the_triangle_inequality(
    negative: float, b: float, c: float, rpy: tuple[float, float, float]
) -> None:
    # Why "inertia_not_positive_definite" can be a warning: every inertia with a
    # moment below zero (beyond round-off) is also an "inertia_triangle_inequality",
    # an error (sorted a <= b <= c with a < 0: a + b < b <= c).
    # The drawn bounds keep the negative moment far above the check's round-off.
    assert negative > 100 * INERTIA_CHECK_RTOL * max(negative, b, c)
    moments = np.array([-negative, b, c])
    R = matrix_from_rpy(np.array(rpy))
    kinds = {f.kind for f in inertia_findings("l", 1.0, R @ np.diag(moments) @ R.T)}
    assert "inertia_triangle_inequality" in kinds


def test_parse_fail_on() -> None:
    assert parse_fail_on("disagree,invalid") == {"disagree", "invalid"}
    assert parse_fail_on(" warning , error ") == {"warning", "error"}
    assert parse_fail_on("none") == frozenset()
    for bad in ("agree", "disagree,,error", "errors"):
        with pytest.raises(ValueError, match="choose from disagree, vacuous, error"):
            parse_fail_on(bad)


def _finding(kind: str, severity: str) -> dict:
    return {"kind": kind, "body": "rod", "detail": "d", "severity": severity,
            "file": "a.urdf", "line": 5}


def test_an_invalid_model_fails_by_default_even_where_the_engines_agree() -> None:
    row = {**all_agree("rod"), "status": "invalid", "compared_status": "agree",
           "findings": [_finding("inertia_triangle_inequality", "error")]}
    assert fail_reasons(row) == ["invalid"]
    assert not row_fails(row, parse_fail_on("disagree,error,vacuous"))
    assert not row_fails(row, parse_fail_on("none"))


def test_the_engines_verdict_is_kept_under_invalid() -> None:
    row = robot("rod", "invalid", [], compared_status="disagree",
                findings=[_finding("inertia_triangle_inequality", "error")])
    assert fail_reasons(row, {"disagree"}) == ["disagree"]
    assert fail_reasons(row, DEFAULT_FAIL_ON) == ["disagree", "invalid"]


def test_warnings_fail_only_when_asked() -> None:
    row = {**all_agree("arm"), "findings": [_finding("missing_limit", "warning")]}
    assert not row_fails(row)
    assert fail_reasons(row, parse_fail_on("disagree,warning")) == ["warning"]


def test_rows_written_before_severities_fail_by_their_status() -> None:
    old = robot("old", "disagree", [], findings=[{"kind": "k", "body": None, "detail": "d"}])
    assert fail_reasons(old) == ["disagree"]
    assert not row_fails(all_agree("fine"))
    assert findings_of(old["findings"], "error") == []


def test_invalid_text_names_each_kind_once_with_its_bodies() -> None:
    text = invalid_text([_finding("inertia_triangle_inequality", "error"),
                         {**_finding("inertia_triangle_inequality", "error"), "body": "arm"},
                         _finding("missing_limit", "warning")])
    assert re.fullmatch(r"invalid model: inertia_triangle_inequality on 'rod', 'arm' \(.+\)",
                        text)
