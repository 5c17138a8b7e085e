"""Causes ranked by physics (mtr_dyn.validation.causes): the body that makes a quantity
differ, at the robot's scale, and the massless link with inertia behind its parent.

The tables are built from models read from URDF text (ours, and a second text standing
for the engine that reads otherwise); the expectations are what the test changed in
that text, never a number taken from the module. Two end-to-end cases run the real
engines: a hand-built humanoid (a 7.9e-67 kg·m² head, two massless torso links with
inertia) and bolt (FL_FOOT, FR_FOOT).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers.strategies import random_urdf
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.validation import causes
from mtr_dyn.validation.vote import odd_bodies

#: Drake's reading of a link of mass 0 (the issue's "1 kg sphere"; the engine's doc).
DRAKE_MASS = 1.0
#: The head of the humanoid the issue met: its inertia and how far an engine's is off.
HEAD_INERTIA, HEAD_OFF = 7.9e-67, 8e-19
MAJORITY = ["mtr_dyn", "pinocchio", "mujoco"]


def _entry(body) -> dict:
    return {"mass": float(body.mass), "com": [float(x) for x in body.com],
            "inertia": [[float(x) for x in r] for r in body.inertia]}


def table(ours_text: str, theirs_text: str, floating: bool) -> list[dict]:
    """Rows of the per-body table: ours (and two engines that read as we do) from
    ``ours_text``, ``drake`` from ``theirs_text``; ``differs`` where the entries are
    not the same numbers."""
    ours = robot_from_urdf_text(ours_text, floating, file="ours.urdf")
    arms = causes.lever_arms(ours)
    theirs = {b.name: b for b in robot_from_urdf_text(theirs_text, floating, file="t.urdf").bodies}
    rows = []
    for b, body in enumerate(ours.bodies):
        if b == 0 and not floating:
            continue
        row = {"body": body.name, "links": list(body.links),
               **{k: _entry(body) for k in MAJORITY}, "drake": _entry(theirs[body.name]),
               "lever_arm": arms[body.name]}
        row["differs"] = [] if row["drake"] == row["mtr_dyn"] else ["drake"]
        rows.append(row)
    return rows


def drake_vote(quantity: str = "mass_matrix") -> dict:
    return {"quantity": quantity, "verdict": "odd_one_out", "minority": ["drake"],
            "groups": [MAJORITY, ["drake"]], "body": None}


def file_inertials(text: str) -> dict[str, tuple[float, np.ndarray]]:
    """Link -> (mass, principal moments as a diagonal) as the URDF text writes them."""
    out = {}
    for link in ET.fromstring(text).iter("link"):
        el = link.find("inertial")
        if el is None:
            out[link.get("name")] = (0.0, np.zeros((3, 3)))
            continue
        I_ = el.find("inertia").attrib
        out[link.get("name")] = (float(el.find("mass").get("value")),
                                 np.diag([float(I_[k]) for k in ("ixx", "iyy", "izz")]))
    return out


def set_link(text: str, link: str, mass: float | None = None, scale: float = 1.0) -> str:
    """``text`` with ``link``'s mass replaced and its principal moments scaled."""
    root = ET.fromstring(text)
    el = next(x for x in root.iter("link") if x.get("name") == link).find("inertial")
    if mass is not None:
        el.find("mass").set("value", repr(mass))
    for k in ("ixx", "iyy", "izz"):
        el.find("inertia").set(k, repr(float(el.find("inertia").get(k)) * scale))
    return ET.tostring(root, encoding="unicode")


def add_decoy(rows: list[dict], body: str) -> None:
    """Make ``body`` the humanoid's head: an inertia of 7.9e-67 kg·m² in every column,
    8e-19 off in Drake's (a relative difference of 1e17, a physical one of nothing)."""
    for row in rows:
        if row["body"] == body:
            for k in (*MAJORITY, "drake"):
                row[k]["inertia"] = (np.eye(3) * HEAD_INERTIA).tolist()
            row["drake"]["inertia"] = (np.eye(3) * (HEAD_INERTIA + HEAD_OFF)).tolist()
            row["differs"] = ["drake"]


