"""The catalogue groups one engine defect across robots, by cause, from the findings or
from a row's own cause records."""

from __future__ import annotations

from typing import Any

from mtr_dyn.validation.defects.catalogue import catalogue, causes_from_findings

VERSIONS = {"drake": "1.51.1", "pinocchio": "4.1.0", "example-robot-data-loaders": "5.0.0"}
WHY = ("(Drake's parser ignores <compiler settotalmass=\"14\">, which rescales MuJoCo's "
       "masses and inertias)")


def _finding(kind: str, body: str | None, detail: str) -> dict[str, Any]:
    return {"kind": kind, "body": body, "detail": detail}


def _cheetah(name: str) -> dict[str, Any]:
    """A row as the check writes one for an MJCF cheetah: Drake's and Pinocchio's mass
    and inertia lines for two bodies."""
    findings = []
    for body in ("torso", "bthigh"):
        findings += [
            _finding("engine_model_differs", body, f"MuJoCo and Drake: mass of body "
                     f"'{body}': MuJoCo 6.25, Drake 9.45, differs by 3.2 {WHY}"),
            _finding("engine_model_differs", body, f"MuJoCo and Drake: inertia of body "
                     f"'{body}': MuJoCo [1 2 3], Drake [2 3 4], differs by 1 {WHY}"),
            _finding("engine_model_differs", body,
                     f"MuJoCo and Pinocchio: mass of {body}: MuJoCo 6.25, Pinocchio 9.45"),
        ]
    findings.append(_finding("quantity_disagrees", None, "mass_matrix mtr_dyn~drake: ..."))
    return {"name": name, "source": "mjcf", "findings": findings}


def test_one_defect_across_two_robots_is_one_entry() -> None:
    defects = catalogue([_cheetah("a/cheetah"), _cheetah("b/cheetah")], VERSIONS)
    drake = [d for d in defects if d["engine"] == "drake"]
    assert [d["kind"] for d in drake] == ["settotalmass_ignored"]
    assert drake[0]["robots"] == ["a/cheetah", "b/cheetah"]
    assert drake[0]["bodies"] == {"a/cheetah": ["torso", "bthigh"],
                                  "b/cheetah": ["torso", "bthigh"]}
    assert drake[0]["version"] == "1.51.1"
    assert drake[0]["id"] == "drake-settotalmass_ignored"
    assert len(drake[0]["causes"]) == 4  # two bodies on each robot


def test_the_inertia_of_a_rescaled_body_is_the_mass_cause_not_another_defect() -> None:
    kinds = {(d["engine"], d["kind"]) for d in catalogue([_cheetah("c")], VERSIONS)}
    assert kinds == {("drake", "settotalmass_ignored"), ("pinocchio", "settotalmass_ignored")}


def test_massless_link_of_drake_is_named_with_its_link() -> None:
    row = {"name": "bolt", "source": "example-robot-data", "findings": [
        _finding("drake_importer_changed", "FL_FOOT",
                 "Drake's parser changed mass: URDF 0. -> Drake 1.; inertia: ..."),
        _finding("drake_importer_changed", "arm",
                 "Drake's parser changed inertia: URDF [1 1 5] -> Drake [1 1 1]"),
    ]}
    (d,) = catalogue([row], VERSIONS)
    assert (d["engine"], d["kind"], d["bodies"]) == ("drake", "massless_link_mass",
                                                     {"bolt": ["FL_FOOT"]})
    assert d["reproducer"] == "body_mass"


def test_pinocchio_missing_bodies_are_those_of_its_dropped_subtrees() -> None:
    row = {"name": "reacher", "source": "mjcf", "findings": [
        _finding("engine_structure_differs", None,
                 "Pinocchio's MJCF model has other joints than the file: missing ['t']"),
        _finding("engine_model_differs", "target",
                 "MuJoCo and Pinocchio: missing body of target: MuJoCo present, "
                 "Pinocchio absent"),
    ]}
    (d,) = catalogue([row], VERSIONS)
    assert (d["kind"], d["bodies"]) == ("subtrees_dropped", {"reacher": ["target"]})


