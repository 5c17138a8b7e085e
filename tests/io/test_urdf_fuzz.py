"""Fuzzing the URDF reader: mutated valid text gives a Robot or a ModelError, quickly.

Start from valid URDF text (a random tree from tests/helpers/strategies.py, or a real robot
of example-robot-data when it is installed), apply a few mutations of the kinds a
broken file shows (delete, duplicate or truncate elements; swap attribute values
between elements; inject junk values, attributes and characters), and require of
``mtr_dyn.robot_from_urdf_text``: it returns a :class:`~mtr_dyn.Robot` with finite
masses and inertias, or raises :class:`~mtr_dyn.ModelError`; never another
exception, and within ``CASE_SECONDS``. The number of cases run is written to
tests/artifacts/fuzz_count.json for the closing note.
"""

from __future__ import annotations

import copy
import json
import os
import signal
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from helpers.paths import TESTS
from helpers.strategies import random_urdf
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mtr_dyn import ModelError, Robot, robot_from_urdf_text

ARTIFACT = TESTS / "artifacts" / "fuzz_count.json"
# Real robot files are 4-60 kB and parse in milliseconds; 2 s per case is a hang.
CASE_SECONDS = 2.0
# Hard stop for a case that never returns (signal.alarm, whole seconds).
HANG_SECONDS = 10
# Cases per test: parsing is ~1 ms, so 400 cases take a few seconds; a longer hunt:
# MTR_DYN_FUZZ_EXAMPLES=5000 pytest tests/io/test_urdf_fuzz.py
FUZZ_EXAMPLES = int(os.environ.get("MTR_DYN_FUZZ_EXAMPLES", "400"))
REAL_ROBOTS = ("double_pendulum_continuous", "ur5", "panda", "solo12")

JUNK_VALUES = (
    "", " ", "nan", "-nan", "inf", "-inf", "1e309", "-1e309", "1e-320", "-1", "0", "1 2",
    "1 2 3 4", "0 0 0", "a b c", "0x10", "1_000", "١", "\u00a0", "<", "&amp;", "'", '"',
    "9" * 400, "-0.0 -0.0 -0.0", "true", "revolute", "fixed", "floating", "world",
)
JUNK_TEXT = ("<", ">", "&", "&lol;", "]]>", "<!--", "<?x?>", "\x00", "\x1b", "\ufffe",
             "<link/>", "<joint>", "</robot>", "<!DOCTYPE r [<!ENTITY a 'b'>]>", '"', "é")
JUNK_ATTRS = ("name", "type", "link", "xyz", "rpy", "value", "joint", "lower", "upper",
              "ixx", "izz", "velocity", "multiplier", "junk")

_count = {"cases": 0, "robots": 0, "model_errors": 0}


@pytest.fixture(scope="module", autouse=True)
def _write_count():
    yield
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    ARTIFACT.write_text(json.dumps(_count, indent=1) + "\n")


def _real_texts() -> list[tuple[str, bool]]:
    try:
        from mtr_dyn.io.registry import robot_record

        out = []
        for name in REAL_ROBOTS:
            r = robot_record(name)
            out.append((Path(r.urdf_path).read_text(), bool(r.free_flyer)))
        return out
    except Exception:  # noqa: BLE001 - example-robot-data is optional here
        return []


REAL = _real_texts()


