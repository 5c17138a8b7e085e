"""The iDynTree adapter against ours and Pinocchio, and each of its convention maps.

Each map has a test that passes applied right and fails applied the wrong way round
(a disagreement of at least ``REVERSED_MIN``). Versions measured: idyntree 15.1.0,
pin 4.1.0, example-robot-data 5.0.0.
"""

from __future__ import annotations

import dataclasses
import functools
import os

import numpy as np
import pytest
from helpers.adapter_calls import QUANTITIES
from helpers.adapter_calls import rel as _rel

from mtr_dyn.engines import EngineRefused
from mtr_dyn.engines import conventions as cv

pytestmark = pytest.mark.engines
if os.environ.get("CI", "").lower() != "true":  # CI installs the engines extra: no skip
    pytest.importorskip("idyntree.bindings", reason="needs idyntree (the engines extra)")

#: Two float64 engines on the same model agree to ~1e-15; 1e-10 leaves room for
#: conditioning (ABA, the Cholesky solve) while any modelling difference shows above it.
CROSS_RTOL = 1e-10
#: A convention applied the wrong way round must disagree by at least this (relative).
REVERSED_MIN = 1e-3

#: robot -> a link for the Jacobian; what it exercises.
ROBOTS = {
    "panda": "panda_leftfinger",  # fixed base, mimic finger joint independent, 9 dofs
    "solo12": "FL_LOWER_LEG",  # free flyer without armature: iDynTree's ABA
    "talos": "arm_left_7_link",  # free flyer with SRDF armature: the Cholesky solve
    "a1": "FL_calf",  # massless root 'base' is an iDynTree frame; joint order differs
    "ur5": "wrist_3_link",  # root link 'world' is a frame of base_link; fixed base
}


# A massless root welded to the body by a rotated, shifted fixed joint: iDynTree makes
# 'mount' an additional frame of 'body', and the base block goes through Ad(b_H_root).
MOUNTED = """<?xml version="1.0"?>
<robot name="mounted">
  <link name="mount"/>
  <joint name="weld" type="fixed">
    <parent link="mount"/><child link="body"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.3 -0.5 0.7"/>
  </joint>
  <link name="body">
    <inertial><origin xyz="0.02 0.01 -0.03" rpy="0.1 0.2 0.3"/><mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="0.0" iyy="0.04" iyz="0.002" izz="0.05"/>
    </inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="body"/><child link="arm"/>
    <origin xyz="0.2 0.0 0.1" rpy="0.0 0.4 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="10"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.0 0.0 -0.2"/><mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="arm"/><child link="tip"/>
    <origin xyz="0.0 0.0 -0.4"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-0.2" upper="0.2" effort="10" velocity="10"/>
  </joint>
  <link name="tip">
    <inertial><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
"""

# A zero-mass leaf with a nonzero rotational inertia on a fixed joint (bolt's feet).
FOOT_INERTIA = 'ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"'
FOOTED = """<?xml version="1.0"?>
<robot name="footed">
  <link name="base"><inertial><mass value="1.0"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <joint name="hip" type="revolute"><parent link="base"/><child link="leg"/>
    <axis xyz="1 0 0"/><limit lower="-2" upper="2" effort="10" velocity="10"/></joint>
  <link name="leg"><inertial><origin xyz="0 0 -0.2"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial></link>
  <joint name="ankle" type="fixed"><parent link="leg"/><child link="foot"/>
    <origin xyz="0 0 -0.4" rpy="0.2 0.1 0"/></joint>
  <link name="foot"><inertial><origin xyz="0 0 0.01"/><mass value="0.0"/>
    <inertia FOOT/></inertial></link>
</robot>
"""


def _record(name):
    from mtr_dyn.io.registry import robot_record

    return robot_record(name)


