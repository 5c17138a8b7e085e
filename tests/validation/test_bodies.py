"""The per-body table with five sources (issue 12): ``body_table(robot, engines, path)``
takes a mapping of engines; Pinocchio's inertias are per joint body, MuJoCo's, Drake's
and iDynTree's per URDF link in the link frame, combined into our bodies; ``differs``
names every source that differs from mtr_dyn.

The per-link engines here are stand-ins that return the inertials written in the URDF
below, so a column differs exactly where a stand-in was told to change a link."""

from __future__ import annotations

import html
import re

import numpy as np
import pytest
from helpers.report_docs import document, robot

import mtr_dyn
from mtr_dyn.engines.pinocchio.adapter import BodyInertia
from mtr_dyn.validation.bodies import BODY_RTOL, body_table

# Link -> (mass kg, com m, inertia about the com kg m²) in the link frame, as the URDF
# below writes them. "wrist" hangs on "forearm" by a fixed joint turned 90° about x.
LINKS = {
    "upper": (1.2, (0.1, 0.0, 0.02), ((0.002, 0.0, 0.0), (0.0, 0.01, 0.0), (0.0, 0.0, 0.011))),
    "forearm": (0.7, (0.05, 0.01, 0.0), ((0.001, 0.0, 0.0), (0.0, 0.003, 0.0), (0.0, 0.0, 0.0035))),
    "wrist": (0.3, (0.0, 0.02, 0.01), ((0.0004, 0.0, 0.0), (0.0, 0.0005, 0.0), (0.0, 0.0, 0.0006))),
}
HOSTILE = '<b>"upper"</b>'
LIMIT = '<limit lower="-2" upper="2" effort="1" velocity="1"/>'


def _inertial(link: str) -> str:
    m, c, I_ = LINKS[link]
    return (f'<inertial><origin xyz="{c[0]} {c[1]} {c[2]}"/><mass value="{m}"/>'
            f'<inertia ixx="{I_[0][0]}" ixy="0" ixz="0" iyy="{I_[1][1]}" iyz="0" '
            f'izz="{I_[2][2]}"/></inertial>')


URDF = f"""<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="upper">{_inertial("upper")}</link>
  <link name="forearm">{_inertial("forearm")}</link>
  <link name="wrist">{_inertial("wrist")}</link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>{LIMIT}</joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="forearm"/>
    <origin xyz="0.2 0 0" rpy="0.3 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <joint name="weld" type="fixed"><parent link="forearm"/><child link="wrist"/>
    <origin xyz="0.15 0 0" rpy="1.5707963267948966 0 0"/></joint>
</robot>
"""


class PerLink:
    """A stand-in engine that reports the URDF's inertials per link (link frame), with
    ``scale`` multiplying the mass of the links it names."""

    def __init__(self, scale: dict[str, float] | None = None) -> None:
        self.scale = scale or {}

    def body_inertias(self) -> list[BodyInertia]:
        out = [BodyInertia("", "base", 0.0, np.zeros(3), np.zeros((3, 3)))]
        for name, (m, c, I_) in LINKS.items():
            out.append(BodyInertia("", name, m * self.scale.get(name, 1.0), np.array(c),
                                   np.array(I_)))
        return out


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "arm.urdf"
    path.write_text(URDF)
    return mtr_dyn.load_urdf(str(path)), str(path)


def _close(a: dict, b: dict) -> bool:
    return (abs(a["mass"] - b["mass"]) <= BODY_RTOL * max(a["mass"], 1.0)
            and np.allclose(a["com"], b["com"], rtol=0, atol=BODY_RTOL)
            and np.allclose(a["inertia"], b["inertia"], rtol=0, atol=BODY_RTOL))


def test_per_link_engines_are_combined_into_our_bodies(arm):
    robot, path = arm
    rows = body_table(robot, {"pinocchio": None, "mujoco": PerLink(), "drake": PerLink(),
                              "idyntree": PerLink()}, path)
    by = {r["body"]: r for r in rows}
    assert sorted(by) == ["forearm", "upper"]  # the fixed base is left out
    assert by["forearm"]["links"] == ["forearm", "wrist"]
    # The forearm body carries the welded wrist: 0.7 + 0.3 kg.
    assert by["forearm"]["drake"]["mass"] == pytest.approx(1.0, rel=BODY_RTOL)
    for row in rows:
        for src in ("urdf", "mujoco", "drake", "idyntree"):
            assert _close(row[src], row["mtr_dyn"]), (row["body"], src)
        assert row["differs"] == []
        assert "pinocchio" not in row  # no Pinocchio given: no column


