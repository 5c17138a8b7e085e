"""The check's engine loaders for MJCF and SDF sources (mtr_dyn/validation/loading/mjcf_sdf.py).

A small MJCF (the two-joint cart of tests/helpers/small_mjcf.py): MuJoCo, Pinocchio and
Drake load it in our joint order and give the hand-worked mass matrix, iDynTree is
absent in words; a file with two subtrees of the world is one Pinocchio does not hold
whole (absent, with a structure finding); settotalmass becomes body-named model
findings. An SDF source: only Drake loads it (the pendulum's M = m L² + Iyy).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers import small_mjcf
from helpers.tolerances import CLOSED_FORM_RTOL, rel_err

from mtr_dyn.validation import sources
from mtr_dyn.validation.loading import engines as le
from mtr_dyn.validation.loading import mjcf_sdf
from mtr_dyn.validation.results import RobotResult

pytestmark = pytest.mark.engines

#: Each engine reads the file's short decimals and sums a few products: a few eps.
ENGINE_RTOL = CLOSED_FORM_RTOL

SDF = f"""<?xml version="1.0"?>
<sdf version="1.7"><model name="pend">
  <link name="link">
    <inertial><pose>0 0 -{small_mjcf.L} 0 0 0</pose><mass>{small_mjcf.M}</mass>
      <inertia><ixx>{small_mjcf.DIAG[0]}</ixx><iyy>{small_mjcf.DIAG[1]}</iyy>
        <izz>{small_mjcf.DIAG[2]}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
    </inertial>
  </link>
  <joint name="swing" type="revolute"><parent>world</parent><child>link</child>
    <axis><xyz>0 1 0</xyz></axis></joint>
</model></sdf>
"""

TWO_TREES = """<mujoco><worldbody>
  <body name="a"><joint name="ja" axis="0 1 0"/><inertial pos="0 0 -0.3" mass="1"
    diaginertia="0.01 0.01 0.01"/></body>
  <body name="b" pos="1 0 0"><joint name="jb" axis="0 1 0"/><inertial pos="0 0 -0.3"
    mass="1" diaginertia="0.01 0.01 0.01"/></body>