@functools.cache
def _engines(name: str):
    """(our Robot, Pinocchio, iDynTree), all in our joint order, armature from the SRDF."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio
    from mtr_dyn.validation import sources

    src = sources.standard_sources([name])[0]
    ours = sources.load_source_model(src)
    srdf = src.srdf_path if src.use_srdf_armature else None
    kw = {"floating_base": src.floating_base, "srdf_path": srdf, "joint_names": ours.joint_names}
    return ours, load_pinocchio(src.urdf_path, **kw), load_idyntree(src.urdf_path, **kw)


def _write(tmp_path, text: str, name: str = "robot.urdf") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _state(n_q: int, n_v: int, floating: bool, seed: int):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.2, 1.2, n_q)
    if floating:
        q[3:7] = rng.normal(size=4)
        q[3:7] /= np.linalg.norm(q[3:7])
    return q, rng.normal(size=n_v), rng.normal(size=n_v), rng.normal(size=n_v)




def _ours(robot, quantity, q, v, a, t, link):
    from mtr_dyn.validation.evaluate import evaluate_ours, jacobian_links

    out = evaluate_ours(robot, q[None], v[None], a[None], t[None])[quantity][0]
    if quantity == "jacobian":
        links = jacobian_links(robot)
        out = out.reshape(len(links), 6, -1)[links.index(link)]
    return out


# ------------------------------------------------------------------ agreement --
@pytest.mark.parametrize("quantity", sorted(QUANTITIES))
@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_idyntree_agrees_with_pinocchio_and_ours(name, quantity):
    ours, pin, idt = _engines(name)
    link = ROBOTS[name]
    f = QUANTITIES[quantity]
    for seed in range(3):
        q, v, a, t = _state(pin.nq, pin.nv, pin.floating_base, seed)
        got = f(idt, q, v, a, t, link)
        assert _rel(got, f(pin, q, v, a, t, link)) <= CROSS_RTOL, (name, quantity, seed)
        assert _rel(got, _ours(ours, quantity, q, v, a, t, link)) <= CROSS_RTOL


def test_panda_has_nine_independent_dofs_and_frame_jacobians():
    """The mimic finger is a dof; panda_hand_tcp (an iDynTree additional frame, welded in
    our model) has Pinocchio's Jacobian."""
    _, pin, idt = _engines("panda")
    assert idt.nv == 9 and "panda_finger_joint2" in idt.joint_names  # the mimic joint
    q, *_ = _state(pin.nq, pin.nv, False, 9)
    for frame in ("panda_hand_tcp", "panda_hand"):
        assert _rel(idt.jacobian(q, frame), pin.jacobian(q, frame)) <= CROSS_RTOL


