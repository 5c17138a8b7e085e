"""Model against model (issue 23, section 1): the same file, hand-edited copies whose
amounts are known from the edit, a renamed joint, a URDF against an MJCF written by hand
to the same robot, and a URDF against MuJoCo's own export of it."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from helpers.model_pairs import arm_mjcf, arm_sdf, arm_urdf, mujoco_export, write
from helpers.strategies import bounded, robots, unit_vectors
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mtr_dyn.errors import ModelError
from mtr_dyn.io.dh import to_urdf
from mtr_dyn.io.urdf import load_urdf
from mtr_dyn.model.diff import model_scale, significant
from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.model_compare import COMPARED, compare_models, consequence
from mtr_dyn.validation.model_comparison import EXIT_BAD_INPUT, EXIT_DIFFERENT, EXIT_EQUIVALENT

#: An amount computed from an edit and the one the comparison reports agree to the
#: round-off of subtracting two numbers of the file (~1e-16 relative); 1e-9 leaves room.
AMOUNT_RTOL = 1e-9
#: MuJoCo writes 6 significant digits: what its export changes is ~5e-7 relative of a
#: number, and a few times that through a principal-axes rebuild; 1e-5 bounds it.
EXPORT_ROUNDING = 1e-5
#: The --rtol at which MuJoCo's export is the same robot: ten times EXPORT_ROUNDING.
EXPORT_RTOL = 1e-4
SAMPLES = 6


def _arm(tmp_path: Path, name: str = "arm.urdf", **edits: object) -> str:
    return write(tmp_path / name, arm_urdf(**edits))


def _named(result) -> dict[tuple[str, str, str], float | None]:
    return {(d.difference.element, d.difference.name, d.difference.field): d.difference.amount
            for d in result.differences}


# ------------------------------------------------------------------ the same --
def test_the_same_file_is_equivalent_with_nothing_different(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    result = compare_models(a, a, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT and result.status == "equivalent"
    assert result.differences == () and result.not_compared == ()
    assert [r.name for r in result.quantities] == list(COMPARED)
    assert all(r.max_rel == 0.0 and r.passed for r in result.quantities)


def test_a_massless_body_in_both_models_is_agreement_not_a_difference(tmp_path: Path) -> None:
    # D is singular (the slide moves no mass): q̈ is undefined (NaN) in both models alike.
    a = _arm(tmp_path, l3_mass="0", l3_inertia=("0", "0", "0"))
    result = compare_models(a, a, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT, result.reason
    b = _arm(tmp_path, "b.urdf")
    assert compare_models(a, b, samples=SAMPLES).exit_code == EXIT_DIFFERENT


def test_a_robot_object_and_a_copy_of_its_file_compare_exactly(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    result = compare_models(load_urdf(a), a, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT and result.differences == ()


def test_visuals_and_formatting_are_no_difference(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    text = arm_urdf().replace('<visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>',
                              "<!-- no visual -->").replace("  ", "\t")
    b = write(tmp_path / "b.urdf", text)
    assert compare_models(a, b, samples=SAMPLES).exit_code == EXIT_EQUIVALENT


def _two_branches(order: list[int]) -> str:
    """A root with two branches (ja1 -> ja2, and jb1); ``order`` lists the file's
    elements (3 links after the root, 3 joints), so B's dofs come in another order."""
    def link(n: str, m: str, com: str) -> str:
        return (f'<link name="{n}"><inertial><origin xyz="{com}"/><mass value="{m}"/>'
                '<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/>'
                "</inertial></link>")

    def joint(n: str, p: str, c: str, xyz: str, axis: str) -> str:
        return (f'<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
                f'<origin xyz="{xyz}"/><axis xyz="{axis}"/>'
                '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>')

    parts = [link("base", "1", "0 0 0"), link("a1", "1.5", "0.1 0 0.2"),
             link("a2", "0.7", "0 0.1 0.1"), link("b1", "2", "0 0 0.3"),
             joint("ja1", "base", "a1", "0.2 0 0", "0 0 1"),
             joint("ja2", "a1", "a2", "0 0 0.4", "0 1 0"),
             joint("jb1", "base", "b1", "-0.2 0 0", "1 0 0")]
    return '<robot name="t">' + "".join(parts[i] for i in order) + "</robot>"