# ------------------------------------------------------------- the ranking --
def test_a_kilogram_outranks_a_huge_relative_difference_of_a_tiny_inertia():
    """The issue's humanoid in numbers: the head's relative difference is 1e17, the
    torso's 2 kg is the cause; the vote's body is the torso, and the head is not a
    cause at all (below the floor at this robot's scale)."""
    def row(name, mass, inertia, drake_mass, drake_inertia):
        e = lambda m, i: {"mass": m, "com": [0.0, 0.0, 0.1], "inertia": (np.eye(3) * i).tolist()}  # noqa: E731
        return {"body": name, "links": [name], **{k: e(mass, inertia) for k in MAJORITY},
                "drake": e(drake_mass, drake_inertia), "differs": ["drake"], "lever_arm": 0.5}

    rows = [row("head", 1.0, HEAD_INERTIA, 1.0, HEAD_INERTIA + HEAD_OFF),
            row("torso", 8.0, 0.2, 10.0, 0.2)]
    assert odd_bodies(rows, ["drake"], MAJORITY) == ["torso"]
    found = causes.find_causes(rows, [drake_vote()])
    assert [c["bodies"] for c in found] == [["torso"]]
    assert found[0]["kind"] == "mass_differs" and found[0]["unit"] == "kg·m²"
    # 2 kg at the robot's size (0.5 m): |Δm| L² = 0.5 kg·m², the com unmoved.
    assert found[0]["amount"] == pytest.approx(2.0 * 0.5**2)


def test_the_score_weighs_mass_by_the_squared_size_and_the_com_by_mass_times_size():
    a = {"mass": 2.0, "com": [0.0, 0.0, 0.0], "inertia": np.zeros((3, 3)).tolist()}
    heavier = {**a, "mass": 3.0}
    moved = {**a, "com": [0.0, 0.01, 0.0]}
    turned = {**a, "inertia": np.diag([0.0, 0.0, 0.25]).tolist()}
    L = 2.0
    assert causes.score(a, heavier, L) == pytest.approx(1.0 * L**2)
    assert causes.score(a, moved, L) == pytest.approx(2 * 2.0 * 0.01 * L)
    assert causes.score(a, turned, L) == pytest.approx(0.25)


def test_round_off_below_the_floor_names_no_body():
    e = {"mass": 1.0, "com": [0.0, 0.0, 0.0], "inertia": np.eye(3).tolist()}
    off = {**e, "mass": 1.0 + 1e-13}
    row = {"body": "b", "links": ["b"], "mtr_dyn": e, "pinocchio": e, "mujoco": e,
           "drake": off, "differs": ["drake"], "lever_arm": 1.0}
    assert odd_bodies([row], ["drake"], MAJORITY) == []
    assert causes.find_causes([row], [drake_vote()]) == []


# -------------------------------------------------- the property of the issue --
@st.composite
def one_cause(draw: st.DrawFn) -> tuple[str, str, bool, str, str | None]:
    """(the URDF as written, as the odd engine reads it, floating, the body or link that
    is the cause, a decoy body with a tiny inertia or None)."""
    rr = draw(random_urdf(max_bodies=6))
    robot = robot_from_urdf_text(rr.urdf, rr.floating_base, file="r.urdf")
    in_table = [f.name for f in robot.frames if f.body > 0 or rr.floating_base]
    link = draw(st.sampled_from(in_table))
    if draw(st.booleans()):
        # Made massless with inertia in the file: the odd engine gives it 1 kg.
        written = set_link(rr.urdf, link, mass=0.0)
        theirs = set_link(rr.urdf, link, mass=DRAKE_MASS)
        cause = link
    else:
        # One inertia changed in the odd engine's source: the cause is the body it is on.
        written = rr.urdf
        theirs = set_link(rr.urdf, link, scale=draw(st.floats(1.1, 3.0)))
        cause = robot.bodies[robot.frame(link).body].name  # the body it is merged into
    home = robot.bodies[robot.frame(link).body].name
    others = [b.name for i, b in enumerate(robot.bodies)
              if (i > 0 or rr.floating_base) and b.name != home]
    decoy = draw(st.sampled_from(others)) if others and draw(st.booleans()) else None
    return written, theirs, rr.floating_base, cause, decoy


@given(one_cause())
def test_the_top_cause_is_the_body_the_model_changed(case):
    written, theirs, floating, cause, decoy = case
    rows = table(written, theirs, floating)
    if decoy is not None:
        add_decoy(rows, decoy)
    found = causes.find_causes(rows, [drake_vote()], link_inertials=file_inertials(written))
    assert found, rows
    assert found[0]["bodies"][0] == cause
    assert found[0]["engine"] == "drake" and found[0]["quantities"] == ["mass_matrix"]
    assert all(decoy not in c["bodies"] for c in found)
    assert odd_bodies(rows, ["drake"], MAJORITY)[0] in {cause, *found[0]["bodies"]}