</worldbody></mujoco>"""


def _request(src, with_model=True):
    robot = sources.load_source_model(src) if with_model else None
    res = RobotResult(src.name, src.source, 0, 0, "agree", None)
    return le.LoadRequest(src, robot, res)


def _mjcf(tmp_path, text=small_mjcf.CART, name="cart"):
    return sources.mjcf_source(small_mjcf.write(tmp_path, text, name))


@pytest.mark.parametrize("engine", ["mujoco", "pinocchio", "drake"])
def test_mjcf_readers_load_in_our_order(tmp_path, engine):
    req = _request(_mjcf(tmp_path))
    assert tuple(req.robot.joint_names) == ("x", "th")
    e = le.load_reference(engine, req)
    assert e is not None, req.res.engines_absent
    assert tuple(e.joint_names) == ("x", "th") and e.nv == req.robot.nv
    for theta in (0.0, 1.1):
        q = np.array([0.2, theta])
        assert rel_err(e.mass_matrix(q), small_mjcf.cart_mass_matrix(theta)) < ENGINE_RTOL
    assert req.errors == [] and req.res.engines_absent == {}


def test_loaders_leave_their_models_for_the_differences(tmp_path):
    req = _request(_mjcf(tmp_path))
    le.load_reference("pinocchio", req)
    le.load_reference("drake", req)
    assert tuple(req.extras["pinocchio_mjcf"].joint_names) == ("x", "th")
    assert req.extras["drake_mjcf"].nv == 2


def test_idyntree_reads_no_mjcf(tmp_path):
    req = _request(_mjcf(tmp_path))
    assert le.load_reference("idyntree", req) is None
    assert "not MJCF" in req.res.engines_absent["idyntree"]
    assert req.errors == []


def test_pinocchio_without_the_second_subtree_is_absent_with_a_finding(tmp_path):
    req = _request(_mjcf(tmp_path, TWO_TREES, "two_trees"))
    assert tuple(req.robot.joint_names) == ("ja", "jb")
    assert le.load_reference("mujoco", req) is not None
    assert le.load_reference("pinocchio", req) is None
    assert "missing ['jb']" in req.res.engines_absent["pinocchio"]
    (f,) = [f for f in req.res.findings if f.kind == "engine_structure_differs"]
    assert "jb" in f.detail and f.body is None
    assert req.extras["structure"] == ["jb"]


def test_settotalmass_is_a_finding_per_body(tmp_path):
    text = small_mjcf.CART.replace('<compiler angle="radian"/>',
                                   '<compiler angle="radian" settotalmass="3"/>')
    req = _request(_mjcf(tmp_path, text, "heavy"))
    mj = le.load_reference("mujoco", req)
    le.load_reference("pinocchio", req)
    le.load_reference("drake", req)
    mjcf_sdf.mjcf_model_differences(req.res, mj, req)
    found = [f for f in req.res.findings if f.kind == "engine_model_differs"]
    by = {(f.detail.split(":")[0], f.body) for f in found}
    assert ("MuJoCo and Pinocchio", "cart") in by
    assert any(who == "MuJoCo and Drake" and body == "cart" for who, body in by)
    # One body: MuJoCo's mass is the total, 3 kg; Pinocchio keeps the file's 1.5 kg.
    mass = [f.detail for f in found if f.detail.startswith("MuJoCo and Pinocchio: mass")]
    assert mass == ["MuJoCo and Pinocchio: mass of cart: MuJoCo 3., Pinocchio 1.5"]


def test_an_sdf_source_gets_drake_only(tmp_path):
    path = tmp_path / "pend.sdf"
    path.write_text(SDF)
    src = sources.RobotSource("pend", str(path), source=sources.SDF)
    req = _request(src, with_model=False)
    loaded = {name: le.load_reference(name, req) for name in ("pinocchio", "mujoco",
                                                               "drake", "idyntree")}
    assert {n for n, e in loaded.items() if e is not None} == {"drake"}
    absent = req.res.engines_absent
    assert set(absent) == {"pinocchio", "mujoco", "idyntree"}
    assert "SDFormat" in absent["pinocchio"] and "not SDF" in absent["mujoco"]
    assert "SDFormat" in absent["idyntree"]
    d = loaded["drake"]
    assert tuple(d.joint_names) == ("swing",)
    expected = small_mjcf.M * small_mjcf.L**2 + small_mjcf.IYY  # no armature in the SDF
    assert rel_err(d.mass_matrix(np.array([0.6])), [[expected]]) < ENGINE_RTOL
    assert mjcf_sdf.MTR_DYN_NO_SDF == "mtr_dyn reads URDF and MJCF, not SDF"


def test_a_pinocchio_refusal_of_an_mjcf_file_is_compared_without_it(tmp_path):
    # A top-level <include> of a whole <mujoco>: MuJoCo reads it, Pinocchio's parser does
    # not (tests/engines/pinocchio/test_mjcf.py): no error row, the others compare.
    _mjcf(tmp_path)
    req = _request(_mjcf(tmp_path, '<mujoco model="top"><include file="cart.xml"/></mujoco>',
                         "top"))
    assert le.load_reference("mujoco", req) is not None
    assert le.load_reference("pinocchio", req) is None
    assert req.errors == []
    absent = req.res.engines_absent["pinocchio"]
    assert absent == "pinocchio refused: MJCF parser: no body found in parsed tree."
    (f,) = [f for f in req.res.findings if f.kind == "engine_refused"]
    assert f.detail.startswith("pinocchio: ") and ".cpp" not in f.detail


def test_a_pinocchio_refusal_of_a_urdf_stays_an_error(tmp_path):
    # urdfdom is the URDF reader of record: a URDF it refuses is a broken file.
    assert "pinocchio" in le.REFUSAL_IS_ERROR_BY_KIND[sources.URDF]
    assert "pinocchio" not in le.REFUSAL_IS_ERROR_BY_KIND[sources.MJCF]
    assert "mujoco" in le.REFUSAL_IS_ERROR_BY_KIND[sources.MJCF]



#: Drake 1.51.1 ignores <general> actuators, with a warning; pin 4.1.0 prints "Warning -
#: Only texture with files are supported" for a cube texture given face by face (which
#: MuJoCo reads). Both measured.
FACES = " ".join(f'file{f}="face.png"' for f in ("right", "left", "up", "down", "front", "back"))
WARNED = small_mjcf.PENDULUM.replace(
    "<worldbody>", f'<asset><texture name="sky" type="cube" {FACES}/></asset><worldbody>'
).replace("</worldbody>",
          '</worldbody><actuator><general name="g" joint="swing" gainprm="1"/></actuator>')


def test_parser_warnings_are_engine_log_findings_naming_the_engine(tmp_path):
    from helpers.drake_mjcf import write_png

    from mtr_dyn.engines.messages import captured_engine_messages

    write_png(tmp_path / "face.png")
    src = _mjcf(tmp_path, WARNED, "warned")
    with captured_engine_messages() as msgs:
        req = _request(src)
        req.messages = msgs
        for engine in ("mujoco", "pinocchio", "drake"):
            assert le.load_reference(engine, req) is not None, req.res.engines_absent
    said = [f.detail for f in req.res.findings if f.kind == "engine_log"]
    assert ("Pinocchio said while loading once: Warning - Only texture with files are "
            "supported") in said
    assert any(d.startswith("Drake said while loading once: warning: The tag 'general' "
                            "found as a child of 'actuator' is currently unsupported")
               and "(warned.xml, first at line" in d for d in said), said
    assert msgs.output == []  # each said by its engine, not by "an engine"


def test_drake_compares_an_mjcf_with_stl_meshes_where_inertia_is_explicit(tmp_path):
    """Today's main: Drake refused ("only supports mesh files in .obj format"), absent."""
    from helpers import drake_mjcf

    text = drake_mjcf.STL_ARM.replace(  # our reader needs no mesh inertia then
        '<geom name="base_mesh" mesh="tet"/>', '<geom type="box" size="0.1 0.1 0.1"/>')
    req = _request(sources.mjcf_source(drake_mjcf.write_stl_arm(tmp_path, text)))
    mj, d = le.load_reference("mujoco", req), le.load_reference("drake", req)
    assert d is not None and "drake" not in req.res.engines_absent, req.res.engines_absent
    for theta in (0.0, 0.9):
        q = np.array([theta])
        assert rel_err(d.mass_matrix(q), mj.mass_matrix(q)) < ENGINE_RTOL


