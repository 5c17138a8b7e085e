"""``mtr_dyn.formats.markdown``: the pull-request summary, one table row per robot,
with every cell safe in a GitHub Markdown table.

A real check through every format: tests/formats/test_formats.py.
"""

from __future__ import annotations

from helpers.report_docs import all_agree, comparison, document, invalid_robot, robot
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.formats.markdown import cell, robot_row, to_markdown


def _cells(row: str) -> list[str]:
    """Split a table row on the pipes that are not escaped."""
    assert row.startswith("| ") and row.endswith(" |")
    out, cur, i = [], "", 1
    body = row[1:-1]
    while i <= len(body):
        ch = body[i - 1]
        if ch == "\\" and i < len(body):
            cur += body[i - 1 : i + 1]
            i += 2
            continue
        if ch == "|":
            out.append(cur.strip())
            cur = ""
        else:
            cur += ch
        i += 1
    out.append(cur.strip())
    return out


@given(st.text())
def test_a_cell_is_one_line_with_no_bare_pipe_or_html(text: str) -> None:
    out = cell(text)
    assert out and "\n" not in out and "\r" not in out
    assert "<" not in out and ">" not in out
    assert len(_cells(f"| {out} | x |")) == 2


def test_cell_examples() -> None:
    assert cell("a|b") == "a\\|b"
    assert cell("<script>") == "&lt;script&gt;"
    assert cell("  two\n lines ") == "two lines"
    assert cell("") == " "


def test_a_row_has_the_five_columns_and_the_failed_quantities() -> None:
    pair = "mtr_dyn~mujoco"
    r = robot("a|b", "disagree", [comparison("gravity", pair, 0.3),
                                  comparison("mass_matrix", pair, 2e-3),
                                  comparison("mass_matrix", "pinocchio~mujoco", 1e-16)])
    cells = _cells(robot_row(r))
    assert len(cells) == 5
    assert cells[0] == "a\\|b"
    assert "disagree" in cells[1]
    assert cells[2] == f"{0.3:.1e} ({pair})"
    assert set(cells[4].split(", ")) == {"gravity", "mass_matrix"}


def test_the_heading_counts_the_statuses() -> None:
    doc = document([all_agree("a"), all_agree("b"), robot("c", "error", [], error="x")])
    text = to_markdown(doc)
    heading = text.splitlines()[0]
    assert heading.startswith("### mtr-dyn check: 3 robots")
    assert "2 agree" in heading and "1 error" in heading
    rows = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) == 1 + 3  # the header and one row per robot


def test_an_invalid_model_is_counted_marked_and_listed_with_its_line() -> None:
    text = to_markdown(document([all_agree("fine"), invalid_robot("rod", "/x/rod.urdf", 7)]))
    heading = "### mtr-dyn check: 2 robots, 1 agree, 0 disagree, 0 error, 1 invalid"
    assert text.splitlines()[0] == heading
    (row,) = [ln for ln in text.splitlines() if ln.startswith("| rod |")]
    assert "❌ invalid: invalid model: inertia_triangle_inequality on 'rod'" in row
    (item,) = [ln for ln in text.splitlines() if ln.startswith("- ")]
    assert item.startswith("- ❌ **error** rod: inertia_triangle_inequality on 'rod' (rod.urdf:7):")


def test_valid_models_get_no_invalid_count_and_no_findings_list() -> None:
    text = to_markdown(document([all_agree("fine")]))
    assert "invalid" not in text and "Model findings" not in text
