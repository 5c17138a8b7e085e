"""Where MuJoCo and Pinocchio read one MJCF file differently, named at the right body
(mtr_dyn/engines/pinocchio/mjcf_differences.py).

Hand-edited files: ``<compiler settotalmass>`` (MuJoCo rescales every body; Pinocchio
keeps the geoms' masses), a geom mass from a ``<default>`` class (Pinocchio ignores it
and takes the sphere's volume at water density), ``<flag gravity="disable">``. The
expected masses and inertias are worked out here from the file (sphere: m = ρ 4/3 π r³,
I = 2/5 m r²); after :func:`pinocchio_with_mujoco_physics` the two engines agree.
Measured with pin 4.1.0, mujoco 4.0.1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import small_mjcf
from helpers.tolerances import rel_err

pytestmark = pytest.mark.engines

#: Two float64 engines on the same model agree to ~1e-15; 1e-10 leaves room while any
#: modelling difference shows far above it.
CROSS_RTOL = 1e-10
#: Masses and inertias parsed from short decimals and scaled once: a few eps.
VALUE_RTOL = 1e-12

R = 0.1  # sphere radius of every geom below
RHO = 1000.0  # MuJoCo's and Pinocchio's default density (kg/m³)
SPHERE_MASS = RHO * 4.0 / 3.0 * math.pi * R**3

CHAIN = """<mujoco>{compiler}{default}{option}<worldbody>
  <body name="a"><joint name="j1" axis="0 1 0"/>
    <geom type="sphere" size="{r}" {mass_a} pos="0 0 -0.5"/>
    <body name="b" pos="0 0 -1" {childclass}><joint name="j2" axis="0 1 0"/>
      <geom type="sphere" size="{r}" {mass_b} pos="0 0 -0.5"/></body>
  </body>
</worldbody></mujoco>"""


def _text(**kw):
    base = {"compiler": "", "default": "", "option": "", "childclass": "",
            "mass_a": 'mass="1"', "mass_b": 'mass="2"', "r": R}
    return CHAIN.format(**{**base, **kw})


def _engines(tmp_path, text, name):
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf
    from mtr_dyn.engines.pinocchio.mjcf import load_pinocchio_mjcf

    path = small_mjcf.write(tmp_path, text, name)
    m = load_mujoco_mjcf(path)
    return m, load_pinocchio_mjcf(path, joint_names=m.joint_names)


def _differences(m, p):
    from mtr_dyn.engines.pinocchio.mjcf_differences import model_differences

    return {(d.kind, d.where): d for d in model_differences(m, p)}


def _sphere_inertia(mass):
    return 0.4 * mass * R**2 * np.eye(3)


@pytest.mark.parametrize(("text", "name"), [(small_mjcf.PENDULUM, "pendulum"),
                                             (small_mjcf.CART, "cart"),
                                             (_text(), "chain")])
def test_no_difference_where_both_read_the_same(tmp_path, text, name):
    m, p = _engines(tmp_path, text, name)
    assert _differences(m, p) == {}
    q = np.linspace(0.3, 0.9, m.nq)
    assert rel_err(p.mass_matrix(q), m.mass_matrix(q)) < CROSS_RTOL


def test_settotalmass_is_named_at_every_body(tmp_path):
    """MuJoCo scales the file's 1 + 2 kg to <compiler settotalmass="6">: ×2 each."""
    m, p = _engines(tmp_path, _text(compiler='<compiler settotalmass="6"/>'), "total")
    diffs = _differences(m, p)
    assert set(diffs) == {("mass", "a"), ("inertia", "a"), ("mass", "b"), ("inertia", "b")}
    for body, file_mass in (("a", 1.0), ("b", 2.0)):
        mass = diffs["mass", body]
        assert mass.pinocchio == pytest.approx(file_mass, rel=VALUE_RTOL)
        assert mass.mujoco == pytest.approx(2 * file_mass, rel=VALUE_RTOL)
        inertia = diffs["inertia", body]
        assert rel_err(inertia.pinocchio, _sphere_inertia(file_mass)) < VALUE_RTOL
        assert rel_err(inertia.mujoco, _sphere_inertia(2 * file_mass)) < VALUE_RTOL
    assert "mass of a: MuJoCo 2" in diffs["mass", "a"].describe()
    assert "Pinocchio 1" in diffs["mass", "a"].describe()


