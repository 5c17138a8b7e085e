"""Three-way cross-check on random robots drawn by Hypothesis.

Random trees of 1 to 12 bodies (joint types revolute, continuous, prismatic, fixed;
random axes and origins; inertias valid by construction, masses log-uniform over
six orders of magnitude, 1e-3 to 1e3 kg), with or without a floating base, are
written as URDF to a temporary file and run through ``check_robot`` as any robot
on disk would be: all three implementations load the same text. Every quantity
and pair must agree within ``validation.TOLERANCES``.

The strategy draws the number of bodies first and every body from it, so a
failing example shrinks to few bodies. Found failures are kept as ``@example``s
below, each with its diagnosis; they fail until the cause is fixed (no tolerance
was widened for them).
"""

from __future__ import annotations

import os
import tempfile

import pytest
from helpers.record import record
from helpers.strategies import RandomRobot, random_urdf
from hypothesis import HealthCheck, example, given, settings

pytestmark = pytest.mark.engines

SAMPLES = 3
SEED = 7
MAX_BODIES = 12
MIN_MASS, MAX_MASS = 1e-3, 1e3
# Each example loads three models (about 0.1 s): 25 examples in the ci profile
# (derandomised) stay within a few seconds; dev draws fresh random ones. Any other
# profile (e.g. a long bug hunt) keeps its own max_examples.
MAX_EXAMPLES = {"ci": 25, "dev": 25}


def _urdf(links: list[str], joints: list[str]) -> str:
    """URDF text in the strategy's layout: unit-mass links ``(com xyz)``, joints as lines."""
    out = ['<?xml version="1.0"?>', '<robot name="random">']
    for i, com in enumerate(links):
        out += [
            f'  <link name="link{i}">',
            "    <inertial>",
            f'      <origin xyz="{com}" rpy="0.0 0.0 0.0"/>',
            '      <mass value="1.0"/>',
            '      <inertia ixx="0.0625" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>',
            "    </inertial>",
            "  </link>",
        ]
    return "\n".join([*out, *joints, "</robot>"]) + "\n"


def _joint(i: int, parent: int, kind: str, xyz: str, axis: str) -> str:
    limit = (
        '\n    <limit lower="-1.0" upper="1.0" effort="100" velocity="10"/>'
        if kind != "continuous"
        else ""
    )
    return (
        f'  <joint name="joint{i}" type="{kind}">\n    <parent link="link{parent}"/>\n'
        f'    <child link="link{i}"/>\n    <origin xyz="{xyz}" rpy="0.0 0.0 0.0"/>\n'
        f'    <axis xyz="{axis}"/>{limit}\n  </joint>'
    )


# Found 1 (shrunk by Hypothesis): one revolute joint, nv = 1. Pinocchio's
# getFrameJacobian returns a 6 x 1 matrix that eigenpy hands over as a 1-D array of
# length 6; PinocchioRobot.jacobian (mtr_dyn/engines/pinocchio/adapter.py) indexes it
# as 2-D -> IndexError in conventions.ours_from_pin_jacobian.
NV1 = RandomRobot(
    _urdf(["0.0 0.0 0.0"] * 2, [_joint(1, 0, "revolute", "0.0 0.0 0.0", "0.0 0.0 1.0")]), False
)
# Found 2 (shrunk by Hypothesis): one continuous joint about the vertical with an
# off-axis com: gravity torque and C q̇ are identically zero; the three give 0, 1e-20
# and 1e-21 N m (round-off), and compare()'s floor (1e-3 of the largest norm of the
# same quantity over the samples, i.e. ~1e-20 here) makes that a relative error of 1.
# The floor must come from the scale of the summed terms (M, m g L), not from the
# result.
ZERO_BY_SYMMETRY = RandomRobot(
    _urdf(
        ["0.0 0.0 0.0", "0.0 0.25 0.0"],
        [_joint(1, 0, "continuous", "0.0 0.0 0.0", "0.0 0.0 1.0")],
    ),
    False,
)
# Found 3 (shrunk from a Hypothesis example, then isolated by hand): a com offset
# below ~1e-6 m with an identity principal-axes rotation. MuJoCo's compiler then sets
# body_sameframe = 1 (its null-pose test has a tolerance) and mj_kinematics puts the
# com at the body origin: xipos ignores body_ipos = 5e-7. MuJoCo's M, bias, energies
# differ from Pinocchio's and ours by ~1e-6 relative; the per-body table does not see
# it (body_ipos is stored exactly). A MuJoCo behaviour, to report as a finding.
MUJOCO_SAMEFRAME = RandomRobot(
    _urdf(
        ["0.0 0.0 0.0", "0.0 0.0 0.0", "5e-07 0.0 0.0"],
        [
            _joint(1, 0, "revolute", "0.0 0.0 0.0", "0.0 1.0 0.0"),
            _joint(2, 1, "revolute", "0.5 0.0 0.0", "0.0 0.0 1.0"),
        ],
    ),
    False,
)