def test_a_massless_link_on_a_fixed_joint_is_named_before_its_body():
    text = HUMANOID
    theirs = set_link(set_link(text, "torso_a", mass=DRAKE_MASS), "torso_b", mass=DRAKE_MASS)
    rows = table(text, theirs, True)
    found = causes.find_causes(rows, [drake_vote()], link_inertials=file_inertials(text),
                               file="h.urdf", line_of=lambda tag, name: len(name))
    assert [c["bodies"] for c in found] == [["torso_a", "torso"], ["torso_b", "torso"]]
    assert {c["kind"] for c in found} == {"massless_link_mass"}
    assert [c["amount"] for c in found] == pytest.approx([DRAKE_MASS, DRAKE_MASS])
    assert found[0]["id"] == "drake:massless_link_mass:torso_a"
    assert found[0]["elements"] == [
        {"tag": "link", "name": "torso_a", "file": "h.urdf", "line": len("torso_a")},
        {"tag": "link", "name": "torso", "file": "h.urdf", "line": len("torso")},
    ]
    assert "'torso_a'" in found[0]["text"] and "1 kg" in found[0]["text"]


def test_a_dropped_massless_inertia_is_named_by_its_trace():
    """iDynTree's reading: the massless link becomes a frame, its tensor is gone."""
    text = HUMANOID
    theirs = set_link(set_link(text, "torso_a", scale=0.0), "torso_b", scale=0.0)
    rows = table(text, theirs, True)
    found = causes.find_causes(rows, [drake_vote()], link_inertials=file_inertials(text))
    assert {c["kind"] for c in found} == {"massless_link_inertia_dropped"}
    # The amount is each link's own tensor: 3 equal moments 1e-4 and 2e-4 (2-norm).
    assert sorted(c["amount"] for c in found) == pytest.approx([1e-4, 2e-4])


def test_jacobian_votes_are_explained_by_no_body():
    text = HUMANOID
    rows = table(text, set_link(text, "torso", scale=2.0), True)
    assert causes.find_causes(rows, [drake_vote("jacobian")]) == []


def test_explains_needs_the_quantity_and_the_engine_in_the_pair():
    c = {"engine": "drake", "quantities": ["mass_matrix"]}
    assert causes.explains(c, "mass_matrix", "mtr_dyn~drake")
    assert not causes.explains(c, "gravity", "mtr_dyn~drake")
    assert not causes.explains(c, "mass_matrix", "mtr_dyn~mujoco")


def test_the_robot_size_is_the_largest_lever_arm_and_never_zero():
    e = {"mass": 1.0, "com": [0.0, 0.0, 0.0], "inertia": np.zeros((3, 3)).tolist()}
    assert causes.robot_size([{"body": "a", "mtr_dyn": e, "lever_arm": 0.7}]) == 0.7
    assert causes.robot_size([{"body": "a", "mtr_dyn": e}]) == causes.LENGTH_FLOOR
    robot = robot_from_urdf_text(HUMANOID, True, file="h.urdf")
    arms = causes.lever_arms(robot)
    # head: joint at 0.1 + 0.5 m above the pelvis, com 0.1 m above its joint.
    assert arms["head"] == pytest.approx(0.7)
    assert arms["leg"] == pytest.approx(0.4)


# ---------------------------------------------------------- end to end --
def _link(name: str, mass: float, moment: float, com: str = "0 0 0") -> str:
    return (f'  <link name="{name}">\n    <inertial><origin xyz="{com}"/>'
            f'<mass value="{mass}"/>\n      <inertia ixx="{moment}" ixy="0" ixz="0" '
            f'iyy="{moment}" iyz="0" izz="{moment}"/></inertial>\n  </link>\n')


def _joint(name: str, kind: str, parent: str, child: str, xyz: str) -> str:
    limit = '<limit lower="-2" upper="2" effort="1" velocity="1"/>' if kind == "revolute" else ""
    return (f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}"/><axis xyz="0 1 0"/>{limit}</joint>\n')


