"""CI-native outputs of a real check: JUnit XML, GitHub workflow commands, Markdown.

Runs: a textbook arm written out as URDF (all five agree); the same arm with one
body's inertia changed by 1 % on our side only (the ``load_source_model`` of the
check's Implementations, the fault-injection seam: mtr_dyn is outvoted and the body is
named); Drake refusing the
file (its pairs not compared); Pinocchio refusing it (an error row). The fakes go
through ``engine_loading.REFERENCE_LOADERS`` as in tests/validation/test_engine_selection.py;
every run is in this process.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mtr_dyn
from mtr_dyn.engines import EngineRefused
from mtr_dyn.formats import cases
from mtr_dyn.formats.github import to_github
from mtr_dyn.formats.junit import to_junit
from mtr_dyn.formats.markdown import to_markdown
from mtr_dyn.io.source_lines import element_line
from mtr_dyn.io.textbook import textbook_arms
from mtr_dyn.validation import sources
from mtr_dyn.validation.implementations import DEFAULT
from mtr_dyn.validation.loading import engines as engine_loading
from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES, QUANTITIES

pytestmark = pytest.mark.engines

ARM = "anthropomorphic_3r"
#: The body whose inertia our side reads 1 % too large (the issue's "one inertia by 1 %").
BODY = "body2"
INERTIA_ERROR = 1.01
SAMPLES = 2
HOSTILE = 'a"b<c>&d\n::e,f:g|h%0A'


def _arm_urdf(directory: Path) -> Path:
    path = directory / f"{ARM}.urdf"
    path.write_text(mtr_dyn.to_urdf(textbook_arms()[ARM]))
    return path


def _wrong_inertia(robot: mtr_dyn.Robot) -> mtr_dyn.Robot:
    bodies = tuple(
        dataclasses.replace(b, inertia=np.asarray(b.inertia) * INERTIA_ERROR)
        if b.name == BODY
        else b
        for b in robot.bodies
    )
    return robot.replace(bodies=bodies)


@pytest.fixture(scope="module")
def arm(tmp_path_factory) -> Path:
    return _arm_urdf(tmp_path_factory.mktemp("arm"))


@pytest.fixture(scope="module")
def agree(arm) -> dict[str, Any]:
    return mtr_dyn.check(str(arm), samples=SAMPLES).to_json()


@pytest.fixture(scope="module")
def disagree(arm) -> dict[str, Any]:
    original = DEFAULT.load_source_model
    ours_wrong = dataclasses.replace(
        DEFAULT, load_source_model=lambda src: _wrong_inertia(original(src)), recipe=None
    )
    return mtr_dyn.check(str(arm), samples=SAMPLES, implementations=ours_wrong).to_json()


def _refusing(mp: pytest.MonkeyPatch, engine: str) -> None:
    def refuse(req):
        raise EngineRefused(engine, req.src.urdf_path, "fake: not a valid model")

    mp.setitem(engine_loading.REFERENCE_LOADERS[sources.URDF], engine, refuse)


@pytest.fixture(scope="module")
def drake_refuses(arm) -> dict[str, Any]:
    with pytest.MonkeyPatch.context() as mp:
        _refusing(mp, "drake")
        return mtr_dyn.check(str(arm), samples=SAMPLES).to_json()


@pytest.fixture(scope="module")
def error_row(arm) -> dict[str, Any]:
    with pytest.MonkeyPatch.context() as mp:
        _refusing(mp, "pinocchio")
        return mtr_dyn.check(str(arm), samples=SAMPLES).to_json()


def _line_of(path: Path, text: str) -> int:
    """The test's own search: the 1-based line holding ``text``."""
    found = [i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line]
    assert len(found) == 1, found
    return found[0]


# ------------------------------------------------------------------------ junit --
def _testcases(xml_text: str) -> list[ET.Element]:
    root = ET.fromstring(xml_text)
    assert root.tag == "testsuites"
    return list(root.iter("testcase"))


def test_junit_of_agreeing_robot_has_one_case_per_quantity_and_pair(agree) -> None:
    robot = agree["robots"][0]
    n = 10 * len(QUANTITIES)
    skipped = robot["not_compared"]
    assert robot["status"] == "agree" and len(robot["comparisons"]) + len(skipped) == n
    # Only derivatives an engine cannot give are left out (iDynTree has none).
    assert {x["quantity"] for x in skipped} <= set(DERIVATIVE_QUANTITIES)
    tcs = _testcases(to_junit(agree))
    ids = [f"{t.get('classname')}::{t.get('name')}" for t in tcs]
    assert ids == [f"{ARM}::{c['quantity']}::{c['pair']}" for c in robot["comparisons"] + skipped]
    assert all(len(t) == 0 for t in tcs[: len(robot["comparisons"])])  # no failure or error
    root = ET.fromstring(to_junit(agree))
    got = (root.get("tests"), root.get("failures"), root.get("skipped"))
    assert got == (str(n), "0", str(len(skipped)))