def test_differs_lists_every_source_that_differs(arm):
    robot, path = arm
    rows = body_table(robot, {"mujoco": PerLink(), "drake": PerLink({"wrist": 1.5}),
                              "idyntree": PerLink({"wrist": 2.0})}, path)
    by = {r["body"]: r for r in rows}
    assert by["forearm"]["differs"] == ["drake", "idyntree"]
    assert by["forearm"]["drake"]["mass"] == pytest.approx(0.7 + 0.45, rel=BODY_RTOL)
    assert by["upper"]["differs"] == []


def test_unknown_engine_name_is_refused(arm):
    robot, path = arm
    with pytest.raises(ValueError, match="'drakee'"):
        body_table(robot, {"drakee": PerLink()}, path)


@pytest.mark.engines
def test_real_pinocchio_and_mujoco_columns(arm):
    from mtr_dyn.engines import load_mujoco, load_pinocchio

    robot, path = arm
    pin = load_pinocchio(path, floating_base=False, joint_names=robot.joint_names)
    mj = load_mujoco(path, floating_base=False, joint_names=robot.joint_names)
    rows = body_table(robot, {"pinocchio": pin, "mujoco": mj}, path)
    for row in rows:
        assert {"pinocchio", "mujoco", "urdf", "mtr_dyn"} <= set(row)
        assert row["differs"] == [], row


@pytest.mark.engines
@pytest.mark.parametrize("engine", ["drake", "idyntree"])
def test_real_drake_and_idyntree_columns(arm, engine):
    """Once the adapters exist: their per-link inertias, combined, equal ours."""
    module = pytest.importorskip(f"mtr_dyn.engines.{engine}.adapter")
    robot, path = arm
    adapter = getattr(module, f"load_{engine}")(path, floating_base=False,
                                                joint_names=robot.joint_names)
    rows = body_table(robot, {engine: adapter}, path)
    for row in rows:
        assert engine in row and row["differs"] == [], row


def test_report_shows_drake_and_idyntree_as_parsed_and_escapes_body_names():
    from mtr_dyn.report import render

    entry = {"mass": 1.2, "com": [0.1, 0.0, 0.02],
             "inertia": [[0.002, 0, 0], [0, 0.01, 0], [0, 0, 0.011]]}
    row = {"body": HOSTILE, "links": [HOSTILE], "mtr_dyn": entry, "urdf": entry,
           "pinocchio": entry, "mujoco": entry, "drake": {**entry, "mass": 1.8},
           "idyntree": entry, "differs": ["drake"]}
    page = render(document([robot("arm", "disagree", [], body_table=[row])]))
    header = page[page.index('<table class="body-table">'):]
    header = header[:header.index("</tr>")]
    cols = [html.unescape(c) for c in re.findall(r"<th>(.*?)</th>", header)]
    assert cols == ["body", "links", "urdf", "mtr_dyn", "pinocchio", "mujoco",
                    "drake (as parsed)", "idyntree (as parsed)"]
    assert HOSTILE not in page and "<b>" not in page
    assert "&lt;b&gt;&#34;upper&#34;&lt;/b&gt;" in page
    assert page.count('mono differs">1.8') == 1  # only Drake's cell is shaded


def test_body_table_keeps_replaced_adapters_apart(arm):
    """Each per-link engine's column is its own: one stand-in's change moves only its
    column (no shared state between the engines' entries)."""
    robot, path = arm
    base = body_table(robot, {"drake": PerLink(), "idyntree": PerLink()}, path)
    moved = body_table(robot, {"drake": PerLink({"upper": 3.0}), "idyntree": PerLink()}, path)
    for a, b in zip(base, moved, strict=True):
        assert a["idyntree"] == b["idyntree"]
    assert [(r["body"], r["differs"]) for r in moved] == [("upper", ["drake"]), ("forearm", [])]