#: The issue's humanoid, small: a head of inertia 7.9e-67 kg·m², two massless torso
#: links with inertia on fixed joints (Drake makes each 1 kg).
HUMANOID = (
    '<robot name="humanoid">\n'
    + _link("pelvis", 10, 0.1) + _link("torso", 8, 0.2, "0 0 0.2")
    + _link("torso_a", 0, 1e-4) + _link("torso_b", 0, 2e-4)
    + _link("head", 1.0, HEAD_INERTIA, "0 0 0.1") + _link("leg", 4, 0.05, "0 0 -0.3")
    + _joint("j_torso", "revolute", "pelvis", "torso", "0 0 0.1")
    + _joint("j_a", "fixed", "torso", "torso_a", "0 0 0.2")
    + _joint("j_b", "fixed", "torso", "torso_b", "0 0.1 0.3")
    + _joint("j_head", "revolute", "torso", "head", "0 0 0.5")
    + _joint("j_leg", "revolute", "pelvis", "leg", "0 0 -0.1")
    + "</robot>\n"
)


def line_of(text: str, name: str) -> int:
    """The line of ``<link name="name">`` in ``text``, by plain search."""
    return next(i for i, s in enumerate(text.splitlines(), 1) if f'<link name="{name}">' in s)


@pytest.mark.engines
def test_the_humanoid_names_the_torso_links_not_the_head(tmp_path):
    from mtr_dyn.validation.check import check_robot
    from mtr_dyn.validation.sources import RobotSource

    path = tmp_path / "humanoid.urdf"
    path.write_text(HUMANOID)
    res = check_robot(RobotSource("humanoid", str(path), True), 3, 0)
    assert res.causes, res.votes
    top = res.causes[0]
    assert top["engine"] == "drake" and top["kind"] == "massless_link_mass"
    assert top["bodies"][0] in ("torso_a", "torso_b") and top["bodies"][1] == "torso"
    assert top["elements"][0]["line"] == line_of(HUMANOID, top["bodies"][0])
    assert top["elements"][1]["line"] == line_of(HUMANOID, "torso")
    assert all("head" not in c["bodies"] for c in res.causes)
    assert {v["body"] for v in res.votes if v["minority"]} == {"torso"}


# -------------------------------------------- the cause in every face --
HOSTILE = 'a"b<c>&d\n::e,f:g|h%0A'


def _doc_with_cause(name: str) -> dict:
    cause = {"id": f"drake:massless_link_mass:{name}", "engine": "drake",
             "kind": "massless_link_mass", "bodies": [name, "fore"],
             "elements": [{"tag": "link", "name": name, "file": "r.urdf", "line": 7},
                          {"tag": "link", "name": "fore", "file": "r.urdf", "line": 3}],
             "amount": 1.0, "unit": "kg", "quantities": ["mass_matrix"], "text": ""}
    cause["text"] = causes.cause_text(cause)
    comps = [{"quantity": "mass_matrix", "pair": p, "max_abs": 1.0, "max_rel": 0.5,
              "tolerance": 1e-10, "passed": False, "worst_sample": 0, "rel_per_sample": [0.5]}
             for p in ("mtr_dyn~drake", "pinocchio~drake", "mujoco~drake")]
    robot = {"name": "r", "source": "urdf", "nq": 1, "nv": 1, "status": "disagree",
             "error": None, "comparisons": comps, "not_compared": [], "findings": [],
             "urdf_path": "r.urdf", "votes": [], "causes": [cause], "engines_loaded": [
                 "mtr_dyn", "pinocchio", "mujoco", "drake"], "engines_absent": {}}
    return {"robots": [robot], "implementations": [], "versions": {}}


def test_the_text_line_names_the_top_cause():
    from mtr_dyn.cli.console import summary_line

    line = summary_line(_doc_with_cause("tool")["robots"][0])
    assert "  cause: drake gives the massless link 'tool'" in line and "\n" not in line


def test_one_github_annotation_and_one_junit_failure_per_cause_with_escaped_names():
    from mtr_dyn.formats.github import to_github
    from mtr_dyn.formats.junit import to_junit

    doc = _doc_with_cause(HOSTILE)
    (line,) = to_github(doc, root="/nowhere").splitlines()  # one line: no raw break
    assert line.startswith("::error file=r.urdf,line=7,title=r drake massless_link_mass ")
    message = line.split("::", 2)[2]
    unescaped = message.replace("%0A", "\n").replace("%0D", "\r").replace("%25", "%")
    assert f"bodies: {HOSTILE}, fore" in unescaped
    root = ET.fromstring(to_junit(doc))
    assert root.get("failures") == "1"