def test_junit_failure_carries_the_finding_and_the_vote_naming_the_body(disagree) -> None:
    """One failure per cause (issue 22), not per quantity and pair: ours reads body2's
    inertia otherwise, and that one failure lists every failed pair it explains."""
    robot = disagree["robots"][0]
    assert robot["status"] == "disagree"
    failed = [c for c in robot["comparisons"] if not c["passed"]]
    assert len(failed) > 1
    tcs = _testcases(to_junit(disagree))
    failures = {f"{t.get('name')}": t.find("failure") for t in tcs if t.find("failure") is not None}
    assert sorted(failures) == [f"cause::mtr_dyn:inertia_differs:{BODY}"]
    (f,) = failures.values()
    assert f.get("message").startswith(f"mtr_dyn reads another inertia for body {BODY!r}")
    for c in failed:
        line = next(ln for ln in f.text.splitlines() if ln.startswith("quantities: "))
        assert f"{c['quantity']} (" in line and c["pair"] in line
    root = ET.fromstring(to_junit(disagree))
    assert root.get("failures") == "1" and root.get("errors") == "0"
    # The passed pairs are still one case each.
    assert len(tcs) == len(robot["comparisons"]) - len(failed) + len(robot["not_compared"]) + 1


def test_junit_pairs_not_compared_are_skipped_with_the_reason(drake_refuses) -> None:
    robot = drake_refuses["robots"][0]
    tcs = _testcases(to_junit(drake_refuses))
    skipped = [t for t in tcs if t.find("skipped") is not None]
    assert len(skipped) == len(robot["not_compared"])
    drake = [t for t in skipped if "drake" in t.get("name").split("::")[1]]
    assert len(drake) == 4 * len(QUANTITIES)  # drake's 4 pairs, every quantity
    assert {t.get("name").split("::")[1] for t in drake} == {
        "mtr_dyn~drake", "pinocchio~drake", "mujoco~drake", "drake~idyntree"
    }
    assert all("fake: not a valid model" in t.find("skipped").get("message") for t in drake)
    # The other skipped cases are derivatives an engine cannot give.
    assert {t.get("name").split("::")[0] for t in skipped if t not in drake} <= set(
        DERIVATIVE_QUANTITIES)
    assert len(tcs) == len(robot["comparisons"]) + len(skipped)


def test_junit_error_row_is_one_error_case(error_row) -> None:
    robot = error_row["robots"][0]
    assert robot["status"] == "error"
    errors = [t for t in _testcases(to_junit(error_row)) if t.find("error") is not None]
    assert [f"{t.get('classname')}::{t.get('name')}" for t in errors] == [f"{ARM}::check::-"]
    assert "fake: not a valid model" in errors[0].find("error").get("message")


# ----------------------------------------------------------------------- github --
_COMMAND = re.compile(r"^::(error|warning)(?: (?P<props>[^:]*))?::(?P<msg>.*)$")


def _unescape(text: str) -> str:
    for code, ch in (("%0D", "\r"), ("%0A", "\n"), ("%3A", ":"), ("%2C", ","), ("%25", "%")):
        text = text.replace(code, ch)
    return text


def _parse(line: str) -> tuple[str, dict[str, str], str]:
    m = _COMMAND.match(line)
    assert m, line
    props = dict(p.split("=", 1) for p in m["props"].split(",")) if m["props"] else {}
    return m[1], {k: _unescape(v) for k, v in props.items()}, _unescape(m["msg"])


def test_github_error_points_at_the_line_of_the_named_link(disagree, arm) -> None:
    """One annotation per cause (issue 22), at the cause's line, listing the failed
    quantities and pairs it explains."""
    out = to_github(disagree, root=str(arm.parent))
    parsed = [_parse(line) for line in out.splitlines()]
    robot = disagree["robots"][0]
    failed = [c for c in robot["comparisons"] if not c["passed"]]
    assert [p[1]["title"] for p in parsed] == [f"{ARM} mtr_dyn inertia_differs {BODY}"]
    ((kind, props, msg),) = parsed
    line = _line_of(arm, f'<link name="{BODY}"')
    assert kind == "error" and props["file"] == arm.name and props["line"] == str(line)
    assert msg.startswith(f"mtr_dyn reads another inertia for body {BODY!r}")
    listed = next(ln for ln in msg.splitlines() if ln.startswith("quantities: "))
    assert {c["quantity"] for c in failed} == {
        part.split(" (")[0] for part in listed.removeprefix("quantities: ").split("; ")}


def test_github_keeps_one_error_per_failed_quantity_no_cause_explains(disagree, arm) -> None:
    doc = copy.deepcopy(disagree)
    doc["robots"][0]["causes"] = []
    parsed = [_parse(line) for line in to_github(doc, root=str(arm.parent)).splitlines()]
    robot = doc["robots"][0]
    failed_q = list(dict.fromkeys(c["quantity"] for c in robot["comparisons"] if not c["passed"]))
    assert [p[1]["title"] for p in parsed] == [f"{ARM} {q}" for q in failed_q]
    line = _line_of(arm, f'<link name="{BODY}"')
    for kind, props, msg in parsed:
        assert kind == "error" and props["line"] == str(line)
        derivative = props["title"].split()[-1] in DERIVATIVE_QUANTITIES
        assert f"mtr_dyn differs from the other {'three' if derivative else 'four'}" in msg