# Found 4 (by Hypothesis, once Drake joined the check): an axis (0, 1, 2e-10). Drake
# computes about +y (see tests/engines/test_drake_random.py), so its values differ from the
# others' by ~1e-10 relative; the check names it (drake_axis_snapped) and the vote
# names Drake.
DRAKE_SNAPPED_AXIS = RandomRobot(
    _urdf(
        ["0.0 0.0 0.0", "0.5 0.0 0.0", "0.25 0.0 0.1"],
        [
            _joint(1, 0, "revolute", "0.0 0.0 0.0", "0.0 1.0 2e-10"),
            _joint(2, 1, "revolute", "0.5 0.0 0.0", "0.0 0.0 1.0"),
        ],
    ),
    False,
)

# Found 5 (by Hypothesis, in a dev run after issue 12): an inertial rpy of 1.2e-7 rad on a
# body MuJoCo's compiler marks 'sameframe' (mjSAMEFRAME_BODY): its kinematics use the body
# axes as the inertia axes, M moves by 5e-10. The check names it (mujoco_sameframe, with
# the angle) as it does the dropped com offset of found 3.
MUJOCO_SAMEFRAME_ROTATION = RandomRobot(
    """<?xml version="1.0"?>
<robot name="random">
  <link name="link0">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0625" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0625" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 1.192092896e-07 0.0"/>
      <mass value="1.0"/>
      <inertia ixx="0.078125" ixy="0" ixz="0" iyy="0.078125" iyz="0" izz="0.0625"/>
    </inertial>
  </link>
  <joint name="joint1" type="fixed">
    <parent link="link0"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <joint name="joint2" type="fixed">
    <parent link="link0"/>
    <child link="link2"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
</robot>
""",
    True,
)


def _max_examples() -> int:
    current = settings.get_current_profile_name()
    return MAX_EXAMPLES.get(current, settings.get_profile(current).max_examples)


@settings(
    max_examples=_max_examples(),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@example(NV1)
@example(ZERO_BY_SYMMETRY)
@example(MUJOCO_SAMEFRAME)
@example(DRAKE_SNAPPED_AXIS)
@example(MUJOCO_SAMEFRAME_ROTATION)
@given(random_urdf(max_bodies=MAX_BODIES, min_mass=MIN_MASS, max_mass=MAX_MASS))
def test_random_robot_agrees(rr: RandomRobot) -> None:
    from mtr_dyn.validation import RobotSource, check_robot
    from mtr_dyn.validation.loading.engines import installed_engines

    # tmp_path is function-scoped and would be shared by all examples: use our own.
    with tempfile.TemporaryDirectory(prefix="mtr_dyn_random_") as tmp:
        path = os.path.join(tmp, "random.urdf")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(rr.urdf)
        res = check_robot(RobotSource("random", path, rr.floating_base), SAMPLES, SEED)
    assert res.error is None, res.error
    assert res.engines_loaded == ["mtr_dyn", *installed_engines()]
    from helpers.expected_pairs import expected_comparisons

    got = sorted((c.quantity, c.pair) for c in res.comparisons)
    assert got == expected_comparisons(res)
    failed = [(c.quantity, c.pair, c.max_rel, c.tolerance) for c in res.comparisons if not c.passed]
    sameframe = [f.body for f in res.findings if f.kind == "mujoco_sameframe"]
    if any(f.kind == "drake_axis_snapped" for f in res.findings):
        # Drake's own behaviour (tests/engines/test_drake_random.py measures it): an axis within
        # 2e-8 of a coordinate axis is snapped to it. Only Drake's pairs may fail, and
        # the vote must name Drake wherever it decides.
        assert all("drake" in pair for _, pair, _, _ in failed), failed
        odd = {v["odd"] for v in res.votes if v["verdict"] == "odd_one_out"}
        assert odd <= {"drake"}, res.votes
        if failed:
            assert res.status == "disagree"
            return  # Drake's snap above: not a measure of agreement
    if sameframe:
        # MuJoCo's own behaviour (found 3 above): only its pairs may fail, and the
        # finding that names the body must be there; ours and Pinocchio still agree.
        assert all("mujoco" in pair for _, pair, _, _ in failed), failed
        named = [f for f in res.findings if f.kind == "quantity_disagrees"]
        assert all("sameframe" in f.detail for f in named), [f.detail for f in named]
    else:
        assert not failed, (failed, [f.detail for f in res.findings])
        assert res.status == "agree"
    if sameframe:
        return  # MuJoCo's documented slip above: not a measure of agreement
    worst: dict[str, tuple[float, float]] = {}
    for c in res.comparisons:
        if c.max_rel > worst.get(c.pair, (-1.0, 0.0))[0]:
            worst[c.pair] = (c.max_rel, c.tolerance)
    for pair, (err, tol) in worst.items():
        record(f"crosscheck/random/{pair}", err, tol)
