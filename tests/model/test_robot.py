"""``mtr_dyn.model.robot``: the immutable model. Sizes and indices of q and v (ball
joints and the floating base included), supports walked up the tree, names, lookups,
and the layout and values refused when the model is built."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.small_tree import tree

from mtr_dyn.errors import ModelError, UnknownNameError
from mtr_dyn.model.robot import Body, Joint, Robot, transform


def _body(name: str, mass: float = 1.0) -> Body:
    return Body(name, mass, np.zeros(3), np.eye(3) * 0.01, (name,))


def _joint(name: str, kind: str, parent: int, child: int, **kw: object) -> Joint:
    return Joint(name, kind, parent, child, np.eye(4), np.array([0.0, 0.0, 1.0]), **kw)


def branchy(floating: bool = False) -> Robot:
    """base -> 1 (revolute) -> 2 (ball) -> 3 (prismatic); base -> 4 (ball)."""
    bodies = tuple(_body(f"b{i}", 1.0 + i) for i in range(5))
    joints = (
        _joint("r1", "revolute", 0, 1, lower=-1.0, upper=1.0),
        _joint("s2", "ball", 1, 2),
        _joint("p3", "prismatic", 2, 3),
        _joint("s4", "ball", 0, 4),
    )
    return Robot("branchy", bodies, joints, floating_base=floating)


@pytest.mark.parametrize("floating", [False, True])
def test_sizes_and_indices_count_four_q_and_three_v_per_ball(floating: bool) -> None:
    r = branchy(floating)
    base_q, base_v = (7, 6) if floating else (0, 0)
    assert (r.base_nq, r.base_nv) == (base_q, base_v)
    assert r.nq == base_q + 1 + 4 + 1 + 4
    assert r.nv == base_v + 1 + 3 + 1 + 3
    assert [r.q_index(j) for j in range(4)] == [base_q + k for k in (0, 1, 5, 6)]
    assert [r.v_index(j) for j in range(4)] == [base_v + k for k in (0, 1, 4, 5)]
    assert r.has_ball and r.n_joints == 4
    assert r.dof_joint() == (0, 1, 1, 1, 2, 3, 3, 3)
    assert len(r.dof_names) == r.nv
    assert r.dof_names[base_v + 1 : base_v + 4] == ("s2_wx", "s2_wy", "s2_wz")
    if floating:
        assert r.dof_names[:6] == ("root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz")


def test_supports_are_the_joints_from_the_root() -> None:
    r = branchy()
    assert [r.support(b) for b in range(5)] == [(), (0,), (0, 1), (0, 1, 2), (3,)]
    assert r.support(-1) == (3,)  # python indexing of the last body
    assert r.support_dofs(3) == (0, 1, 2, 3, 4)
    assert r.support_dofs(4) == (5, 6, 7)
    with pytest.raises(IndexError):
        r.support(5)
    with pytest.raises(IndexError):
        r.q_index(4)
    with pytest.raises(IndexError):
        r.v_index(True)  # a bool is not a joint number


def test_names_lookups_and_mass() -> None:
    r = branchy()
    assert r.joint_names == ("r1", "s2", "p3", "s4")
    assert r.link_names == ("b0", "b1", "b2", "b3", "b4")
    assert r.joint_index("p3") == 2
    assert r.frame("b3").body == 3
    assert r.mass == pytest.approx(sum(1.0 + i for i in range(5)))
    with pytest.raises(UnknownNameError):
        r.frame("b9")
    with pytest.raises(KeyError):
        r.joint_index("nope")


def test_a_parsed_urdf_has_its_merged_link_as_a_frame() -> None:
    r = tree(False)
    assert "d" in r.link_names and "d" not in [b.name for b in r.bodies]
    assert r.frame("d").body == r.frame("a").body


def test_the_model_is_immutable_and_replace_copies() -> None:
    r = branchy()
    with pytest.raises(ValueError):
        r.bodies[1].com[0] = 1.0  # read-only array
    with pytest.raises(AttributeError):
        r.name = "x"  # type: ignore[misc]
    g = r.replace(gravity=np.array([0.0, -9.81, 0.0]))
    np.testing.assert_array_equal(g.gravity, [0.0, -9.81, 0.0])
    np.testing.assert_array_equal(r.gravity, [0.0, 0.0, -9.81])
    assert g.joints is r.joints


def test_armature_defaults_to_zero_per_dof() -> None:
    r = branchy(True)
    np.testing.assert_array_equal(r.armature, np.zeros(r.nv))
    with pytest.raises(ModelError, match="armature"):
        branchy().replace(armature=np.zeros(3))


def test_a_bad_layout_or_bad_values_are_refused() -> None:
    bodies = (_body("a"), _body("b"), _body("c"))
    with pytest.raises(ModelError, match="need 2 joints"):
        Robot("r", bodies, (_joint("j", "revolute", 0, 1),))
    with pytest.raises(ModelError, match="topological"):
        Robot("r", bodies, (_joint("j1", "revolute", 0, 2), _joint("j2", "revolute", 0, 1)))
    with pytest.raises(ModelError, match="not finite"):
        Robot("r", bodies[:2], (_joint("j", "revolute", 0, 1),), gravity=np.array([0, np.inf, 0]))
    with pytest.raises(ModelError, match="kind"):
        _joint("j", "fixed", 0, 1)
    with pytest.raises(ModelError, match="ball joints take no limits"):
        _joint("j", "ball", 0, 1, lower=-1.0)
    with pytest.raises(ModelError, match="shape"):
        Body("b", 1.0, np.zeros(2), np.eye(3))
    with pytest.raises(ModelError, match="not numeric"):
        Body("b", 1.0, "abc", np.eye(3))  # type: ignore[arg-type]


def test_a_ball_joint_has_no_axis_and_joint_sizes() -> None:
    ball = _joint("s", "ball", 0, 1)
    np.testing.assert_array_equal(ball.axis, [0.0, 0.0, 0.0])
    assert (ball.nq, ball.nv, ball.is_ball, ball.is_revolute) == (4, 3, True, True)
    slide = _joint("p", "prismatic", 0, 1)
    assert (slide.nq, slide.nv, slide.is_revolute) == (1, 1, False)


def test_transform_is_the_homogeneous_matrix() -> None:
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    T = transform(R, np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(T @ np.array([1.0, 0.0, 0.0, 1.0]), [1.0, 3.0, 3.0, 1.0])
    np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])
