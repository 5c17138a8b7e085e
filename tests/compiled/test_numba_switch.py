"""The dispatch rule (mtr_dyn.compiled.numba_switch): ``MTR_DYN_NO_NUMBA`` read at each
call, an explicit ``numba=`` argument, numba's presence, and ball joints.

* ``1``, ``true``, ``yes`` switch the kernels off; anything else (``0``, ``TRUE``,
  ``Yes``, ``" 1"``, empty, unset) does not: the comparison is exact;
* the value is read at each call (monkeypatch.setenv / delenv are seen at once), also
  through the public mapping where ``os.environ`` has no ``_data`` (not CPython);
* ``use_numba``: an explicit argument wins; ``True`` without numba says what to install;
  ``kernel_path`` sends a robot with a ball joint to numpy whatever the argument.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import random_tree

from mtr_dyn.compiled import numba_switch as sw
from mtr_dyn.model.robot import Joint, Robot

ON = ["1", "true", "yes"]
OFF = ["0", "", "no", "TRUE", "Yes", " 1", "1 ", "false", "on"]


@pytest.mark.parametrize("value", ON + OFF)
def test_values_that_switch_off(monkeypatch: pytest.MonkeyPatch, value: str) -> None:
    monkeypatch.setenv(sw.NO_NUMBA_ENV, value)
    assert sw.numba_switched_off() == (value in ON)
    assert sw.use_numba(None) == (value not in ON and sw.numba_available())


def test_read_at_each_call(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(sw.NO_NUMBA_ENV, raising=False)
    assert not sw.numba_switched_off()
    for value, off in [("yes", True), ("0", False), ("true", True), ("", False), ("1", True)]:
        monkeypatch.setenv(sw.NO_NUMBA_ENV, value)
        assert sw.numba_switched_off() is off, value
    monkeypatch.delenv(sw.NO_NUMBA_ENV)
    assert not sw.numba_switched_off()


def test_public_mapping_without_environ_data(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sw, "_DATA", None)
    monkeypatch.setenv(sw.NO_NUMBA_ENV, "yes")
    assert sw.numba_switched_off()
    monkeypatch.setenv(sw.NO_NUMBA_ENV, "no")
    assert not sw.numba_switched_off()


def test_explicit_argument_wins(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(sw.NO_NUMBA_ENV, "1")
    assert sw.use_numba(False) is False
    if sw.numba_available():
        assert sw.use_numba(True) is True  # the environment does not override it
    monkeypatch.setattr(sw, "_KERNELS", [False])  # as if the import had failed
    assert not sw.numba_available()
    with pytest.raises(ImportError, match="fast"):
        sw.use_numba(True)
    monkeypatch.delenv(sw.NO_NUMBA_ENV)
    assert sw.use_numba(None) is False


def test_ball_joints_take_numpy() -> None:
    robot = random_tree(1, parents=(0, 1))
    j = robot.joints[1]
    joints = (robot.joints[0], Joint(j.name, "ball", j.parent, j.child, j.placement, np.zeros(3)))
    ball = Robot("ball", robot.bodies, joints)
    assert ball.has_ball
    assert sw.kernel_path(ball, None) is False
    assert sw.kernel_path(ball, True) is False
    assert sw.kernel_path(robot, False) is False
    assert sw.kernel_path(None, None) == sw.use_numba(None)