#: j1 driven by a motor (gear 10), j2 by none; both with armature (Drake's parser keeps
#: j1's only, as rotor inertia · gear²: tests/engines/drake/test_adapter.py).
ARMATURE = """<mujoco model="arm2"><worldbody><body name="a">
  <joint name="j1" axis="0 1 0" armature="0.5"/>
  <inertial pos="0.3 0 0" mass="1" diaginertia="0.1 0.2 0.3"/>
  <body name="b" pos="0.4 0 0"><joint name="j2" axis="0 1 0" armature="0.25"/>
    <inertial pos="0.1 0 0" mass="1" diaginertia="0.01 0.02 0.03"/></body>
</body></worldbody><actuator><motor joint="j1" gear="10"/></actuator></mujoco>"""


@pytest.mark.parametrize("fix", [True, False])
def test_drake_is_given_the_files_armature(tmp_path, fix):
    req = _request(_mjcf(tmp_path, ARMATURE, "arm2"))
    req.fix_inertias = fix
    mj, d = le.load_reference("mujoco", req), le.load_reference("drake", req)
    q = np.array([0.3, -0.7])
    given = [f for f in req.res.findings if f.kind == "drake_armature_given"]
    if fix:  # both joints' armature, once each (the motor's actuator replaced)
        assert rel_err(d.mass_matrix(q), mj.mass_matrix(q)) < ENGINE_RTOL
        assert len(given) == 1 and "2 joint(s)" in given[0].detail
    else:  # Drake's own reading: j2's 0.25 lost
        np.testing.assert_allclose(mj.mass_matrix(q) - d.mass_matrix(q),
                                   [[0, 0], [0, 0.25]], atol=1e-12)
        assert given == []