def test_a_default_class_mass_is_named_at_its_body_only(tmp_path):
    """Body b's geom takes mass 5 from its childclass; Pinocchio ignores the default and
    gives the sphere its volume's mass. Body a, with its own mass, agrees."""
    text = _text(default='<default><default class="heavy"><geom mass="5"/></default></default>',
                 childclass='childclass="heavy"', mass_b="")
    m, p = _engines(tmp_path, text, "default")
    diffs = _differences(m, p)
    assert set(diffs) == {("mass", "b"), ("inertia", "b")}
    assert diffs["mass", "b"].mujoco == pytest.approx(5.0, rel=VALUE_RTOL)
    assert diffs["mass", "b"].pinocchio == pytest.approx(SPHERE_MASS, rel=VALUE_RTOL)
    assert rel_err(diffs["inertia", "b"].pinocchio, _sphere_inertia(SPHERE_MASS)) < VALUE_RTOL
    # The difference is the whole disagreement: with MuJoCo's physics they agree.
    from mtr_dyn.engines.pinocchio.mjcf_differences import pinocchio_with_mujoco_physics

    fixed = pinocchio_with_mujoco_physics(m, p)
    assert _differences(m, fixed) == {}
    q = np.array([0.4, -1.2])
    assert rel_err(p.mass_matrix(q), m.mass_matrix(q)) > 1e-3
    assert rel_err(fixed.mass_matrix(q), m.mass_matrix(q)) < CROSS_RTOL
    assert rel_err(fixed.gravity(q), m.gravity(q)) < CROSS_RTOL


def test_disabled_gravity_is_named_at_the_option(tmp_path):
    from mtr_dyn.engines.pinocchio.mjcf_differences import (
        mujoco_gravity,
        pinocchio_with_mujoco_physics,
    )

    m, p = _engines(tmp_path, _text(option='<option><flag gravity="disable"/></option>'),
                    "nogravity")
    np.testing.assert_array_equal(mujoco_gravity(m), np.zeros(3))
    diffs = _differences(m, p)
    assert set(diffs) == {("gravity", "<option>")}
    np.testing.assert_allclose(diffs["gravity", "<option>"].pinocchio, [0, 0, -9.81])
    fixed = pinocchio_with_mujoco_physics(m, p)
    q = np.array([0.4, -1.2])
    np.testing.assert_array_equal(fixed.gravity(q), np.zeros(2))
    assert np.linalg.norm(p.gravity(q)) > 1.0  # Pinocchio's own reading pulls down


def test_mujoco_gravity_of_the_option(tmp_path):
    from mtr_dyn.engines.pinocchio.mjcf_differences import mujoco_gravity

    m, _ = _engines(tmp_path, _text(option='<option gravity="1 0 -3"/>'), "tilted")
    np.testing.assert_array_equal(mujoco_gravity(m), [1.0, 0.0, -3.0])


def test_describe_one_line_with_both_values():
    from mtr_dyn.engines.pinocchio.mjcf_differences import ModelDifference

    d = ModelDifference("armature", "j1", np.array([0.1]), np.array([0.0]))
    assert d.describe() == "armature of j1: MuJoCo [0.1], Pinocchio [0.]"
    s = ModelDifference("missing body", "x", "present", "absent")
    assert s.describe() == "missing body of x: MuJoCo present, Pinocchio absent"


ROOT_POSE = """<mujoco model="rootpose"><worldbody>
  <body name="stand" pos="{t}" quat="{quat}">
    <geom type="box" size="0.1 0.1 0.1" mass="2"/>
    <body name="arm" pos="0.1 0 0.2"><joint name="shoulder" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1"/>
      <body name="fore" pos="0.4 0 0"><joint name="elbow" axis="1 0 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03" mass="0.5"/></body>
    </body>
  </body>
</worldbody></mujoco>"""


def test_a_dropped_root_pose_is_a_joint_placement_difference(tmp_path):
    """Pinocchio 4.1.0 drops the pos/quat of a jointless root body: each joint below
    is placed as if that body were at the world origin. Worked out here: the root is at
    t = (0.3, -0.2, 0.5), turned 45° about z; the shoulder is 0.1 m along x and 0.2 m
    up in it, about its y; MuJoCo's axis line is the rotated one, Pinocchio's the one of
    the file's numbers alone. Without the root pose, nothing differs."""
    c = math.cos(math.pi / 8)
    s = math.sin(math.pi / 8)
    m, p = _engines(tmp_path, ROOT_POSE.format(t="0.3 -0.2 0.5", quat=f"{c} 0 0 {s}"), "rp")
    diffs = _differences(m, p)
    assert set(diffs) == {("joint placement", "arm"), ("joint placement", "fore")}
    d = diffs[("joint placement", "arm")]
    h = math.sqrt(0.5)
    anchor = np.array([0.3 + 0.1 * h, -0.2 + 0.1 * h, 0.7])  # R_z(45°) (0.1, 0, 0) + t
    np.testing.assert_allclose(m.data.xanchor[0], anchor, atol=1e-12)
    np.testing.assert_allclose(m.data.xaxis[0], [-h, h, 0.0], atol=1e-12)
    assert "axis through [ 0.1 -0.   0.2] m, axis [0. 1. 0.]" in d.describe()
    assert "dropped the pos/quat of the jointless root body 'stand'" in d.why
    m0, p0 = _engines(tmp_path, ROOT_POSE.format(t="0 0 0", quat="1 0 0 0"), "rp0")
    assert _differences(m0, p0) == {}