# ----------------------------------------------------------------- mutations --
@st.composite
def tree_mutation(draw: st.DrawFn, root: ET.Element) -> None:
    """One structural mutation of the parsed tree, in place."""
    elements = list(root.iter())
    el = draw(st.sampled_from(elements))
    kind = draw(st.sampled_from(("delete", "duplicate", "swap", "junk_value", "junk_attr",
                                 "drop_attr", "rename_tag")))
    parents = {c: p for p in root.iter() for c in p}
    if kind == "delete" and el in parents:
        parents[el].remove(el)
    elif kind == "duplicate" and el in parents:
        parent = parents[el]
        parent.insert(list(parent).index(el), copy.deepcopy(el))
    elif kind == "swap":
        other = draw(st.sampled_from(elements))
        if el.attrib and other.attrib:
            a = draw(st.sampled_from(sorted(el.attrib)))
            b = draw(st.sampled_from(sorted(other.attrib)))
            el.attrib[a], other.attrib[b] = other.attrib[b], el.attrib[a]
    elif kind == "junk_value" and el.attrib:
        a = draw(st.sampled_from(sorted(el.attrib)))
        el.attrib[a] = draw(st.sampled_from(JUNK_VALUES) | st.text(max_size=12))
    elif kind == "junk_attr":
        el.attrib[draw(st.sampled_from(JUNK_ATTRS))] = draw(st.sampled_from(JUNK_VALUES))
    elif kind == "drop_attr" and el.attrib:
        del el.attrib[draw(st.sampled_from(sorted(el.attrib)))]
    elif kind == "rename_tag":
        el.tag = draw(st.sampled_from(("link", "joint", "inertial", "origin", "axis", "mimic",
                                       "robot", "limit", "x")))


@st.composite
def text_mutation(draw: st.DrawFn, text: str) -> str:
    """One character-level mutation: truncate, inject junk, delete or repeat a span."""
    kind = draw(st.sampled_from(("truncate", "inject", "delete_span", "repeat_span")))
    i = draw(st.integers(0, len(text)))
    if kind == "truncate":
        return text[:i]
    if kind == "inject":
        junk = draw(st.sampled_from(JUNK_TEXT) | st.text(max_size=8))
        return text[:i] + junk + text[i:]
    j = draw(st.integers(i, min(len(text), i + 200)))
    if kind == "delete_span":
        return text[:i] + text[j:]
    return text[:j] + text[i:j] + text[j:]


@st.composite
def mutated(draw: st.DrawFn, base: st.SearchStrategy[tuple[str, bool]]) -> tuple[str, bool]:
    text, floating = draw(base)
    root = ET.fromstring(text)
    for _ in range(draw(st.integers(0, 3))):
        draw(tree_mutation(root))
    out = ET.tostring(root, encoding="unicode")
    for _ in range(draw(st.integers(0 if out != text else 1, 2))):
        out = draw(text_mutation(out))
    return out, draw(st.booleans()) if draw(st.booleans()) else floating


def _random_base() -> st.SearchStrategy[tuple[str, bool]]:
    return random_urdf(max_bodies=5).map(lambda r: (r.urdf, r.floating_base))


# --------------------------------------------------------------------- checks --
def _alarm(signum, frame):
    raise TimeoutError(f"a case ran over {HANG_SECONDS} s")


def check_case(text: str, floating: bool) -> None:
    _count["cases"] += 1
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    t0 = time.perf_counter()
    try:
        robot = robot_from_urdf_text(text, floating, file="fuzz.urdf")
    except ModelError as exc:
        _count["model_errors"] += 1
        assert "fuzz.urdf" in str(exc)
        robot = None
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    seconds = time.perf_counter() - t0
    assert seconds <= CASE_SECONDS, f"{seconds:.2f} s for one case"
    if robot is not None:
        _count["robots"] += 1
        assert isinstance(robot, Robot)
        for body in robot.bodies:
            assert np.isfinite(body.mass) and body.mass >= 0.0
            assert np.all(np.isfinite(body.inertia)) and np.all(np.isfinite(body.com))
        for joint in robot.joints:
            assert abs(float(np.linalg.norm(joint.axis)) - 1.0) < 1e-9
            assert np.all(np.isfinite(joint.placement))


_FUZZ = settings(
    max_examples=FUZZ_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@_FUZZ
@given(mutated(_random_base()))
def test_fuzz_random_trees(case):
    check_case(*case)


@pytest.mark.skipif(not REAL, reason="example-robot-data not installed")
@_FUZZ
@given(mutated(st.sampled_from(REAL or [("<robot/>", False)])))
def test_fuzz_real_robots(case):
    check_case(*case)


@pytest.mark.parametrize("cut", [0, 1, 10, 100, 1000])
def test_truncations_of_a_real_robot(cut):
    if not REAL:
        pytest.skip("example-robot-data not installed")
    text, floating = REAL[1]
    check_case(text[:cut], floating)
    check_case(text[: len(text) - cut], floating)
