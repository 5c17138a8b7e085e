"""The kernels' packed model and the index tree (mtr_dyn.compiled.packing).

* every array of ``packed(robot)`` is a view of one of the two buffers (floats of
  ``fb``, ints of ``ib``), and the header states the sizes;
* the supports (padded ``sup``/``nsup``, the tree's ``support``, each column's ancestor
  columns) agree with the tree walked by hand from the joints' parents;
* the composites' subtree masses are sums of body masses, and their weights and reduced
  masses are those of two parts joined (``M_b / (M_p + M_b)``, ``M_p M_b / (M_p + M_b)``);
* a robot with a ball joint is refused by the packing.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers.kernel_cases import CASES, case, random_tree

from mtr_dyn.compiled.packing import HEADER, composites, packed, padded_supports, tree
from mtr_dyn.model.robot import Body, Joint, Robot


def _root_path(robot: Robot, b: int) -> list[int]:
    """Bodies from the root's child down to b (the root excluded), by the joints' parents."""
    parent = {j.child: j.parent for j in robot.joints}
    path = []
    while b != 0:
        path.append(b)
        b = parent[b]
    return path[::-1]


def _support(robot: Robot, b: int) -> list[int]:
    """v indices moving body b: the base block, then the joint of every body on its path."""
    return list(range(robot.base_nv)) + [robot.base_nv + c - 1 for c in _root_path(robot, b)]


def _subtree(robot: Robot, b: int) -> list[int]:
    """Body b and every body whose root path passes through it (the root: all)."""
    return [c for c in range(len(robot.bodies)) if b in (0, c) or b in _root_path(robot, c)]


@pytest.mark.parametrize("name", CASES)
def test_every_array_is_a_view_of_the_two_buffers(name: str) -> None:
    robot = case(name)
    pk = packed(robot)
    for f in dataclasses.fields(pk):
        x = getattr(pk, f.name)
        if f.name in ("fb", "ib") or not isinstance(x, np.ndarray):
            continue
        buf = pk.fb if x.dtype == np.float64 else pk.ib
        assert x.dtype in (np.float64, np.int64), f.name
        assert np.shares_memory(x, buf), f.name
        assert x.base is not None, f.name
    assert pk.fb.flags.c_contiguous and pk.fb.shape[1] == 3
    nb, nv = len(robot.bodies), robot.nv
    head = [int(robot.floating_base), robot.n_joints, nb, nv, robot.nq, pk.sup.shape[1]]
    assert pk.ib[:6].tolist() == head
    assert pk.ib.size == HEADER + sum(
        getattr(pk, n).size for n in ("jpar", "jrev", "nsup", "col_rev", "col_body", "sup",
                                      "parent", "carrier", "before", "ncs", "colsup")
    ) + int(pk.ib[21])  # fmt: skip
    assert pk.gravity.flags.writeable


@pytest.mark.parametrize("name", CASES)
def test_values_are_the_model_s(name: str) -> None:
    robot = case(name)
    pk = packed(robot)
    assert pk.mass.tolist() == [b.mass for b in robot.bodies]
    assert np.array_equal(pk.com, np.stack([b.com for b in robot.bodies]))
    assert np.array_equal(pk.inertia, np.stack([b.inertia for b in robot.bodies]))
    assert np.array_equal(pk.armature, robot.armature)
    assert np.array_equal(pk.gravity, robot.gravity)
    assert pk.jpar.tolist() == [j.parent for j in robot.joints]
    for j, joint in enumerate(robot.joints):
        assert np.array_equal(pk.jp[j], joint.placement[:3, 3])
        assert np.array_equal(pk.jC[j, 0], joint.placement[:3, :3])


@pytest.mark.parametrize("name", CASES)
def test_supports_agree_with_the_tree_by_hand(name: str) -> None:
    robot = case(name)
    pk, tr = packed(robot), tree(robot)
    sup, nsup = padded_supports(robot)
    nb, nv, off = len(robot.bodies), robot.nv, robot.base_nv
    for b in range(nb):
        s = _support(robot, b)
        assert nsup[b] == len(s) == pk.nsup[b]
        assert sup[b, : len(s)].tolist() == s == pk.sup[b, : len(s)].tolist()
        assert np.all(sup[b, len(s) :] == 0)
        assert np.nonzero(tr.support[b])[0].tolist() == s
    assert tr.parent.tolist() == [-1] + [j.parent for j in robot.joints]
    for k in range(nv):
        carrier = 0 if k < off else k - off + 1
        assert tr.carrier[k] == pk.carrier[k] == carrier
        assert tr.before[k] == (-1 if k < off else robot.joints[k - off].parent)
        anc = list(range(k + 1)) if k < off else _support(robot, carrier)
        assert pk.colsup[k, : pk.ncs[k]].tolist() == anc  # ancestors, ending with k
        for i in range(nv):
            assert tr.moves_axis[i, k] == (i in _support(robot, carrier))


@pytest.mark.parametrize("name", CASES)
def test_composite_masses_are_subtree_sums(name: str) -> None:
    robot = case(name)
    cp, pk = composites(robot), packed(robot)
    masses = [b.mass for b in robot.bodies]
    for b in range(len(robot.bodies)):
        assert cp.mass[b] == pytest.approx(sum(masses[c] for c in _subtree(robot, b)), rel=1e-14)
    assert np.array_equal(pk.mc, cp.mass)
    assert np.array_equal(pk.wgt, cp.weight) and np.array_equal(pk.mu, cp.reduced)
    # Joining b into its parent p: p holds its own mass and its later children's subtrees.
    for b in range(len(robot.bodies) - 1, 0, -1):
        p = robot.joints[b - 1].parent
        held = masses[p] + sum(
            cp.mass[c] for c in range(b + 1, len(robot.bodies)) if robot.joints[c - 1].parent == p
        )
        total = held + cp.mass[b]
        assert cp.weight[b] == pytest.approx(cp.mass[b] / total, rel=1e-14)
        assert cp.reduced[b] == pytest.approx(held * cp.mass[b] / total, rel=1e-14)
    assert cp.weight[0] == cp.reduced[0] == 0.0


def test_ball_joint_is_refused() -> None:
    tree_ = random_tree(5, parents=(0, 1))
    joints = list(tree_.joints)
    j = joints[1]
    joints[1] = Joint(j.name, "ball", j.parent, j.child, j.placement, np.zeros(3))
    robot = Robot("ball", tuple(Body(b.name, b.mass, b.com, b.inertia) for b in tree_.bodies),
                  tuple(joints))  # fmt: skip
    with pytest.raises(ValueError, match="ball"):
        packed(robot)
    assert tree(robot).support.shape == (3, robot.nv)  # the tree part takes any joint