def test_a_rows_own_cause_records_add_to_its_findings() -> None:
    """The parser findings give the defects the reproducers measure; the row's own
    cause records add a catalogued kind (Drake's massless link), never the model's own
    defects, and on an MJCF file never a kind its parser findings already name."""
    row = _cheetah("x")
    derived = {d["kind"] for d in catalogue([row], VERSIONS)}
    row["causes"] = [{"id": "drake:massless_link_mass:FOOT", "engine": "drake",
                      "kind": "massless_link_mass", "bodies": ["FOOT", "LEG"],
                      "text": "FOOT is massless"},
                     {"id": "drake:mass_differs:torso", "engine": "drake",
                      "kind": "mass_differs", "bodies": ["torso"], "text": "the rescaled mass"},
                     {"id": "model:triangle:L", "engine": "model", "kind": "triangle",
                      "bodies": ["L"], "text": "a model defect, not an engine's"}]
    found = {d["kind"]: d for d in catalogue([row], VERSIONS)}
    assert set(found) == derived | {"massless_link_mass"}
    d = found["massless_link_mass"]
    assert d["bodies"] == {"x": ["FOOT", "LEG"]}
    assert d["causes"] == ["x/drake:massless_link_mass:FOOT"]


def test_on_a_urdf_an_uncatalogued_cause_is_listed_with_its_text() -> None:
    """A URDF has no parser findings: a cause of a kind the catalogue has no entry for
    (Drake reading another mass) is listed as it is, with its text as the summary."""
    row = {"name": "arm", "source": "urdf", "findings": [], "causes": [
        {"id": "drake:mass_differs:link2", "engine": "drake", "kind": "mass_differs",
         "bodies": ["link2"], "text": "drake reads link2's mass as 2 kg, ours 1 kg"}]}
    (d,) = catalogue([row], VERSIONS)
    assert (d["id"], d["summary"], d["reproducer"]) == (
        "drake-mass_differs", "drake reads link2's mass as 2 kg, ours 1 kg", None)


def test_an_agreeing_row_has_no_defect() -> None:
    row = {"name": "ur5", "source": "urdf", "findings": [
        _finding("coriolis_matrix", None, "equal to Pinocchio's computeCoriolisMatrix")]}
    assert causes_from_findings(row) == []
    assert catalogue([row], VERSIONS) == []


def test_the_loaders_body_models_are_its_defect_with_its_version() -> None:
    row = {"name": "talos_legs (as loaded)", "source": "as loaded", "findings": [
        _finding("body_model_differs", "leg_left_6_link",
                 "body 'leg_left_6_link': mtr_dyn mass 1.60457 kg, com [0, 0, 0], inertia "
                 "diag [1, 1, 1]; as_loaded mass 1.61457 kg, com [0, 0, 0], inertia diag "
                 "[1, 1, 1]")]}
    (d,) = catalogue([row], VERSIONS)
    assert (d["engine"], d["version"]) == ("example_robot_data", "5.0.0")
    # The vote's cause names that column "pinocchio" (the loader's model): it is the
    # same defect, the loader's, and no second entry.
    row["causes"] = [{"id": "pinocchio:mass_differs:leg_left_6_link", "engine": "pinocchio",
                      "kind": "mass_differs", "bodies": ["leg_left_6_link"], "text": "t"}]
    assert [x["id"] for x in catalogue([row], VERSIONS)] == [d["id"]]


def test_pinocchios_dropped_root_pose_is_its_own_defect_with_a_reproducer() -> None:
    """The joint-placement finding that names a dropped root pose (the lead's Pinocchio
    placements) is the root_pose_dropped defect, measured by the axis_line reproducer;
    another placement difference stays a plain joint_placement."""
    row = {"name": "rp", "source": "mjcf", "findings": [
        _finding("engine_model_differs", "arm",
                 "MuJoCo and Pinocchio: joint placement of joint 'shoulder' of body 'arm': "
                 "MuJoCo anchor [0.37 -0.13 0.7] m, axis [-0.71 0.71 0.], Pinocchio axis "
                 "through [0.1 0. 0.2] m, axis [0. 1. 0.] (Pinocchio's MJCF parser dropped "
                 "the pos/quat of the jointless root body 'stand': its joints are placed as "
                 "if that body were at the world origin)"),
        _finding("engine_model_differs", "fore",
                 "MuJoCo and Pinocchio: joint placement of joint 'elbow' of body 'fore': "
                 "MuJoCo anchor [0 0 0] m, axis [1 0 0], Pinocchio axis through [0 0 1] m")]}
    found = {d["kind"]: d for d in catalogue([row], VERSIONS)}
    assert set(found) == {"root_pose_dropped", "joint_placement"}
    assert found["root_pose_dropped"]["reproducer"] == "axis_line"
    assert found["root_pose_dropped"]["bodies"] == {"rp": ["arm"]}
