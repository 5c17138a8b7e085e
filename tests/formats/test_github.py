"""``mtr_dyn.formats.github``: GitHub workflow commands, escaped as GitHub's toolkit
escapes them, one ``::error`` per failed quantity pointing at the line of the body it
names, one ``::warning`` per robot that could not be checked.

A real check through every format: tests/formats/test_formats.py.
"""

from __future__ import annotations

import re
from pathlib import Path

from helpers.report_docs import all_agree, comparison, document, invalid_robot, robot
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.formats.github import (
    command,
    escape_data,
    escape_property,
    model_commands,
    robot_commands,
    source_line,
    to_github,
)


def _unescape(text: str) -> str:
    """The toolkit's decoding, in the reverse order of its encoding."""
    for code, ch in (("%2C", ","), ("%3A", ":"), ("%0A", "\n"), ("%0D", "\r"), ("%25", "%")):
        text = text.replace(code, ch)
    return text


@given(st.text())
def test_escaping_is_undone_by_the_toolkit_and_leaves_no_line_break(text: str) -> None:
    for escaped in (escape_data(text), escape_property(text)):
        assert "\n" not in escaped and "\r" not in escaped
        assert _unescape(escaped) == text
    assert ":" not in escape_property(text).replace("%3A", "")
    assert "," not in escape_property(text)


def test_escape_examples() -> None:
    assert escape_data("100%\nok") == "100%25%0Aok"
    assert escape_property("a:b,c") == "a%3Ab%2Cc"


def test_command_leaves_out_none_properties() -> None:
    assert command("warning", "m") == "::warning::m"
    assert command("error", "x\ny", file="a,b.urdf", line=3, title=None) == (
        "::error file=a%2Cb.urdf,line=3::x%0Ay"
    )


URDF = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
  </joint>
</robot>
"""


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


def test_source_line_finds_a_link_then_a_joint(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(URDF)
    assert source_line(str(path), False, ["upper"]) == _line_of(URDF, '<link name="upper"')
    assert source_line(str(path), False, ["nope", "shoulder"]) == _line_of(URDF, "<joint")
    assert source_line(str(path), False, ["nope"]) is None
    assert source_line(None, False, ["upper"]) is None


def test_an_agreeing_document_gives_no_command() -> None:
    assert to_github(document([all_agree("a"), all_agree("b")])) == ""


def test_a_failed_quantity_is_one_error_with_file_and_title(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(URDF)
    pair = "mtr_dyn~pinocchio"
    bad = robot(
        "arm",
        "disagree",
        [comparison("mass_matrix", pair, 0.2), comparison("mass_matrix", pair, 0.5),
         comparison("gravity", pair, 1e-15)],
        urdf_path=str(path),
    )
    out = robot_commands(bad, root=str(tmp_path))
    assert len(out) == 1  # one per failed quantity, not per comparison
    m = re.fullmatch(r"::error (?P<props>[^:]*)::(?P<msg>.*)", out[0])
    assert m is not None, out[0]
    props = dict(p.split("=", 1) for p in m["props"].split(","))
    assert props["file"] == "arm.urdf"  # relative to root
    assert _unescape(props["title"]) == "arm mass_matrix"
    assert "\n" not in m["msg"]


def test_a_robot_that_could_not_be_checked_is_a_warning() -> None:
    err = robot("broken", "error", [], error="MuJoCo refused:\n  bad inertia")
    (line,) = robot_commands(err)
    assert line.startswith("::warning ")
    assert line.endswith("::broken: error: MuJoCo refused: bad inertia")
    assert to_github(document([err])) == line + "\n"


# ------------------------------------------------------------- model findings --
def test_an_invalid_model_is_an_error_at_its_links_line(tmp_path: Path) -> None:
    path = tmp_path / "arm.urdf"
    path.write_text(URDF)
    line = _line_of(URDF, '<link name="upper"')
    row = invalid_robot("arm", str(path), line, body="upper")
    (out,) = to_github(document([row]), root=str(tmp_path)).splitlines()
    m = re.fullmatch(r"::error (?P<props>[^:]*)::(?P<msg>.*)", out)
    assert m is not None, out
    props = dict(p.split("=", 1) for p in m["props"].split(","))
    assert props["file"] == "arm.urdf" and props["line"] == str(line)
    assert _unescape(props["title"]) == "arm upper: invalid model (inertia_triangle_inequality)"
    assert _unescape(m["msg"]).startswith("inertia_triangle_inequality: principal moments")


def test_a_warning_finding_is_a_warning_and_info_is_nothing() -> None:
    row = all_agree("arm")
    row["findings"] = [
        {"kind": "missing_limit", "body": "upper", "detail": "no <limit>",
         "severity": "warning", "file": "arm.urdf", "line": 4},
        {"kind": "engine_log", "body": None, "detail": "said", "severity": "info",
         "file": None, "line": None},
    ]
    (out,) = model_commands(row)
    assert out.startswith("::warning ") and ",line=4," in out


def test_a_hostile_body_name_in_a_model_finding_is_escaped() -> None:
    row = invalid_robot("arm", "arm.urdf", 3, body="x\n::error::pwned,y")
    out = to_github(document([row]))
    assert out.count("\n") == 1 and "::error::pwned" not in out