@pytest.mark.parametrize("floating", [False, True])
def test_bs_values_are_taken_in_as_dof_order(floating: bool) -> None:
    from mtr_dyn.io.urdf import robot_from_urdf_text

    a = robot_from_urdf_text(_two_branches([0, 1, 2, 3, 4, 5, 6]), floating)
    b = robot_from_urdf_text(_two_branches([0, 3, 1, 2, 6, 4, 5]), floating)
    assert a.joint_names != b.joint_names and set(a.joint_names) == set(b.joint_names)
    result = compare_models(a, b, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT and result.differences == ()
    # The same robot in another order: equal to round-off (a floating base's
    # composite sums run in another order), not merely within the tolerance.
    assert all(r.max_rel < 1e-14 for r in result.quantities)


# ------------------------------------------------------------------ the edits --
@pytest.mark.parametrize(
    ("edit", "element", "expected"),
    [
        # j2's origin moved 5 mm along x: 0.005 m in the parent body frame.
        ({"j2_xyz": "0.005 0.05 0.4"}, ("joint", "j2", "origin_translation"), 0.005),
        # j2's axis tilted 0.1 rad about x: (0, cos 0.1, sin 0.1) against (0, 1, 0).
        ({"j2_axis": f"0 {math.cos(0.1)!r} {math.sin(0.1)!r}"}, ("joint", "j2", "axis"), 0.1),
        # l2's mass × 1.5: 1.5 kg -> 2.25 kg.
        ({"l2_mass": "2.25"}, ("body", "l2", "mass"), 0.75),
        # j1's upper limit 1.5 rad -> 1.2 rad.
        ({"j1_upper": "1.2"}, ("joint", "j1", "upper"), 0.3),
        # j1's damping 0.1 -> 0.3 N m s/rad.
        ({"j1_damping": "0.3"}, ("joint", "j1", "damping"), 0.2),
        # l3's com moved 2 cm along z: 0.05 m -> 0.07 m.
        ({"l3_com": "0 0 0.07"}, ("body", "l3", "com"), 0.02),
        # l1's izz 0.004 -> 0.006: ‖ΔI‖₂ / ‖I‖₂ = 0.002 / 0.02.
        ({"l1_inertia": ("0.02", "0.02", "0.006")}, ("body", "l1", "inertia"), 0.1),
    ],
)
def test_each_edit_is_named_with_its_amount(
    tmp_path: Path, edit: dict, element: tuple[str, str, str], expected: float
) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", **edit)
    result = compare_models(a, b, samples=SAMPLES)
    named = _named(result)
    assert set(named) == {element}
    assert named[element] == pytest.approx(expected, rel=AMOUNT_RTOL)
    assert result.exit_code == EXIT_DIFFERENT
    assert element[1] in result.text().splitlines()[2]  # the first line after A and B


def test_an_armature_edit_is_named_with_its_amount(tmp_path: Path) -> None:
    a = write(tmp_path / "a.xml", arm_mjcf())
    b = write(tmp_path / "b.xml", arm_mjcf(j1_armature="0.05"))
    result = compare_models(a, b, samples=SAMPLES)
    named = _named(result)
    assert set(named) == {("joint", "j1", "armature")}
    assert named["joint", "j1", "armature"] == pytest.approx(0.05, rel=AMOUNT_RTOL)
    mass_matrix = next(r for r in result.quantities if r.name == "mass_matrix")
    assert not mass_matrix.passed and mass_matrix.where == "j1, j1"


def test_a_kinematic_edit_moves_the_quantities_and_says_where(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", j3_xyz="0 0 0.35")
    result = compare_models(a, b, samples=SAMPLES)
    by_name = {r.name: r for r in result.quantities}
    assert not by_name["gravity"].passed and by_name["gravity"].max_rel > 1e-3
    assert by_name["jacobian"].where.startswith("l3, row")


def test_several_edits_come_largest_consequence_first(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    # 5 mm on a ~1 m arm (5e-3 of L) and a tilt of 0.1 rad (0.1 of 1).
    b = _arm(tmp_path, "edited.urdf", j2_xyz="0.005 0.05 0.4",
             j3_axis=f"0 {math.sin(0.1)!r} {math.cos(0.1)!r}")
    result = compare_models(a, b, samples=SAMPLES)
    assert [d.difference.field for d in result.differences] == ["axis", "origin_translation"]


# ------------------------------------------------------------- renamed joints --
def test_a_renamed_joint_is_bad_input_naming_it_then_matched_with_a_map(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = write(tmp_path / "renamed.urdf", arm_urdf(names={"j2": "elbow"}))
    result = compare_models(a, b, samples=SAMPLES)
    assert result.exit_code == EXIT_BAD_INPUT and result.status == "not compared"
    assert result.only_a == ("j2",) and result.only_b == ("elbow",)
    assert result.quantities == ()
    assert "--map j2=elbow" in result.reason and "not compared" in result.reason
    assert "quantities: not compared" in result.text()
    assert "agree" not in result.text() and "equivalent" not in result.text().lower()
    mapped = compare_models(a, b, joint_map={"j2": "elbow"}, samples=SAMPLES)
    assert mapped.exit_code == EXIT_EQUIVALENT and mapped.differences == ()


def test_an_unknown_name_in_the_map_is_bad_input(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    with pytest.raises(ModelError, match="nope"):
        compare_models(a, a, joint_map={"nope": "j1"})


# ----------------------------------------------------------------- bad input --
@pytest.mark.parametrize("rtol", [0.0, 1.0, -1e-3, math.inf, math.nan, 2.0])
def test_rtol_must_be_finite_and_in_the_open_unit_interval(tmp_path: Path, rtol: float) -> None:
    a = _arm(tmp_path)
    with pytest.raises(ModelError, match="rtol"):
        compare_models(a, a, rtol=rtol)


def test_a_missing_file_is_refused_naming_it(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    with pytest.raises(ModelError, match="gone.urdf"):
        compare_models(a, tmp_path / "gone.urdf")


def _sdf_reader() -> str:
    from mtr_dyn.engines.base import ENGINES

    return next(r.name for r in ENGINES if "sdf" in r.formats)


def _not_sdf_reader() -> str:
    from mtr_dyn.engines.base import ENGINES

    return next(r.name for r in ENGINES if "sdf" not in r.formats)


def test_an_sdf_file_is_refused_without_an_engine_that_reads_it(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    sdf = write(tmp_path / "arm.sdf", arm_sdf())
    with pytest.raises(ModelError, match=rf"arm\.sdf.*SDF.*--engine {_sdf_reader()}"):
        compare_models(a, sdf)
    with pytest.raises(ModelError, match=rf"{_not_sdf_reader()} reads no SDF"):
        compare_models(a, sdf, engine=_not_sdf_reader())


@pytest.mark.engines
def test_an_sdf_file_is_compared_by_the_engine_that_reads_it(tmp_path: Path) -> None:
    engine = _sdf_reader()
    a = _arm(tmp_path)
    sdf = write(tmp_path / "arm.sdf", arm_sdf())
    result = compare_models(a, sdf, engine=engine, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT, result.reason
    assert result.quantities == () and "reads no SDF" in (result.ours_absent or "")
    assert result.differences == () and result.differences_absent
    assert [r.name for r in result.engine_quantities] == list(COMPARED)
    assert all(r.max_rel < 1e-12 for r in result.engine_quantities)
    assert "differences: not compared" in result.text()
    # An SDF against an edited SDF: both read by the engine alone (states within ±π).
    edited = write(tmp_path / "edited.sdf", arm_sdf(l2_mass="2.25"))
    moved = compare_models(sdf, edited, engine=engine, samples=SAMPLES)
    assert moved.exit_code == EXIT_DIFFERENT
    by_name = {r.name: r for r in moved.engine_quantities}
    assert not by_name["gravity"].passed and by_name["jacobian"].max_rel == 0.0
    renamed = write(tmp_path / "renamed.urdf", arm_urdf(names={"j1": "base"}))
    unmatched = compare_models(renamed, sdf, engine=engine, samples=SAMPLES)
    assert unmatched.exit_code == EXIT_BAD_INPUT and "--map base=j1" in unmatched.reason


# ----------------------------------------------------------- URDF and MJCF --
def test_a_urdf_and_an_mjcf_written_to_the_same_robot_are_equivalent(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = write(tmp_path / "arm.xml", arm_mjcf())
    result = compare_models(a, b, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT
    assert result.differences == ()
    assert all(r.max_rel < 1e-12 for r in result.quantities)
    # The URDF states velocity limits; MJCF has none.
    assert {(d.difference.name, d.difference.field) for d in result.not_compared} == {
        (j, "velocity") for j in ("j1", "j2", "j3")
    }
    assert "not compared: velocity" in result.text()


def test_a_continuous_joint_and_an_mjcf_hinge_without_range_are_the_same(
    tmp_path: Path
) -> None:
    urdf = arm_urdf().replace('name="j1" type="revolute"', 'name="j1" type="continuous"')
    a = write(tmp_path / "a.urdf", urdf.replace('lower="-1.5" upper="1.5" ', ""))
    b = write(tmp_path / "b.xml", arm_mjcf().replace('range="-1.5 1.5" ', ""))
    result = compare_models(a, b, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT, result.reason
    assert ("j1", "kind") in {(d.difference.name, d.difference.field)
                              for d in result.not_compared}
    # A hinge with a range is another joint than a continuous one: a difference.
    limited = write(tmp_path / "c.xml", arm_mjcf())
    kinds = compare_models(a, limited, samples=SAMPLES)
    assert ("joint", "j1", "kind") in _named(kinds) and kinds.exit_code == EXIT_DIFFERENT


def test_an_edit_of_the_mjcf_is_named_against_the_urdf(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = write(tmp_path / "arm.xml", arm_mjcf(l2_mass="2.25"))
    assert set(_named(compare_models(a, b, samples=SAMPLES))) == {("body", "l2", "mass")}


# ------------------------------------------------------------- the outputs --
def test_json_has_the_quantities_the_differences_and_the_verdict(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", l2_mass="2.25")
    doc = json.loads(json.dumps(compare_models(a, b, samples=SAMPLES, seed=3).to_json(),
                                allow_nan=False))
    assert doc["exit_code"] == 1 and doc["status"] == "different"
    assert doc["states"] == SAMPLES and doc["seed"] == 3
    assert set(doc["quantities"]) == set(COMPARED)
    assert doc["quantities"]["mass_matrix"]["max_rel"] > 0
    assert doc["tolerances"]["mass_matrix"] == 1e-10
    (diff,) = doc["differences"]
    assert {k: diff[k] for k in ("element", "name", "field", "a", "b", "unit")} == {
        "element": "body", "name": "l2", "field": "mass", "a": 1.5, "b": 2.25, "unit": "kg"}
    assert diff["amount"] == pytest.approx(0.75)


def test_markdown_and_text_escape_the_names_of_the_files(tmp_path: Path) -> None:
    odd = "a|b\u2028*x*"  # a table separator, a line separator, emphasis marks
    a = write(tmp_path / "odd.urdf", arm_urdf(names={"j2": odd}))
    b = _arm(tmp_path, "b.urdf", j2_upper="1.9")
    result = compare_models(a, b, joint_map={odd: "j2"}, samples=SAMPLES)
    assert [(d.difference.name, d.difference.field) for d in result.differences] == [
        (odd, "upper")]
    for text in (result.text(), result.markdown()):
        assert "\u2028" not in text
    (row,) = [line for line in result.markdown().splitlines() if line.startswith("| joint")]
    assert row.count(" | ") == 7 and "a\\|b" in row and "\\*x\\*" in row


def test_the_text_ends_with_the_verdict_and_its_reason(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", j1_upper="1.2")
    lines = compare_models(a, b, samples=SAMPLES).text().splitlines()
    assert lines[-1].startswith("DIFFERENT: 1 model difference(s) significant")
    assert "'j1' upper" in lines[-1]
    assert sum(line.startswith(("ok ", "DIFFERS ")) for line in lines) == len(COMPARED)


# ------------------------------------------------------------ significance --
def test_consequence_above_rtol_is_the_cores_significance(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", j2_xyz="0.005 0.05 0.4", l2_mass="1.5001",
             j1_upper="1.5000001", j3_axis="0 0.001 1")
    robot = load_urdf(a)
    length, mass = model_scale(robot)
    result = compare_models(a, b, samples=SAMPLES)
    assert len(result.differences) == 4
    for rtol in (1e-2, 1e-4, 1e-6, 1e-8):
        for r in result.differences:
            d = r.difference
            assert (consequence(d, length, mass) > rtol) == significant(d, rtol, length, mass)


def test_rtol_decides_which_differences_are_significant(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", l2_mass="1.5000015")  # 1.5e-6 kg of a 4 kg arm
    assert compare_models(a, b, samples=SAMPLES).exit_code == EXIT_DIFFERENT
    loose = compare_models(a, b, samples=SAMPLES, rtol=1e-4)
    assert loose.exit_code == EXIT_EQUIVALENT
    assert [d.significant for d in loose.differences] == [False]


# ------------------------------------------------------ MuJoCo's own export --
@pytest.mark.engines
@pytest.mark.parametrize("robot", ["ur5", "panda"])
def test_mujocos_export_of_a_urdf_is_a_small_named_difference(
    tmp_path: Path, robot: str
) -> None:
    from mtr_dyn.io.registry import robot_record

    urdf = str(robot_record(robot).urdf_path)
    exported = mujoco_export(urdf, tmp_path)
    result = compare_models(urdf, exported, samples=SAMPLES)
    ra = load_urdf(urdf)
    length, mass = model_scale(ra)
    assert result.exit_code == EXIT_DIFFERENT
    assert result.differences, "6 significant digits cannot be exact"
    names = {j.name for j in ra.joints} | {b.name for b in ra.bodies}
    for r in result.differences:
        assert r.difference.element in ("joint", "body") and r.difference.name in names
        assert r.difference.amount is not None
        assert consequence(r.difference, length, mass) < EXPORT_ROUNDING
    assert max(r.max_rel for r in result.quantities) > 0.0
    loose = compare_models(urdf, exported, samples=SAMPLES, rtol=EXPORT_RTOL)
    assert loose.exit_code == EXIT_EQUIVALENT, loose.reason


@pytest.mark.engines
def test_ur5_export_names_its_inertias_and_limits(tmp_path: Path) -> None:
    from mtr_dyn.io.registry import robot_record

    urdf = str(robot_record("ur5").urdf_path)
    result = compare_models(urdf, mujoco_export(urdf, tmp_path), samples=SAMPLES)
    fields = {(d.difference.name, d.difference.field) for d in result.differences}
    # 2π written as 6.28319 and the inertias' 6 digits: expected from the file.
    assert ("shoulder_pan_joint", "upper") in fields
    upper = next(d.difference for d in result.differences
                 if (d.difference.name, d.difference.field) == ("shoulder_pan_joint", "upper"))
    assert upper.amount == pytest.approx(abs(6.28319 - 2 * np.pi), rel=1e-6)
    assert ("upper_arm_link", "inertia") in fields
    assert {d.difference.field for d in result.not_compared} == {"velocity"}


@pytest.mark.engines
def test_a_standard_robot_by_name_against_its_file(tmp_path: Path) -> None:
    from mtr_dyn.io.registry import robot_record

    result = compare_models("ur5", str(robot_record("ur5").urdf_path), samples=2)
    assert result.exit_code == EXIT_EQUIVALENT and result.differences == ()
    with pytest.raises(ModelError, match=r"neither a model file \(no such file\) nor a"):
        compare_models("no_such_robot_name", "ur5")


@pytest.mark.engines
@pytest.mark.slow
def test_an_engine_computes_the_same_quantities_on_both(tmp_path: Path) -> None:
    from mtr_dyn.engines.base import ENGINES

    a = _arm(tmp_path)
    b = _arm(tmp_path, "edited.urdf", l2_mass="2.25")
    engine = ENGINES[0].name
    result = compare_models(a, b, engine=engine, samples=2)
    assert result.engine == engine and result.engine_absent is None
    assert [r.name for r in result.engine_quantities] == list(COMPARED)
    assert all(r.implementation == engine for r in result.engine_quantities)
    ours = {r.name: r.max_rel for r in result.quantities}
    theirs = {r.name: r.max_rel for r in result.engine_quantities}
    # The engine sees the same mass change as ours: the same relative errors to round-off.
    assert theirs == pytest.approx(ours, rel=1e-6)


# ------------------------------------------------- edits on random trees --
#: The edits a random tree gets, each of one element: (element, field).
EDITS = ("origin", "axis", "upper", "armature", "mass", "com", "inertia")


def _perpendicular(u: np.ndarray) -> np.ndarray:
    other = np.eye(3)[int(np.argmin(np.abs(u)))]
    p = np.cross(u, other)
    return p / np.linalg.norm(p)


def _edited(robot: Robot, j: int, kind: str, size: float, u: np.ndarray
            ) -> tuple[Robot, tuple[str, str, str], float]:
    """``robot`` with one element of joint ``j`` (or of the body it moves) edited by
    ``size``; the element's (element, name, field) and the amount the edit implies."""
    joint = robot.joints[j]
    body = robot.bodies[joint.child]
    joints, bodies = list(robot.joints), list(robot.bodies)
    if kind == "origin":  # moved by `size` m along u, in the parent body frame
        P = np.array(joint.placement)
        P[:3, 3] += size * u
        joints[j] = dataclasses.replace(joint, placement=P)
        moved = ("joint", joint.name, "origin_translation")
        return robot.replace(joints=tuple(joints)), moved, size
    if kind == "axis":  # turned by `size` rad towards a perpendicular
        axis = np.asarray(joint.axis)
        turned = math.cos(size) * axis + math.sin(size) * _perpendicular(axis)
        joints[j] = dataclasses.replace(joint, axis=turned)
        return robot.replace(joints=tuple(joints)), ("joint", joint.name, "axis"), size
    if kind == "upper":
        joints[j] = dataclasses.replace(joint, upper=joint.upper + size)
        return robot.replace(joints=tuple(joints)), ("joint", joint.name, "upper"), size
    if kind == "armature":
        arm = np.zeros(robot.nv) if robot.armature is None else np.array(robot.armature)
        arm[robot.v_index(j)] += size
        return robot.replace(armature=arm), ("joint", joint.name, "armature"), size
    if kind == "mass":  # × (1 + size)
        bodies[joint.child] = dataclasses.replace(body, mass=body.mass * (1.0 + size))
        return robot.replace(bodies=tuple(bodies)), ("body", body.name, "mass"), body.mass * size
    if kind == "com":
        bodies[joint.child] = dataclasses.replace(body, com=np.asarray(body.com) + size * u)
        return robot.replace(bodies=tuple(bodies)), ("body", body.name, "com"), size
    # inertia × (1 + size): ‖ΔI‖₂ / ‖I‖₂ = size
    bodies[joint.child] = dataclasses.replace(body, inertia=np.asarray(body.inertia) * (1 + size))
    return robot.replace(bodies=tuple(bodies)), ("body", body.name, "inertia"), size


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    case=robots(max_bodies=5, floating_base=False),
    kind=st.sampled_from(EDITS),
    size=bounded(1e-3, 0.3),
    u=unit_vectors(),
    pick=st.integers(0, 10),
)
def test_an_edit_of_one_element_of_a_random_tree_is_named_with_its_amount(
    case: tuple[Robot, str], kind: str, size: float, u: np.ndarray, pick: int
) -> None:
    robot, _ = case
    j = pick % robot.n_joints
    if kind == "upper" and not math.isfinite(robot.joints[j].upper):
        kind = "armature"  # a continuous joint has no limit to edit
    edited, element, amount = _edited(robot, j, kind, size, u)
    result = compare_models(robot, edited, samples=2)
    named = _named(result)
    assert set(named) == {element}
    assert named[element] == pytest.approx(amount, rel=1e-6)
    assert result.exit_code == EXIT_DIFFERENT


# ------------------------------------------------ our own writers and MuJoCo's --
def test_a_urdf_against_our_own_to_urdf_of_it_is_exact(tmp_path: Path) -> None:
    a = _arm(tmp_path)
    b = write(tmp_path / "written.urdf", to_urdf(load_urdf(a)))
    result = compare_models(a, b, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT and result.differences == ()
    assert all(r.max_rel == 0.0 for r in result.quantities)


@pytest.mark.engines
@pytest.mark.parametrize("robot", ["ur5", "panda", "talos_arm"])
def test_a_standard_urdf_against_our_to_urdf_of_it_has_no_difference(
    tmp_path: Path, robot: str
) -> None:
    from mtr_dyn.io.registry import robot_record

    urdf = str(robot_record(robot).urdf_path)
    b = write(tmp_path / "written.urdf", to_urdf(load_urdf(urdf)))
    result = compare_models(urdf, b, samples=SAMPLES)
    assert result.exit_code == EXIT_EQUIVALENT and result.differences == ()


@pytest.mark.engines
def test_an_mjcf_against_mujocos_saved_copy_is_a_small_named_difference(tmp_path: Path) -> None:
    import mujoco

    from mtr_dyn.validation.sources import SHIPPED_MJCF

    path = str(SHIPPED_MJCF / "spherical_pendulums.xml")
    saved = str(tmp_path / "saved.xml")
    mujoco.mj_saveLastXML(saved, mujoco.MjModel.from_xml_path(path))
    result = compare_models(path, saved, samples=SAMPLES)
    assert result.exit_code == EXIT_DIFFERENT and result.differences
    robot = compare_models(path, path, samples=1)
    assert robot.differences == ()
    assert all(r.consequence < EXPORT_ROUNDING for r in result.differences)
    assert compare_models(path, saved, samples=SAMPLES, rtol=EXPORT_RTOL).exit_code == 0