def test_root_frame_through_the_adjoint(tmp_path):
    """'mount' (massless, welded) is an iDynTree frame of 'body': every quantity still
    agrees with Pinocchio; with the adjoint applied the wrong way round it does not."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    path = _write(tmp_path, MOUNTED)
    pin = load_pinocchio(path, floating_base=True)
    idt = load_idyntree(path, floating_base=True, joint_names=pin.joint_names)
    assert idt.base_link == "body"
    assert not np.allclose(idt.layout.Ad_root, np.eye(6))
    for seed in range(3):
        q, v, a, t = _state(pin.nq, pin.nv, True, seed)
        for quantity, f in QUANTITIES.items():
            got, ref = f(idt, q, v, a, t, "tip"), f(pin, q, v, a, t, "tip")
            assert _rel(got, ref) <= CROSS_RTOL, (quantity, seed)
    wrong = dataclasses.replace(
        idt, layout=dataclasses.replace(idt.layout, Ad_root=np.linalg.inv(idt.layout.Ad_root))
    )
    q, v, a, t = _state(pin.nq, pin.nv, True, 0)
    assert _rel(wrong.mass_matrix(q), pin.mass_matrix(q)) >= REVERSED_MIN
    assert _rel(wrong.jacobian(q, "tip"), pin.jacobian(q, "tip")) >= REVERSED_MIN


def test_twist_adjoint_moves_a_rigid_twist():
    """``Ad`` of ``a_H_b`` maps b's body twist to a's: checked against the velocity of
    a's origin computed from b's twist directly; the transpose is the wrong map."""
    R = cv.matrix_from_quat_xyzw(np.array([0.2, -0.4, 0.1, 0.9]))
    p = np.array([0.3, -0.1, 0.5])  # origin of b in a
    v_b, w_b = np.array([0.4, 0.1, -0.7]), np.array([1.0, -2.0, 0.5])
    w_a = R @ w_b
    v_a = R @ v_b + np.cross(w_a, -p)  # a's origin sits at -p from b's, in a's axes
    Ad = cv.twist_adjoint(R, p)
    np.testing.assert_allclose(Ad @ np.r_[v_b, w_b], np.r_[v_a, w_a], rtol=0, atol=1e-14)
    assert _rel(Ad.T @ np.r_[v_b, w_b], np.r_[v_a, w_a]) >= REVERSED_MIN


# ------------------------------------------------------------ the maps, both ways --
def test_body_fixed_representation_is_ours():
    """BODY_FIXED's base twist and acceleration are our v and a: no map. MIXED's are not:
    the same call then disagrees with Pinocchio (a rotated, moving base)."""
    import idyntree.bindings as idt_mod

    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    r = _record("solo12")
    _, pin, _ = _engines("solo12")
    idt = load_idyntree(r.urdf_path, floating_base=True, joint_names=pin.joint_names)
    q, v, a, _ = _state(pin.nq, pin.nv, True, 4)
    assert _rel(idt.bias_forces(q, v), pin.bias_forces(q, v)) <= CROSS_RTOL
    idt.kd.setFrameVelocityRepresentation(idt_mod.MIXED_REPRESENTATION)
    assert _rel(idt.mass_matrix(q), pin.mass_matrix(q)) >= REVERSED_MIN
    assert _rel(idt.bias_forces(q, v), pin.bias_forces(q, v)) >= REVERSED_MIN


def test_jacobian_rotated_to_world_axes():
    """Body-fixed rows in the frame's axes -> world-aligned: ``blkdiag(R, R) J``; ``Rᵀ``
    (the wrong way round) disagrees with Pinocchio's LOCAL_WORLD_ALIGNED Jacobian."""
    _, pin, idt = _engines("solo12")
    q, *_ = _state(pin.nq, pin.nv, True, 2)
    idt._set(q)
    f = idt.model.getFrameIndex("FL_FOOT")
    J = idt._buf["J"]
    idt.kd.getFrameFreeFloatingJacobian(f, J)
    R = idt.kd.getWorldTransform(f).getRotation().toNumPy()
    ref = pin.jacobian(q, "FL_FOOT")
    assert _rel(cv.ours_from_idyntree_jacobian(J.toNumPy(), R, idt.layout), ref) <= CROSS_RTOL
    wrong = cv.ours_from_idyntree_jacobian(J.toNumPy(), R.T, idt.layout)
    assert _rel(wrong, ref) >= REVERSED_MIN


