"""Ours against Drake on random robots drawn by Hypothesis (the strategy of
tests/validation/test_crosscheck_random.py: trees of 1 to 12 bodies, revolute, continuous,
prismatic and fixed joints with random axes and origins, valid inertias, masses
1e-3 to 1e3 kg, fixed or floating base), written as URDF and loaded by both.

Every quantity must agree within ``validation.TOLERANCES`` on the check's relative,
norm-wise measure (``validation.compare.compare`` with the robot's floors, forward
dynamics widened by cond(M) as in the check).
"""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest
from helpers.strategies import RandomRobot, random_urdf
from hypothesis import HealthCheck, example, given, settings

pytestmark = pytest.mark.engines

SAMPLES = 3
SEED = 11
MAX_BODIES = 12
MIN_MASS, MAX_MASS = 1e-3, 1e3
# One Drake load is ~5 ms and the evaluation ~10 ms: 25 examples take about a second.
MAX_EXAMPLES = {"ci": 25, "dev": 25}


def _max_examples() -> int:
    current = settings.get_current_profile_name()
    return MAX_EXAMPLES.get(current, settings.get_profile(current).max_examples)


def _snapped_text(urdf: str, joints: dict[str, float]) -> str:
    """The URDF with the named joints' axes put on the nearest coordinate axis."""
    import xml.etree.ElementTree as ET

    root = ET.fromstring(urdf)
    for joint in root.iter("joint"):
        if joint.get("name") in joints:
            el = joint.find("axis")
            axis = np.array([float(x) for x in el.get("xyz").split()])
            k = int(np.argmax(np.abs(axis)))
            el.set("xyz", " ".join(repr(float(np.sign(axis[k]) * (i == k))) for i in range(3)))
    return ET.tostring(root, encoding="unicode")


def _check(rr: RandomRobot) -> None:
    """Ours and Drake agree. Where Drake moved a nearly aligned axis onto a coordinate
    axis (found 1 below), they agree once ours is given that axis too: the axis is the
    whole difference."""
    failed, snapped = _compare_with_drake(rr.urdf, rr.urdf, rr.floating_base)
    if snapped:
        again, _ = _compare_with_drake(_snapped_text(rr.urdf, snapped), rr.urdf,
                                       rr.floating_base)
        assert not again, (snapped, again)
    else:
        assert not failed


def _compare_with_drake(
    ours_urdf: str, drake_urdf: str, floating: bool
) -> tuple[list[tuple[str, float, float]], dict[str, float]]:
    """``(failures, snapped)``: ``(quantity, max_rel, tolerance)`` of each quantity where
    ours (from ``ours_urdf``) and Drake (from ``drake_urdf``) disagree, and Drake's
    ``snapped_axes``."""
    from mtr_dyn.dynamics import euler_lagrange as dyn
    from mtr_dyn.engines.drake.adapter import load_drake
    from mtr_dyn.io.urdf import load_urdf
    from mtr_dyn.validation.compare import compare, forward_dynamics_tolerance, quantity_floors
    from mtr_dyn.validation.evaluate import evaluate_engine, evaluate_ours, jacobian_links
    from mtr_dyn.validation.results import RobotResult
    from mtr_dyn.validation.sampling import sample_states

    with tempfile.TemporaryDirectory(prefix="mtr_dyn_drake_random_") as tmp:
        paths = [os.path.join(tmp, f"{who}.urdf") for who in ("ours", "drake")]
        for path, text in zip(paths, (ours_urdf, drake_urdf), strict=True):
            with open(path, "w", encoding="utf-8") as fh:
                fh.write(text)
        robot = load_urdf(paths[0], floating)
        drake = load_drake(paths[1], floating_base=floating, joint_names=robot.joint_names)
    assert drake.inertia_changes == {}, "valid inertias by construction: Drake keeps them"
    q, v, a = sample_states(robot, SAMPLES, SEED)
    tau = dyn.inverse_dynamics(robot, q, v, a)
    # The dynamics (issue 12); derivatives: tests/test_engine_derivatives*.py.
    ours = evaluate_ours(robot, q, v, a, tau, with_derivatives=False)
    theirs = evaluate_engine(drake, jacobian_links(robot), q, v, a, tau, with_derivatives=False)
    floors = quantity_floors(robot, q, ours["mass_matrix"])
    res = RobotResult("random", "urdf", robot.nq, robot.nv, "agree", None)
    fd_tol = forward_dynamics_tolerance(res, ours["mass_matrix"])
    failed = []
    for quantity, x in ours.items():
        assert np.all(np.isfinite(theirs[quantity])), quantity
        c = compare(quantity, "mtr_dyn~drake", x, theirs[quantity],
                    fd_tol if quantity == "forward_dynamics" else None,
                    floors.get(quantity, 0.0))
        if not c.passed:
            failed.append((quantity, c.max_rel, c.tolerance))
    return failed, drake.snapped_axes


