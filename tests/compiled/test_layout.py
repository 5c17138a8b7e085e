"""The one layout per robot (mtr_dyn.compiled.layout): its cache, its parts and the
kinematic constants.

* one layout per robot: the same object on a second call, a new robot (even from the
  same text) gets its own, a collected robot's entry is dropped (gc + weakref), and a
  finalizer never drops a newer layout at a reused id;
* a part is built once and every thread sees the same object (threads racing on the
  first access); :meth:`Layout.part` refuses a name it already has;
* the kinematics part: ``C0 + sin q C1 + (1 − cos q) C2 + q C3`` is the joint's
  transform ``P M(q)``, M the rotation about the axis (mtr_dyn.model.rotations) or the
  shift along it.
"""

from __future__ import annotations

import gc
import threading
import time
import weakref

import numpy as np
import pytest
from helpers.kernel_cases import random_tree
from helpers.tolerances import EPS, rel_err

from mtr_dyn.compiled import layout as lay_mod
from mtr_dyn.compiled.layout import LAYOUTS, Layout, layout
from mtr_dyn.model.rotations import matrix_from_axis_angle

#: One joint transform: a few products of O(1) numbers (placements ≤ 0.5 m), 16 eps.
STEP_RTOL = 16 * EPS


def test_one_layout_per_robot() -> None:
    robot = random_tree(1)
    first = layout(robot)
    assert layout(robot) is first
    assert LAYOUTS[id(robot)] is first and first.robot is robot
    other = random_tree(1)  # equal numbers, another object
    assert layout(other) is not first
    assert layout(other).robot is other


def test_collected_robot_drops_its_entry() -> None:
    robot = random_tree(2)
    key = id(robot)
    lay = layout(robot)
    _ = lay.kinematics  # a part built, held by the layout only
    ref = weakref.ref(robot)
    del robot
    gc.collect()
    assert ref() is None
    assert key not in LAYOUTS
    with pytest.raises(AssertionError, match="outlived"):
        _ = lay.robot


def test_finalizer_keeps_a_newer_layout_at_the_same_id() -> None:
    robot = random_tree(3)
    key = id(robot)
    current = layout(robot)
    stale = Layout(robot)
    lay_mod._drop(key, stale)  # an old layout's finalizer running late
    assert LAYOUTS[key] is current
    lay_mod._drop(key, current)
    assert key not in LAYOUTS
    assert layout(robot) is not current  # rebuilt on the next use


def test_part_is_built_once_across_threads() -> None:
    name = "_test_counted_part"
    calls: list[int] = []

    def build(lay: Layout) -> object:
        calls.append(1)
        time.sleep(0.05)  # hold the lock long enough for the other threads to queue
        return object()

    Layout.part(name, build)
    try:
        robot = random_tree(4)
        lay = layout(robot)
        barrier = threading.Barrier(6)
        seen: list[object] = []

        def worker() -> None:
            barrier.wait()
            seen.append(getattr(layout(robot), name))

        threads = [threading.Thread(target=worker) for _ in range(6)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert len(calls) == 1
        assert len(seen) == 6 and all(x is seen[0] for x in seen)
        assert getattr(lay, name) is seen[0]
    finally:
        delattr(Layout, name)


def test_part_refuses_a_duplicate_name() -> None:
    with pytest.raises(ValueError, match="'kinematics'"):
        Layout.part("kinematics", lambda lay: None)
    name = "_test_once"
    Layout.part(name, lambda lay: 1)
    try:
        with pytest.raises(ValueError, match=name):
            Layout.part(name, lambda lay: 2)
    finally:
        delattr(Layout, name)


@pytest.mark.parametrize("seed", range(3))
def test_kinematic_constants_give_the_joint_transform(seed: int) -> None:
    robot = random_tree(seed, prismatic=0.5)
    C = layout(robot).kinematics.C
    rng = np.random.default_rng(seed)
    for j, joint in enumerate(robot.joints):
        q = float(rng.uniform(-np.pi, np.pi))
        A = C[0, j] + np.sin(q) * C[1, j] + (1.0 - np.cos(q)) * C[2, j] + q * C[3, j]
        M = np.eye(4)
        if joint.is_revolute:
            M[:3, :3] = matrix_from_axis_angle(joint.axis, q)
        else:
            M[:3, 3] = q * joint.axis
        assert rel_err(A, joint.placement @ M, 1.0 + abs(q)) <= STEP_RTOL, joint.kind
    k = layout(robot).kinematics
    assert k.parents == tuple(j.parent for j in robot.joints)
    assert k.prismatic.tolist() == [0.0 if j.is_revolute else 1.0 for j in robot.joints]