def test_world_base_transform_from_our_quaternion(monkeypatch):
    """Our (x, y, z, w) quaternion becomes ``world_H_b``; with the conjugate quaternion
    (the rotation the wrong way round) gravity and Jacobians disagree."""
    from mtr_dyn.engines.idyntree import adapter as mod

    q_base = np.r_[0.1, 0.2, 0.3, cv.quat_xyzw_from_matrix(
        cv.matrix_from_quat_xyzw(np.array([0.0, 0.0, np.sin(0.25), np.cos(0.25)])))]
    H_root = np.eye(4)
    H_root[:3, 3] = [0.5, 0.0, 0.0]  # root 0.5 m along b's x
    H = cv.idyntree_world_base_transform(q_base, cv.inverse_transform(H_root))
    R = cv.matrix_from_quat_xyzw(q_base[3:])
    np.testing.assert_allclose(H[:3, :3], R, atol=1e-15)
    np.testing.assert_allclose(H[:3, 3], q_base[:3] - R @ [0.5, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(cv.idyntree_world_base_transform(None, np.eye(4)), np.eye(4))
    # Not inverting b_H_root (the wrong way round) puts b on the other side of the root.
    wrong = cv.idyntree_world_base_transform(q_base, H_root)
    assert _rel(wrong[:3, 3], H[:3, 3]) >= REVERSED_MIN

    _, pin, idt = _engines("solo12")
    q, *_ = _state(pin.nq, pin.nv, True, 3)
    good = cv.idyntree_world_base_transform

    def conjugate(qb, H_rb):
        qb = np.array(qb, dtype=float)
        qb[3:6] *= -1.0
        return good(qb, H_rb)

    monkeypatch.setattr(mod.cv, "idyntree_world_base_transform", conjugate)
    assert _rel(idt.gravity(q), pin.gravity(q)) >= REVERSED_MIN
    assert _rel(idt.jacobian(q, "FL_FOOT"), pin.jacobian(q, "FL_FOOT")) >= REVERSED_MIN


def test_joints_matched_by_name():
    """a1: iDynTree's DOF order is not ours; by position (identity) the maps disagree."""
    ours, pin, idt = _engines("a1")
    order = sorted(range(len(idt.joint_names)), key=lambda k: idt.layout.dof[k])
    assert [idt.joint_names[k] for k in order] != list(ours.joint_names)
    by_position = dataclasses.replace(
        idt, layout=dataclasses.replace(idt.layout, dof=tuple(range(idt.layout.ndofs)))
    )
    q, *_ = _state(pin.nq, pin.nv, True, 1)
    assert _rel(idt.mass_matrix(q), pin.mass_matrix(q)) <= CROSS_RTOL
    assert _rel(by_position.mass_matrix(q), pin.mass_matrix(q)) >= REVERSED_MIN


def test_gravity_vector_and_sign():
    """A tilted gravity vector reaches every quantity (ABA adds it as the base's
    acceleration ``R_wbᵀ g``); the opposite sign disagrees with ours."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    ours, pin, _ = _engines("solo12")
    g = np.array([1.5, -2.0, -9.0])
    tilted = ours.replace(gravity=g)
    r = _record("solo12")
    kw = {"floating_base": True, "joint_names": ours.joint_names}
    idt = load_idyntree(r.urdf_path, gravity=g, **kw)
    flipped = load_idyntree(r.urdf_path, gravity=-g, **kw)
    for quantity in ("gravity", "bias_forces", "inverse_dynamics", "forward_dynamics",
                     "potential_energy"):
        f = QUANTITIES[quantity]
        q, v, a, t = _state(pin.nq, pin.nv, True, 5)
        ref = _ours(tilted, quantity, q, v, a, t, None)
        assert _rel(f(idt, q, v, a, t, None), ref) <= CROSS_RTOL, quantity
        assert _rel(f(flipped, q, v, a, t, None), ref) >= REVERSED_MIN, quantity


# --------------------------------------------------- fixed base, armature, paths --
def test_fixed_base_is_the_joint_block_at_rest():
    """Fixed base = the free-floating quantities at the identity pose with zero base twist
    and acceleration, rows/columns 6:; and they equal Pinocchio's fixed-base values."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    r = _record("solo12")
    free = load_idyntree(r.urdf_path, floating_base=True)
    names = free.joint_names
    fixed = load_idyntree(r.urdf_path, floating_base=False, joint_names=names)
    pin = load_pinocchio(r.urdf_path, floating_base=False, joint_names=names)
    qj, vj, aj, _ = _state(fixed.nq, fixed.nv, False, 6)
    q_free = np.r_[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, qj]
    v_free, a_free = np.r_[np.zeros(6), vj], np.r_[np.zeros(6), aj]
    pairs = {
        "mass_matrix": (fixed.mass_matrix(qj), free.mass_matrix(q_free)[6:, 6:]),
        "bias_forces": (fixed.bias_forces(qj, vj), free.bias_forces(q_free, v_free)[6:]),
        "gravity": (fixed.gravity(qj), free.gravity(q_free)[6:]),
        "inverse_dynamics": (
            fixed.inverse_dynamics(qj, vj, aj), free.inverse_dynamics(q_free, v_free, a_free)[6:]
        ),
    }
    for quantity, (got, block) in pairs.items():
        assert _rel(got, block) <= CROSS_RTOL, quantity
        ref = QUANTITIES[quantity](pin, qj, vj, aj, None, None)
        assert _rel(got, ref) <= CROSS_RTOL, quantity


def test_armature_added_by_the_adapter():
    """talos_arm: SRDF armature on M's diagonal and ``arm · a`` in τ (iDynTree has none)."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    r = _record("talos_arm")
    _, _, idt = _engines("talos_arm")
    bare = load_idyntree(r.urdf_path, floating_base=False, joint_names=idt.joint_names)
    assert np.any(idt.armature > 0) and not np.any(bare.armature)
    q, v, a, _ = _state(idt.nq, idt.nv, False, 7)
    np.testing.assert_allclose(
        idt.mass_matrix(q) - bare.mass_matrix(q), np.diag(idt.armature), rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        idt.inverse_dynamics(q, v, a) - bare.inverse_dynamics(q, v, a), idt.armature * a,
        rtol=0, atol=1e-12,
    )


def test_aba_and_the_solve_agree():
    """solo12 (no armature): iDynTree's ABA equals the Cholesky solve with its own M, b."""
    _, pin, idt = _engines("solo12")
    for seed in range(3):
        q, v, _, t = _state(pin.nq, pin.nv, True, seed)
        solve = np.linalg.solve(idt.mass_matrix(q), t - idt.bias_forces(q, v))
        assert _rel(idt.forward_dynamics(q, v, t), solve) <= CROSS_RTOL


# ----------------------------------------------------- parsing and refusals --
def test_zero_mass_link_with_inertia_is_dropped(tmp_path):
    """iDynTree's parser makes a zero-mass link on a fixed joint an additional frame and
    drops its rotational inertia (bolt's FL_FOOT/FR_FOOT, 5.7e-7..8.4e-7 kg m²): M then
    equals Pinocchio's of the file without that inertia, not of the file itself."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    full = _write(tmp_path, FOOTED.replace("FOOT/", FOOT_INERTIA + "/"), "full.urdf")
    dropped = _write(tmp_path, FOOTED.replace("FOOT/", 'ixx="0" ixy="0" ixz="0" iyy="0" '
                                              'iyz="0" izz="0"/'), "dropped.urdf")
    idt = load_idyntree(full, floating_base=False)
    q = np.array([0.7])
    foot = next(b for b in idt.body_inertias() if b.link_name == "foot")
    assert foot.mass == 0.0 and not np.any(foot.inertia_com_body)
    as_parsed = load_pinocchio(dropped, floating_base=False).mass_matrix(q)
    assert _rel(idt.mass_matrix(q), as_parsed) <= CROSS_RTOL
    assert _rel(idt.mass_matrix(q), load_pinocchio(full, floating_base=False).mass_matrix(q)) \
        >= REVERSED_MIN
    _, _, bolt = _engines_bolt()
    feet = {b.link_name: b for b in bolt.body_inertias()}
    assert feet["FL_FOOT"].mass == 0.0 and not np.any(feet["FL_FOOT"].inertia_com_body)


@functools.cache
def _engines_bolt():
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    r = _record("bolt")
    return None, None, load_idyntree(r.urdf_path, floating_base=True)


def test_body_inertias_one_per_urdf_link():
    """panda: every URDF link once, in the link frame, as parsed; panda_hand_tcp (a
    massless leaf) is an iDynTree frame with nothing on it."""
    from mtr_dyn.engines.mujoco.adapter import urdf_inertials

    r = _record("panda")
    _, _, idt = _engines("panda")
    bodies = {b.link_name: b for b in idt.body_inertias()}
    raw = urdf_inertials(r.urdf_path)
    assert len(bodies) == len(idt.body_inertias()) == 13
    assert bodies["panda_hand_tcp"].mass == 0.0
    link = raw["panda_link3"]
    b = bodies["panda_link3"]
    assert b.joint_name == "panda_joint3"
    assert b.mass == pytest.approx(link.mass, rel=1e-15)
    np.testing.assert_allclose(b.com_body, link.com_link, rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.inertia_com_body, link.inertia_com_link, rtol=0, atol=1e-15)


def test_unknown_link_raises_key_error():
    _, _, idt = _engines("panda")
    q = np.zeros(idt.nq)
    with pytest.raises(KeyError, match="no_such_link"):
        idt.jacobian(q, "no_such_link")


def test_refusal_carries_idyntree_message_and_prints_nothing(tmp_path, capfd):
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    path = _write(tmp_path, "<robot name='broken'><link name='a'>")
    with pytest.raises(EngineRefused) as info:
        load_idyntree(path, floating_base=False)
    assert info.value.engine == "idyntree" and info.value.path == path
    assert "Error in parsing model from URDF" in info.value.engine_message
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_missing_meshes_do_not_matter(tmp_path, capfd):
    """Visual and collision meshes that do not exist (a path, an unresolved package://)
    change nothing and make iDynTree say nothing."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    geometry = (
        '<visual><geometry><mesh filename="/no/such/dir/arm.stl"/></geometry></visual>'
        '<collision><geometry><mesh filename="package://no_such_pkg/arm.dae"/></geometry>'
        "</collision>"
    )
    plain = _write(tmp_path, MOUNTED, "plain.urdf")
    meshed = _write(tmp_path, MOUNTED.replace('<link name="arm">', '<link name="arm">'
                                              + geometry), "meshed.urdf")
    a = load_idyntree(plain, floating_base=True)
    b = load_idyntree(meshed, floating_base=True, joint_names=a.joint_names)
    assert b.engine_messages == ()
    q, *_ = _state(a.nq, a.nv, True, 8)
    np.testing.assert_array_equal(a.mass_matrix(q), b.mass_matrix(q))
    assert capfd.readouterr() == ("", "")


def test_engine_messages_captured_not_printed(capfd):
    """allegro_left_hand: iDynTree's reporter complains about a material on stderr; the
    adapter keeps it in ``engine_messages`` and the model still loads."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree

    r = _record("allegro_left_hand")
    robot = load_idyntree(r.urdf_path, floating_base=False)
    assert any("Material for link" in m for m in robot.engine_messages)
    assert capfd.readouterr() == ("", "")
    assert robot.versions()["idyntree"] == "15.1.0"


def test_potential_energy_leaves_out_links_welded_to_a_fixed_base(tmp_path):
    """A heavy plate welded to the fixed root is a constant of P: left out, as Pinocchio
    (and we) do; iDynTree's total mass and com would include it."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio

    plated = FOOTED.replace("FOOT/", FOOT_INERTIA + "/").replace(
        '<joint name="hip"',
        '<joint name="bolted" type="fixed"><parent link="base"/><child link="plate"/>'
        '<origin xyz="0.3 0.1 0.5"/></joint><link name="plate"><inertial><mass value="5"/>'
        '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>'
        '<joint name="hip"',
    ).replace('<parent link="base"/><child link="leg"/>', '<parent link="plate"/>'
              '<child link="leg"/>')
    path = _write(tmp_path, plated)
    idt, pin = load_idyntree(path, floating_base=False), load_pinocchio(path, floating_base=False)
    for angle in (0.3, -1.1):
        q = np.array([angle])
        assert _rel(idt.potential_energy(q), pin.potential_energy(q)) <= CROSS_RTOL
    total = -idt.model.getTotalMass() * float(
        idt.gravity_vector @ idt.kd.getCenterOfMassPosition().toNumPy())
    assert _rel(total, pin.potential_energy(q)) >= REVERSED_MIN
