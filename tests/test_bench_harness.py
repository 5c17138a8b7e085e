"""The benchmark harness's pure parts: the table's strongest peer and ratios, the native
peer's compile line, the benchmark trees. No timing, no compiler."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from helpers.paths import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_table as tbl  # noqa: E402
import kernel_compile  # noqa: E402
import native_peer  # noqa: E402
from models import branched_parents, tree_urdf  # noqa: E402

ROW = {
    "quantity": "τ", "robot": "panda", "nv": 9, "B": 10000,
    "times": {
        "ours": 2.0, "ours 2 thr": 1.2, "native": 1.5, "pin loop": 3.0,
        "rneaInParallel 1 thr": 1.6, "rneaInParallel 2 thr": 0.9, "MuJoCo loop": None,
    },
}  # fmt: skip


def test_threads_of_labels():
    assert tbl.threads_of("rneaInParallel 2 thr") == 2
    assert tbl.threads_of("ours 16 thr") == 16
    assert tbl.threads_of("native") == 1
    assert tbl.threads_of("pin loop") == 1


def test_strongest_peer_per_thread_count():
    # One thread: native (1.5) beats rneaInParallel 1 thr (1.6); ours never counts.
    assert tbl.strongest(ROW["times"], 1) == ("native", 1.5)
    # Two threads: the 2-thread peer (0.9) is the strongest.
    assert tbl.strongest(ROW["times"], 2) == ("rneaInParallel 2 thr", 0.9)


def test_summary_ratios():
    s = tbl.summarize(ROW, 2)
    assert s["ratio_1"] == pytest.approx(2.0 / 1.5)
    assert s["ratio_n"] == pytest.approx(1.2 / 0.9)


def test_missing_values_give_dashes():
    row = {"quantity": "D", "robot": "talos", "nv": 38, "B": 1,
           "times": {"ours": 5.0, "ours 2 thr": None, "pin loop": None}}  # fmt: skip
    s = tbl.summarize(row, 2)
    assert s["strongest_1"] is None and s["ratio_1"] is None and s["ratio_n"] is None
    line = tbl.cells(row, 2)
    assert line[3] == "5.00" and line[4] == "–" and line[-1] == "–"


def test_markdown_has_one_line_per_row_and_the_ratio():
    md = tbl.markdown([ROW, ROW], 2).splitlines()
    assert len(md) == 4  # header, alignment, two rows
    assert md[0].count("|") == md[2].count("|")
    assert "| 1.33 |" in md[2]  # 2.0 / 1.5


def test_text_table_is_aligned():
    lines = tbl.text([ROW], 2).splitlines()
    assert len(lines) == 2 and len(lines[0]) == len(lines[1])


def test_exponent_of_a_power_law():
    n = np.array([7, 15, 30, 60, 120])
    assert tbl.exponent(n, 3.0 * n**2.5) == pytest.approx(2.5)


def test_info_labels_are_no_peer():
    times = {"ours": 1.0, "native": 2.0, tbl.INFO + "native crba_upper": 0.5}
    assert tbl.strongest(times, 1) == ("native", 2.0)


def test_native_table_takes_each_robots_largest_batch():
    small = {**ROW, "B": 100, "times": {"ours": 9.0, "native": 7.0}}
    md = tbl.native_markdown([small, ROW]).splitlines()
    assert md[2] == "| robot | B | τ: native |"
    assert md[4] == "| panda | 10000 | 1.50 |"
    assert tbl.native_markdown([{**ROW, "times": {"ours": 1.0}}]) == "Native loop: not measured."


def test_compile_command_matches_the_wheel_build():
    cmd = native_peer.command(Path("/p"), [Path("/h")], Path("/o"))
    assert "-O3" in cmd and "-DNDEBUG" in cmd
    assert not any(c.startswith("-march") for c in cmd)  # Eigen ABI: as the wheel
    assert "-DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION" in cmd


def test_branched_parents_four_branches():
    parents = branched_parents(10, 4)
    assert parents[:4] == [0, 0, 0, 0]  # four branches on the root
    assert parents[4:8] == [1, 2, 3, 4]
    assert all(p < i for i, p in enumerate(parents, start=1))


def test_tree_urdf_loads_as_the_tree():
    import mtr_dyn

    parents = branched_parents(8, 4)
    robot = mtr_dyn.robot_from_urdf_text(tree_urdf(parents, np.random.default_rng(0)))
    assert robot.nv == 8
    # Ours may order the bodies depth first: compare by link name.
    names = [b.name for b in robot.bodies]
    got = {names[j.child]: names[j.parent] for j in robot.joints}
    assert got == {f"l{i}": f"l{p}" for i, p in enumerate(parents, start=1)}


def test_threads_keyword_detected_from_the_signature():
    import peers

    def with_threads(robot, q, threads=None):
        return q

    def without(robot, q):
        return q

    assert peers.accepts_threads(with_threads)
    assert not peers.accepts_threads(without)
    cases = peers.ours_cases(with_threads, (None, 1.0), 100, 2)
    assert set(cases) == {"ours", "ours 2 thr"}
    assert set(peers.ours_cases(without, (None, 1.0), 100, 2)) == {"ours"}


def test_evaluate_row_follows_the_api(monkeypatch):
    import peers

    import mtr_dyn

    monkeypatch.setattr(mtr_dyn, "evaluate", lambda *args: None, raising=False)
    assert "evaluate" in [q.name for q in peers.quantities()]
    monkeypatch.delattr(mtr_dyn, "evaluate")
    assert "evaluate" not in [q.name for q in peers.quantities()]


def test_kernel_times_take_nested_compiles_out_of_the_caller():
    # outer compiles 0..10 s; inner (its callee) 2..5 s and again, another signature, 6..7 s
    events = [(0.0, True, "outer", 1), (2.0, True, "inner", 2), (5.0, False, "inner", 2),
              (6.0, True, "inner", 3), (7.0, False, "inner", 3), (10.0, False, "outer", 1),
              (11.0, True, "alone", 4), (11.5, False, "alone", 4)]
    times = kernel_compile.kernel_times(events)
    assert times == {"outer": (10.0, 6.0), "inner": (4.0, 4.0), "alone": (0.5, 0.5)}
    with pytest.raises(ValueError, match="not nested"):
        kernel_compile.kernel_times([(0.0, True, "a", 1), (1.0, True, "b", 2),
                                     (2.0, False, "a", 1)])
    with pytest.raises(ValueError, match="never ended"):
        kernel_compile.kernel_times([(0.0, True, "a", 1)])
