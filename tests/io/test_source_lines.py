"""``mtr_dyn.io.source_lines.element_line``: the line of ``<tag name="...">`` as the
XML parser sees the file (comments, CDATA, escaped names), the least nested match
first, and no line rather than an error for a file it will not read."""

from __future__ import annotations

from pathlib import Path

import pytest

from mtr_dyn.io import source_lines
from mtr_dyn.io.source_lines import element_line

URDF = """<?xml version="1.0"?>
<robot name="r">
  <!-- <link name="upper"> in a comment is no element -->
  <link name="base"/>
  <transmission name="t">
    <joint name="elbow"/>
  </transmission>
  <link
      name="upper">
  </link>
  <joint name="elbow" type="revolute"/>
  <link name="a&amp;b"/>
  <![CDATA[ <link name="ghost"/> ]]>
</robot>
"""


def _first_line(text: str, needle: str, after: int = 0) -> int:
    """1-based line of the first line containing ``needle``, after line ``after``."""
    return next(i for i, s in enumerate(text.splitlines(), 1) if i > after and needle in s)


@pytest.fixture
def urdf(tmp_path: Path) -> Path:
    path = tmp_path / "r.urdf"
    path.write_text(URDF)
    return path


def test_the_line_of_the_start_tag_not_of_a_comment(urdf: Path) -> None:
    assert element_line(urdf, "link", "base") == _first_line(URDF, '<link name="base"')
    # The start tag spans two lines: expat reports the line of its "<".
    comment = _first_line(URDF, "<!--")
    assert element_line(urdf, "link", "upper") == _first_line(URDF, "<link", after=comment + 1)


def test_the_least_nested_match_wins(urdf: Path) -> None:
    assert element_line(urdf, "joint", "elbow") == _first_line(URDF, '<joint name="elbow" type')


def test_names_are_compared_unescaped_and_cdata_is_text(urdf: Path) -> None:
    assert element_line(urdf, "link", "a&b") == _first_line(URDF, "a&amp;b")
    assert element_line(urdf, "link", "ghost") is None
    assert element_line(urdf, "link", "nope") is None
    assert element_line(urdf, "joint", "base") is None  # the tag must match too


def test_unreadable_files_give_no_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert element_line(tmp_path / "missing.urdf", "link", "base") is None
    assert element_line(tmp_path, "link", "base") is None  # a folder
    big = tmp_path / "big.urdf"
    big.write_text(URDF)
    monkeypatch.setattr(source_lines, "MAX_SOURCE_BYTES", 10)
    assert element_line(big, "link", "base") is None


def test_entity_declarations_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "e.urdf"
    path.write_text('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY x "base">]>\n'
                    '<robot>\n<link name="&x;"/>\n</robot>\n')
    assert element_line(path, "link", "base") is None


def test_a_match_before_a_parse_error_is_kept(tmp_path: Path) -> None:
    path = tmp_path / "broken.urdf"
    path.write_text('<robot>\n<link name="base"/>\n<link name="x">\n</robot>\n')
    assert element_line(path, "link", "base") == 2
