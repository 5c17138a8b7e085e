"""``mtr_dyn.cli.console``: what the command line prints. One line per robot however
long its error, the worst error judged against each pair's own tolerance, the counts
of a run, and a Ctrl-C message that says only what is true."""

from __future__ import annotations

import io

import pytest
from helpers.report_docs import all_agree, comparison, document, invalid_robot, robot, vote

from mtr_dyn.cli.console import (
    WrittenOutputs,
    counts_text,
    one_line,
    reporter,
    shown_name,
    summary_line,
    vote_summary,
)
from mtr_dyn.validation.results import PAIRS, QUANTITIES


def test_an_agreeing_robot_is_one_line_with_every_pair_compared() -> None:
    line = summary_line(all_agree("panda", rel=3e-15))
    assert "\n" not in line
    fields = line.split()
    assert fields[:2] == ["panda", "agree"]
    assert f"worst {3e-15:.1e}" in line
    assert f"{len(PAIRS)}/{len(PAIRS)} pairs" in line
    assert "failed" not in line


def test_the_worst_is_the_largest_against_its_own_tolerance() -> None:
    exact = comparison("gravity", "mtr_dyn~pinocchio", 1e-12, tol=1e-10)  # 1 % of its tol
    fd = comparison("gravity", "mtr_dyn~mujoco", 1e-7, tol=1e-5)  # also 1 %, but larger
    worse = comparison("mass_matrix", "pinocchio~mujoco", 5e-11, tol=1e-10)  # 50 %
    line = summary_line(robot("arm", "agree", [exact, fd, worse]))
    assert f"worst {5e-11:.1e} (pinocchio~mujoco)" in line
    assert f"(2/{len(QUANTITIES)})" in line  # two of the quantities compared


def test_failed_quantities_and_a_multiline_error_stay_on_one_line() -> None:
    comps = [comparison("gravity", PAIRS[0], 0.5), comparison("mass_matrix", PAIRS[0], 0.1)]
    line = summary_line(robot("arm", "disagree", comps, error="first\n  second"))
    assert "\n" not in line
    assert "first second" in line
    assert line.endswith("failed: mass_matrix,gravity")  # in QUANTITIES order


def test_a_disagree_row_with_no_failed_quantity_names_its_reason() -> None:
    """dm_control/dog: every pair compared agrees, and the row disagrees because
    Pinocchio's model of the file has other joints; the line says so (issue 22)."""
    comps = [comparison("gravity", "mtr_dyn~mujoco", 3e-16)]
    detail = ("Pinocchio's MJCF model has other joints than the file: missing ['root:x'] "
              "(buildModelFromMJCF keeps only the world's first subtree); Pinocchio is "
              "not compared")
    row = robot("dog", "disagree", comps,
                findings=[{"kind": "engine_structure_differs", "body": None, "detail": detail}])
    line = summary_line(row)
    assert "failed" not in line
    assert line.endswith("disagree: " + detail)


def test_an_error_row_without_comparisons_shows_no_worst() -> None:
    line = summary_line(robot("broken", "error", [], error="refused"))
    assert "worst" not in line and "pairs" not in line
    assert line.split()[:3] == ["broken", "error", "refused"]


def test_vote_summary_groups_by_who_is_outvoted() -> None:
    groups = [["mtr_dyn", "pinocchio", "mujoco", "idyntree"], ["drake"]]
    votes = [
        vote("mass_matrix", "odd_one_out", groups, odd="drake", body="link3", amount=6.1e-4),
        vote("gravity", "odd_one_out", groups, odd="drake", amount=2e-3),
        vote("coriolis", "no_majority", [["mtr_dyn"], ["pinocchio"]]),
        vote("jacobian", "agree", [groups[0] + groups[1]]),
    ]
    said = vote_summary(votes)
    parts = said.split("; ")
    assert len(parts) == 2
    assert parts[0].startswith("drake differs from the other four: mass_matrix,gravity")
    assert "body 'link3'" in parts[0] and f"{2e-3:.1e}" in parts[0]
    assert parts[1] == "no majority: coriolis"
    assert vote_summary(votes[3:]) == ""


def test_counts_leave_out_vacuous_only_when_there_is_none() -> None:
    doc = document([all_agree("a"), robot("b", "error", [])])
    assert counts_text(doc) == "1 agree, 0 disagree, 1 error"
    doc["robots"].append(robot("c", "vacuous", []))
    assert counts_text(doc) == "1 agree, 0 disagree, 1 vacuous, 1 error"
    doc["robots"].append(invalid_robot("d", "d.urdf", 3))
    assert counts_text(doc) == "1 agree, 0 disagree, 1 vacuous, 1 error, 1 invalid"


def test_an_invalid_model_says_so_and_why_on_its_line() -> None:
    line = summary_line(invalid_robot("rod", "rod.urdf", 7))
    assert line.split()[:2] == ["rod", "invalid"]
    assert "invalid model: inertia_triangle_inequality on 'rod'; the comparisons: agree" in line
    assert "\n" not in line


def test_model_warnings_are_counted_by_kind_on_the_line() -> None:
    row = all_agree("arm")
    row["findings"] = [{"kind": "missing_limit", "body": b, "detail": "d", "severity": "warning",
                        "file": None, "line": None} for b in ("a", "b")]
    assert "  warnings: missing_limit x2" in summary_line(row)
    assert "warnings" not in summary_line(all_agree("arm"))


def test_the_reporter_prints_one_line_per_robot_to_a_stream() -> None:
    out = io.StringIO()
    step, close = reporter(2, out)
    step(all_agree("a"))
    step(robot("b", "error", [], error="x"))
    close()
    lines = out.getvalue().splitlines()
    assert [line.split()[0] for line in lines] == ["a", "b"]


def test_the_interrupt_message_says_only_what_was_written() -> None:
    w = WrittenOutputs()
    assert "nothing was written" in w.message()
    w.paths += ["out.json", "report/index.html"]
    assert w.message().endswith("complete files written: out.json, report/index.html")
    w.writing = "out.xml"
    assert "out.xml is either the previous one or the complete new one" in w.message()


@pytest.mark.parametrize(
    ("name", "shown"),
    [
        ("panda", "panda"),
        ("talos_legs (as loaded)", "talos_legs (as loaded)"),
        ("gymnasium/ant", "gymnasium/ant"),
        ("a\n::error::x", "'a\\n::error::x'"),
        ("::warning::x", "'::warning::x'"),
        ("  ::error::x", "'  ::error::x'"),
        ("tab\there", "'tab\\there'"),
    ],
)
def test_a_name_from_a_file_can_neither_split_the_line_nor_run(name: str, shown: str) -> None:
    """Plain names are shown as they are (the default set's lines unchanged); a name
    with a line break or that starts like a workflow command is quoted, escaped."""
    assert shown_name(name) == shown
    line = summary_line({"name": name, "status": "agree", "comparisons": []})
    assert "\n" not in line and not line.startswith("::") and line.startswith(shown)


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("mtr-dyn: error: a.urdf: cannot read", "mtr-dyn: error: a.urdf: cannot read"),
        ("e: /tmp/x\n::error::y", "e: /tmp/x\\n::error::y"),
        ("::error::y", "| ::error::y"),
        ("  ::warning::y", "|   ::warning::y"),
        ("a\rb\tc", "a\\rb\\tc"),
    ],
)
def test_one_line_keeps_plain_text_and_escapes_what_a_log_reader_would_run(
    text: str, shown: str
) -> None:
    assert one_line(text) == shown
    assert "\n" not in one_line(text) and not one_line(text).startswith("::")
