"""DH tables, URDF writing round trips and the textbook arms' closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.strategies import random_dh_chain, record_error, robots, states
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.errors import ModelError
from mtr_dyn.io.dh import DHRow, from_dh, rpy_from_matrix, to_urdf
from mtr_dyn.io.textbook import (
    anthropomorphic_3r,
    cartesian_pp,
    planar_elbow,
    puma560,
    spherical_wrist,
    stanford_arm,
    textbook_arms,
)
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.kinematics.forward import com_positions, link_pose
from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.kinematics.singularity import elbow_determinant
from mtr_dyn.model.rotations import matrix_from_rpy

# Two exact routes to the same number differ by round-off of O(1) quantities only;
# URDF text is written with repr() so it adds no loss.
EXACT_ATOL = 1e-12


def _reordered_q(src, dst, q):
    """q of ``src`` in the joint order of ``dst`` (the URDF reader walks depth-first)."""
    out = np.empty(dst.nq)
    out[: dst.base_nq] = q[: src.base_nq]
    for j, name in enumerate(dst.joint_names):
        out[dst.base_nq + j] = q[src.base_nq + src.joint_index(name)]
    return out


def _check_round_trip(robot, q, tag):
    back = robot_from_urdf_text(to_urdf(robot), robot.floating_base, file="round_trip.urdf")
    assert set(back.link_names) >= set(robot.link_names)
    q2 = _reordered_q(robot, back, q)
    err = max(float(np.max(np.abs(link_pose(robot, q, n) - link_pose(back, q2, n))))
              for n in robot.link_names)
    by_name = {b.name: b for b in back.bodies}
    for body in robot.bodies:
        other = by_name[body.name]
        err = max(err, abs(body.mass - other.mass), float(np.max(np.abs(body.com - other.com))),
                  float(np.max(np.abs(body.inertia - other.inertia))))
    record_error(f"to_urdf_round_trip_{tag}", err)
    assert err < EXACT_ATOL * 100


@given(st.data())
def test_to_urdf_round_trip_random_tree(data):
    robot, _ = data.draw(robots())
    _check_round_trip(robot, data.draw(states(robot)).q, "random_urdf")


@given(rows=random_dh_chain(), data=st.data())
def test_to_urdf_round_trip_random_dh(rows, data):
    robot = from_dh(rows)
    _check_round_trip(robot, data.draw(states(robot)).q, "random_dh")


@pytest.mark.parametrize("name", sorted(textbook_arms()))
def test_to_urdf_round_trip_textbook(name):
    robot = textbook_arms()[name]
    q = np.array([0.5 * (j.lower + j.upper) + 0.1 for j in robot.joints])
    _check_round_trip(robot, q, "textbook")


def test_to_urdf_loads_in_pinocchio():
    pin = pytest.importorskip("pinocchio")
    robot = puma560()
    model = pin.buildModelFromXML(to_urdf(robot))
    data = model.createData()
    q = np.array([0.1, -0.4, 0.3, 0.7, -0.2, 0.5])
    pin.framesForwardKinematics(model, data, q)
    for i in range(7):
        M = data.oMf[model.getFrameId(f"link{i}")]
        np.testing.assert_allclose(M.homogeneous, link_pose(robot, q, f"link{i}"),
                                   rtol=0, atol=EXACT_ATOL)


@given(st.tuples(*(st.floats(-math.pi, math.pi) for _ in range(3))),
       st.sampled_from([None, 1.0, -1.0]), st.floats(-30, -2))
def test_rpy_from_matrix_inverts_matrix_from_rpy(rpy, lock, log_eps):
    rpy = np.array(rpy)
    if lock is not None:  # at or next to gimbal lock
        rpy[1] = lock * (math.pi / 2 - 10.0**log_eps)
    R = matrix_from_rpy(rpy)
    err = float(np.max(np.abs(matrix_from_rpy(rpy_from_matrix(R)) - R)))
    record_error("rpy_from_matrix_round_trip", err)
    assert err < EXACT_ATOL


def test_from_dh_errors():
    with pytest.raises(ModelError, match="at least one row"):
        from_dh([])
    with pytest.raises(ModelError, match="DH row 1.*kind="):
        from_dh([DHRow(kind="spherical")])  # type: ignore[arg-type]
    with pytest.raises(ModelError, match="negative"):
        from_dh([DHRow(mass=-1.0)])
    with pytest.raises(ModelError, match="non-finite"):
        from_dh([DHRow(a=math.nan)])


def test_from_dh_link_data_in_frame_i():
    """com and inertia given in DH frame i end up there in the world."""
    I_i = np.diag([0.1, 0.2, 0.25])
    rows = [DHRow(d=0.3, a=0.4, alpha=0.7, theta=0.2, mass=2.0, com=(0.1, -0.2, 0.05),
                  inertia=I_i)]
    robot = from_dh(rows)
    q = np.array([0.9])
    T1 = link_pose(robot, q, "link1")
    np.testing.assert_allclose(com_positions(robot, q)[1], T1[:3, :3] @ [0.1, -0.2, 0.05]
                               + T1[:3, 3], rtol=0, atol=EXACT_ATOL)
    from mtr_dyn.kinematics.forward import forward_kinematics
    Rb = forward_kinematics(robot, q).R[0, 1]
    np.testing.assert_allclose(Rb @ robot.bodies[1].inertia @ Rb.T,
                               T1[:3, :3] @ I_i @ T1[:3, :3].T, rtol=0, atol=EXACT_ATOL)


# --- closed forms of the lecture --------------------------------------------------

@given(st.floats(-math.pi, math.pi), st.floats(-math.pi, math.pi))
def test_planar_elbow_com_jacobians(q1, q2):
    l1, l2, lc1, lc2 = 1.3, 0.9, 0.4, 0.35
    robot = planar_elbow(l1, l2, lc1, lc2, 2.0, 1.5)
    q = np.array([q1, q2])
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    J1 = geometric_jacobian(robot, q, "body1", robot.bodies[1].com)
    J2 = geometric_jacobian(robot, q, "body2", robot.bodies[2].com)
    # ERRATA 5: -l_c1 sin q1 (the notes drop the 1).
    Jvc1 = np.array([[-lc1 * s1, 0], [lc1 * c1, 0], [0, 0]])
    Jvc2 = np.array([[-l1 * s1 - lc2 * s12, -lc2 * s12], [l1 * c1 + lc2 * c12, lc2 * c12], [0, 0]])
    np.testing.assert_allclose(J1[:3], Jvc1, rtol=0, atol=EXACT_ATOL)
    np.testing.assert_allclose(J2[:3], Jvc2, rtol=0, atol=EXACT_ATOL)
    np.testing.assert_allclose(J1[3:], [[0, 0], [0, 0], [1, 0]], rtol=0, atol=EXACT_ATOL)
    # ERRATA 6: gravity along -y: P = m1 g lc1 s1 + m2 g (l1 s1 + lc2 s12).
    com = com_positions(robot, q)
    P = -sum(b.mass * robot.gravity @ c for b, c in zip(robot.bodies, com, strict=True))
    np.testing.assert_allclose(P, 9.81 * (2.0 * lc1 * s1 + 1.5 * (l1 * s1 + lc2 * s12)),
                               rtol=0, atol=EXACT_ATOL * 10)


@given(st.floats(0, 1), st.floats(-0.5, 0.5))
def test_cartesian_pp(q1, q2):
    robot = cartesian_pp(2.0, 3.0)
    q = np.array([q1, q2])
    J = geometric_jacobian(robot, q, "link2")
    np.testing.assert_allclose(J, [[0, 0], [0, 1], [1, 0], [0, 0], [0, 0], [0, 0]],
                               rtol=0, atol=0)
    J1 = geometric_jacobian(robot, q, "link1")
    np.testing.assert_allclose(J1[:3], [[0, 0], [0, 0], [1, 0]], rtol=0, atol=0)
    com = com_positions(robot, q)
    P = -sum(b.mass * robot.gravity @ c for b, c in zip(robot.bodies, com, strict=True))
    np.testing.assert_allclose(P, 9.81 * 5.0 * q1, rtol=0, atol=EXACT_ATOL)


@given(st.floats(0.1, 2.0), st.floats(0.1, 2.0), st.floats(0, 1),
       st.tuples(*(st.floats(-math.pi, math.pi) for _ in range(3))))
def test_anthropomorphic_J11_and_elbow_determinant(a2, a3, d1, q):
    q = np.array(q)
    robot = anthropomorphic_3r(a2, a3, d1)
    J11 = geometric_jacobian(robot, q, "link3")[:3]
    s1, c1 = math.sin(q[0]), math.cos(q[0])
    s2, c2 = math.sin(q[1]), math.cos(q[1])
    s23, c23 = math.sin(q[1] + q[2]), math.cos(q[1] + q[2])
    lecture = np.array([  # REMINDER 3, as printed
        [-a2 * s1 * c2 - a3 * s1 * c23, -a2 * s2 * c1 - a3 * s23 * c1, -a3 * c1 * s23],
        [a2 * c1 * c2 + a3 * c1 * c23, -a2 * s1 * s2 - a3 * s1 * s23, -a3 * s1 * s23],
        [0, a2 * c2 + a3 * c23, a3 * c23],
    ])
    np.testing.assert_allclose(J11, lecture, rtol=0, atol=EXACT_ATOL)
    det = np.linalg.det(J11)
    err = abs(det - elbow_determinant(a2, a3, q))
    record_error("elbow_determinant_vs_det_J11", err)
    assert err < EXACT_ATOL * 10
    # The notes' product without the sign has the same magnitude (and zero set).
    assert abs(abs(det) - abs(a2 * a3 * math.sin(q[2]) * (a2 * c2 + a3 * c23))) < 1e-11


@given(st.tuples(*(st.floats(-math.pi, math.pi) for _ in range(3))),
       st.sampled_from([None, 0.0, math.pi, -math.pi]))
def test_spherical_wrist_singular_iff_theta5_0_or_pi(q, q5):
    q = np.array(q)
    if q5 is not None:
        q[1] = q5
    Jw = geometric_jacobian(spherical_wrist(), q, "link3")[3:]
    s = np.linalg.svd(Jw, compute_uv=False)
    # Columns z3, z4, z5 (unit) with z4 ⟂ z3, z5 and z3·z5 = cos θ5:
    # singular values 1, √(1 + |cos θ5|), √(1 − |cos θ5|).
    expected = math.sqrt(max(0.0, 1.0 - abs(math.cos(q[1]))))
    assert abs(s[-1] - expected) < 1e-7
    if q5 is not None:
        assert s[-1] < 1e-7


def test_puma560_tables():
    robot = puma560()
    assert math.isclose(robot.mass, 23.45, rel_tol=1e-12)
    # Zero-angle pose as in the Robotics Toolbox: tool at (0.4521, -0.15005, 0.4318).
    T = link_pose(robot, np.zeros(6), "link6")
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 0.4318], rtol=0, atol=EXACT_ATOL)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), rtol=0, atol=EXACT_ATOL)
    arm = puma560(motor_inertia=True).armature
    np.testing.assert_allclose(arm[0], 200e-6 * 62.6111**2, rtol=1e-12)
    assert stanford_arm().nv == 6


# D, C q̇ + g of a model and of its to_urdf read back: the same numbers in the same
# order of operations up to the merge of fixed links (the reader combines the frames'
# massless links, adding zeros), so round-off of the O(1) entries only; relative to
# the largest entry, as the check's comparisons.
ROUND_TRIP_RTOL = 1e-12


def _dof_permutation(src, dst) -> np.ndarray:
    """Index into ``src``'s velocity coordinates for each of ``dst``'s (by dof name)."""
    index = {n: i for i, n in enumerate(src.dof_names)}
    return np.array([index[n] for n in dst.dof_names])


@pytest.mark.parametrize("name", ["talos_legs", "solo12", "panda"])
def test_to_urdf_round_trip_keeps_the_dynamics_of_real_robots(name):
    """The reduced URDF the as-loaded check hands the engines (talos_legs: free flyer,
    subtrees dropped, SRDF armature) and two other real robots: our to_urdf read back
    by our reader gives the same D and C q̇ + g at random states."""
    pytest.importorskip("example_robot_data")
    from mtr_dyn.dynamics.euler_lagrange import bias_forces, mass_matrix
    from mtr_dyn.io.registry import as_loaded_model, load
    from mtr_dyn.model.configuration import random_configuration

    if name == "talos_legs":  # the very text the check writes for the engines
        from mtr_dyn.validation.loading.engines import reduced_urdf_text
        from mtr_dyn.validation.sources import as_loaded_sources

        robot = as_loaded_model(name)
        text = reduced_urdf_text(as_loaded_sources([name])[0])
    else:
        robot = load(name)
        text = to_urdf(robot)
    arm = {j.name: float(robot.armature[robot.base_nv + i]) for i, j in enumerate(robot.joints)}
    back = robot_from_urdf_text(text, robot.floating_base, armature=arm,
                                file=f"{name}_round_trip.urdf")
    assert set(back.joint_names) == set(robot.joint_names)
    assert back.floating_base == robot.floating_base
    perm = _dof_permutation(robot, back)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(5):
        q = random_configuration(robot, rng)
        v = rng.standard_normal(robot.nv)
        q2 = _reordered_q(robot, back, q)
        D, D2 = mass_matrix(robot, q), mass_matrix(back, q2)
        b, b2 = bias_forces(robot, q, v), bias_forces(back, q2, v[perm])
        worst = max(worst,
                    float(np.max(np.abs(D[np.ix_(perm, perm)] - D2)) / np.max(np.abs(D))),
                    float(np.max(np.abs(b[perm] - b2)) / np.max(np.abs(b))))
    record_error(f"to_urdf_round_trip_dynamics_{name}", worst)
    assert worst < ROUND_TRIP_RTOL