def test_github_is_silent_when_all_agree_and_warns_for_an_error_row(agree, error_row) -> None:
    assert to_github(agree) == ""
    (line,) = to_github(error_row, root="/").splitlines()
    kind, props, msg = _parse(line)
    assert kind == "warning" and props["title"] == f"{ARM} error"
    assert "fake: not a valid model" in msg and props["file"].endswith(f"{ARM}.urdf")


# --------------------------------------------------------------------- markdown --
def _rows(md: str) -> list[list[str]]:
    lines = [ln for ln in md.splitlines() if ln.startswith("| ")]
    return [[c.strip() for c in re.split(r"(?<!\\)\|", ln)[1:-1]] for ln in lines[1:]]


def test_markdown_table_row_per_robot(agree, disagree) -> None:
    doc = copy.deepcopy(agree)
    doc["robots"] += copy.deepcopy(disagree["robots"])
    doc["robots"][1]["name"] = "arm_with_wrong_inertia"
    md = to_markdown(doc)
    assert md.startswith("### mtr-dyn check: 2 robots, 1 agree, 1 disagree, 0 error")
    good, bad = _rows(md)
    assert good[:2] == [ARM, "✅ agree"] and good[3:] == ["–", "–"]
    assert bad[0] == "arm_with_wrong_inertia" and bad[1] == "❌ disagree"
    assert bad[3] == f"mtr_dyn (body {BODY!r})"
    assert bad[4].split(", ")[0] == "mass_matrix"
    worst = max(c["max_rel"] for c in disagree["robots"][0]["comparisons"])
    assert bad[2].startswith(f"{worst:.1e} (")


# ---------------------------------------------------------------- hostile names --
def _hostile(doc: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    for r in out["robots"]:
        r["name"] = HOSTILE
        for v in r["votes"]:
            v["body"] = HOSTILE if v["body"] else None
        for n in r["not_compared"]:
            n["reason"] = HOSTILE
        for c in r.get("causes", []):
            c["bodies"] = [HOSTILE for _ in c["bodies"]]
            for e in c["elements"]:
                e["name"] = HOSTILE
        r["findings"].append({"kind": "quantity_disagrees", "body": None, "detail": HOSTILE})
    return out


def test_hostile_names_are_escaped_in_every_format(disagree, drake_refuses) -> None:
    doc = _hostile(disagree)
    tcs = _testcases(to_junit(doc))
    assert {t.get("classname") for t in tcs} == {HOSTILE}
    failure = next(t.find("failure") for t in tcs if t.find("failure") is not None)
    assert failure.text is not None
    skipped = [t.find("skipped") for t in _testcases(to_junit(_hostile(drake_refuses)))]
    assert {s.get("message") for s in skipped if s is not None} == {HOSTILE}

    lines = to_github(doc).splitlines()
    assert len(lines) == len(disagree["robots"][0]["causes"]) == 1
    for line in lines:
        kind, props, msg = _parse(line)  # one line each: no raw newline got through
        assert props["title"].startswith(HOSTILE) and kind == "error"
        assert repr(HOSTILE) in msg  # the cause's body, quoted

    md = to_markdown(doc)
    (row,) = _rows(md)
    assert len(row) == 5 and "<" not in md.split("\n", 4)[4] and "&lt;c&gt;&amp;d" in row[0]
    cause_line = next(ln for ln in md.splitlines() if ln.startswith("- **"))
    assert "\n" not in cause_line and "<" not in cause_line


def test_case_ids_use_the_plugins_form(disagree) -> None:
    ids = [c.id for c in cases(disagree)]
    assert f"{ARM}::mass_matrix::mtr_dyn~pinocchio" in ids and len(ids) == len(set(ids))


# ------------------------------------------------------------------ source lines --
URDF_TEXT = """<?xml version="1.0"?>
<robot name="r">
  <!-- <link name="base"> in a comment is not an element -->
  <link name="base"/>
  <link
     name="x&amp;&lt;&quot;y">
  </link>
  <transmission name="t"><joint name="j"/></transmission>
  <joint name="j" type="revolute"><parent link="base"/><child link="x&amp;&lt;&quot;y"/></joint>
</robot>
"""


def test_element_line_reads_the_xml_as_a_parser_does(tmp_path) -> None:
    p = tmp_path / "r.urdf"
    p.write_text(URDF_TEXT)
    assert element_line(p, "link", "base") == 4  # not line 3's comment
    assert element_line(p, "link", 'x&<"y') == 5  # the start tag's first line
    assert element_line(p, "joint", "j") == 9  # the top-level joint, not the transmission's
    assert element_line(p, "link", "nope") is None
    assert element_line(p, "body", "base") is None
    assert element_line(tmp_path / "missing.urdf", "link", "base") is None


def test_element_line_refuses_entity_declarations(tmp_path) -> None:
    p = tmp_path / "bomb.urdf"
    p.write_text('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaa">]>\n'
                 '<robot><link name="&a;"/><link name="b"/></robot>\n')
    assert element_line(p, "link", "b") is None