def test_drake_votes_on_a_ball_model_without_the_armature_it_cannot_hold():
    """The shipped spherical pendulums: Drake's BallRpyJoint is ours (b, g, J, the
    potential and the gravity and inverse-dynamics derivatives compared); the balls'
    armature it cannot hold, so M, τ, q̈, ∂q̈ and the kinetic energy are not compared
    with Drake, with the reason. Today's main: Drake absent (BallRpyJoint refused)."""
    from mtr_dyn.engines import QuantityUnavailable

    req = _request(sources.mjcf_source(sources.SHIPPED_MJCF / "spherical_pendulums.xml"))
    mj, d = le.load_reference("mujoco", req), le.load_reference("drake", req)
    assert "drake" not in req.res.engines_absent and d.layout.ball == (True, True, False)
    assert d.missing_armature == {"shoulder": 0.01, "elbow": 0.005}
    rng = np.random.default_rng(2)
    quats = rng.normal(size=(2, 4))
    q = np.r_[quats[0] / np.linalg.norm(quats[0]), quats[1] / np.linalg.norm(quats[1]), 0.4]
    v = rng.normal(size=7)
    assert rel_err(d.bias_forces(q, v), mj.bias_forces(q, v)) < ENGINE_RTOL
    with pytest.raises(QuantityUnavailable, match="'shoulder' 0.01 kg m²"):
        d.mass_matrix(q)
    (f,) = [f for f in req.res.findings if f.kind == "drake_armature_missing"]
    assert "['elbow', 'shoulder']" in f.detail


def test_the_check_of_the_ball_model_has_drakes_vote():
    from mtr_dyn.validation.check import check_robot

    res = check_robot(sources.mjcf_source(sources.SHIPPED_MJCF / "spherical_pendulums.xml"),
                      samples=2)
    assert res.status == "agree" and "drake" in res.engines_loaded, res.engines_absent
    compared = {c.quantity for c in res.comparisons if c.pair == "mtr_dyn~drake"}
    assert compared == {"bias_forces", "gravity", "coriolis", "jacobian", "potential_energy",
                        "gravity_derivatives", "inverse_dynamics_derivatives"}
    assert "lacks the armature of ball joint(s) 'shoulder'" in (
        res.quantities_unavailable["drake"]["mass_matrix"])


ARMED = """<mujoco model="armed"><worldbody>
  <body name="a"><joint name="driven" axis="0 1 0" armature="0.02"/>
    <geom type="sphere" size="0.1" mass="1"/>
    <body name="b" pos="0 0 -1"><joint name="free_swing" axis="0 1 0" armature="0.03"/>
      <geom type="sphere" size="0.1" mass="1"/></body>
  </body>
</worldbody>
<actuator><general name="drive" joint="driven"/></actuator></mujoco>"""


def test_the_armature_drakes_parser_lost_is_named_though_the_check_gave_it_back(tmp_path):
    """The check gives Drake MuJoCo's armature, so the engines compare one model; what
    Drake's own parser lost is still a finding per joint (a <general> actuator it
    ignored; no actuator at all), and each is a catalogued defect with its reproducer."""
    pytest.importorskip("pydrake")
    from helpers.crashing_engines import write_mjcf

    from mtr_dyn.validation.check import check_robot
    from mtr_dyn.validation.defects.catalogue import catalogue

    res = check_robot(write_mjcf(tmp_path, "armed", ARMED), 2, 0,
                      engines=("mujoco", "drake"))
    lost = {f.body: f.detail for f in res.findings
            if f.kind == "engine_model_differs" and mjcf_sdf.OWN_READING in f.detail}
    assert set(lost) == {"a", "b"}
    assert "MuJoCo 0.02, Drake 0." in lost["a"] and "<general name='drive'>" in lost["a"]
    assert "MuJoCo 0.03, Drake 0." in lost["b"] and "no actuator drives" in lost["b"]
    assert res.status == "agree"  # the compared model holds MuJoCo's armature
    found = {d["kind"]: d for d in catalogue([res.to_json()])}
    assert {"actuator_ignored", "unactuated_armature_dropped"} <= set(found)
    assert found["actuator_ignored"]["reproducer"] == "armature"