@pytest.mark.engines
def test_bolt_gives_one_annotation_per_cause_at_the_feet():
    """Issue 22: bolt gave 11 annotations at FL_LOWER_LEG's line; its causes are the
    massless feet with inertia, one per engine that reads them otherwise. (The feet are
    also the model's own defect: one model annotation each, at the same lines.)"""
    from pathlib import Path

    from mtr_dyn.formats.github import to_github
    from mtr_dyn.validation.check import check_robot
    from mtr_dyn.validation.sources import standard_sources

    (src,) = standard_sources(["bolt"])
    res = check_robot(src, 2, 0).to_json()
    text = Path(src.urdf_path).read_text()
    feet = {line_of(text, "FL_FOOT"), line_of(text, "FR_FOOT")}
    every = to_github({"robots": [res]}).splitlines()
    lines = [s for s in every if "invalid model" not in s]
    model = [s for s in every if "invalid model" in s]
    at = [int(s.split("line=", 1)[1].split(",", 1)[0]) for s in lines]
    assert set(at) == feet and len(lines) == len(res["causes"]) == len(
        {c["id"] for c in res["causes"]})
    assert {int(s.split("line=", 1)[1].split(",", 1)[0]) for s in model} == feet
    assert {c["engine"] for c in res["causes"]} <= {"drake", "idyntree"}
    assert all(c["bodies"][0] in ("FL_FOOT", "FR_FOOT") for c in res["causes"])


def test_every_mass_by_one_factor_is_one_cause():
    """MJCF's settotalmass read otherwise (Pinocchio, Drake on half_cheetah): every mass
    scaled by one factor is one cause, its bodies in order of score."""
    def row(name, mass, factor):
        e = lambda m: {"mass": m, "com": [0.0, 0.0, 0.1], "inertia": (np.eye(3) * m).tolist()}  # noqa: E731
        return {"body": name, "links": [name], **{k: e(mass) for k in MAJORITY},
                "drake": e(mass * factor), "differs": ["drake"], "lever_arm": 1.0}

    rows = [row("a", 1.0, 1.5), row("b", 3.0, 1.5), row("c", 2.0, 1.5)]
    (found,) = causes.find_causes(rows, [drake_vote()])
    assert found["kind"] == "masses_scaled" and found["amount"] == pytest.approx(1.5)
    assert found["bodies"] == ["b", "c", "a"] and found["id"] == "drake:masses_scaled:b"
    assert "1.5 × ours" in found["text"] and "of 3 bodies" in found["text"]
    # One body off alone is that body, not a scaling.
    rows = [row("a", 1.0, 1.0), row("b", 3.0, 1.5), row("c", 2.0, 1.0)]
    for r in rows:
        r["differs"] = ["drake"] if r["drake"] != r["mtr_dyn"] else []
    assert [c["bodies"] for c in causes.find_causes(rows, [drake_vote()])] == [["b"]]


def test_a_joint_an_mjcf_parser_places_otherwise_is_the_cause_of_its_jacobian():
    """Where the table explains nothing (the masses agree), the body whose joint an
    engine's MJCF parser placed otherwise than MuJoCo is the cause, Jacobians included."""
    e = {"mass": 1.0, "com": [0.0, 0.0, 0.0], "inertia": np.eye(3).tolist()}
    rows = [{"body": "thigh", "links": ["thigh"], "mtr_dyn": e, "mujoco": e, "drake": e,
             "differs": []}]
    votes = [{"quantity": q, "minority": ["drake"], "groups": [MAJORITY, ["drake"]]}
             for q in ("mass_matrix", "jacobian")]
    what = "joint placement of joint 'hip_x' of body 'thigh'"
    (found,) = causes.find_causes(rows, votes, parser_differences=[("drake", "thigh", what)],
                                  file="m.xml", tag="body", line_of=lambda tag, name: 9)
    assert found["kind"] == "joint_placement_differs" and found["bodies"] == ["thigh"]
    assert found["quantities"] == ["mass_matrix", "jacobian"]
    assert found["elements"] == [{"tag": "body", "name": "thigh", "file": "m.xml", "line": 9}]
    assert what in found["text"]
    # Without MuJoCo in the majority, nothing defines the format: no such cause.
    votes = [{**v, "groups": [["mtr_dyn", "pinocchio", "idyntree"], ["drake"]]} for v in votes]
    assert causes.find_causes(rows, votes, parser_differences=[("drake", "thigh", what)]) == []