def _two_links(axis: str, kind: str = "continuous") -> str:
    link = ('<link name="l{i}"><inertial><origin xyz="{com}" rpy="0 0 0"/><mass value="1.0"/>'
            '<inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.03"/></inertial>'
            "</link>\n")
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind != "continuous" else ""
    return (
        '<?xml version="1.0"?>\n<robot name="r">\n'
        + link.format(i=0, com="0 0 0") + link.format(i=1, com="0.1 0.2 0.3")
        + f'<joint name="j1" type="{kind}"><parent link="l0"/><child link="l1"/>'
        f'<origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}</joint>\n</robot>\n'
    )


# Found 1 (shrunk by Hypothesis, then reduced by hand): a continuous joint with axis
# (0, 1, 2e-10) on a floating base. Drake's mobilizer uses the y axis itself (see
# drake_parsing.snapped_axes; the error grows linearly with the tilt); ours and
# Pinocchio keep the tilt. q̈ differed by 1.2e-10 > 1e-10. With ours
# given the y axis the two agree to round-off.
NEAR_AXIS = RandomRobot(_two_links("0.0 1.0 2e-10"), True)
# Found 2 (Hypothesis): axis (0, 1e-9, −1) is flagged by a test that ignores the sign,
# but Drake keeps its tilt (only +x, +y, +z are snapped): the flag must not fire.
NEGATIVE_NEAR_AXIS = RandomRobot(_two_links("0.0 1e-09 -1.0", "revolute"), False)
# Found 3 (Hypothesis): a tilt of 1.98e-8 from +y was flagged by a limit of 2e-8 but is
# kept by Drake: the rule is a stored component of exactly 1.0, not a tilt limit.
WIDER_TILT = RandomRobot(_two_links("0.0 0.9999999999999998 1.983831202521721e-08"), False)


@settings(
    max_examples=_max_examples(),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@example(NEAR_AXIS)
@example(NEGATIVE_NEAR_AXIS)
@example(WIDER_TILT)
@given(random_urdf(max_bodies=MAX_BODIES, min_mass=MIN_MASS, max_mass=MAX_MASS))
def test_random_robot_agrees_with_drake(rr: RandomRobot) -> None:
    _check(rr)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_urdf(max_bodies=6, floating_base=True, min_mass=MIN_MASS, max_mass=MAX_MASS))
def test_random_floating_robot_agrees_with_drake(rr: RandomRobot) -> None:
    """The free-body maps (quaternion, S, a0) on every draw, not only on half of them."""
    _check(rr)


def test_near_axis_snap_is_measured():
    """Drake moves an axis onto +x/+y/+z exactly when the stored unit axis has a
    component of exactly 1.0 (tilts up to ~1.8e-8); ours keeps the tilt. A tilt of
    1.98e-8 (found 3 by Hypothesis), or one from −y, or spread over two components so
    that the largest is below 1.0, is kept. Revolute and prismatic alike."""
    for kind in ("revolute", "prismatic"):
        for axis in ("0 1 1.98e-8", "0 -1 1.5e-8", "1e-9 0 -1", "1 1.5e-8 1.5e-8"):
            kept, snapped = _compare_with_drake(*[_two_links(axis, kind)] * 2, False)
            assert not kept and not snapped, axis
        for axis in ("0 1 1.5e-8", "1e-9 0 1", "1 1e-9 1e-9"):
            text = _two_links(axis, kind)
            failed, snapped = _compare_with_drake(text, text, False)
            assert list(snapped) == ["j1"], axis
            assert failed or kind == "prismatic", axis  # a slide axis: M barely moves
            again, _ = _compare_with_drake(_snapped_text(text, snapped), text, False)
            assert not again, axis


def test_a_wrong_model_is_caught():
    """The comparison can fail: a link 0.1 % heavier in Drake's copy disagrees."""
    text = _two_links("0 1 0", "revolute")
    assert _compare_with_drake(text, text, False) == ([], {})
    heavier = text.replace('<mass value="1.0"/>', '<mass value="1.001"/>')
    failed, _ = _compare_with_drake(text, heavier, False)
    assert {"mass_matrix", "gravity"} <= {f[0] for f in failed}
