"""validation/findings.py: the findings the check writes from engine logs and the
worst sample it records for the report."""

from __future__ import annotations

import logging

import numpy as np

from mtr_dyn.validation.findings import captured_python_log, python_log_findings, record_worst
from mtr_dyn.validation.results import Comparison, RobotResult


def _res() -> RobotResult:
    return RobotResult("arm", "urdf", 2, 2, "agree", None)


def test_python_log_is_collected_and_restored(capsys) -> None:
    logger = logging.getLogger("mtr_dyn_test_findings")
    before = (list(logger.handlers), logger.propagate)
    with captured_python_log("mtr_dyn_test_findings") as sink:
        logger.warning("inertia  %s\n replaced", "x")
    assert len(sink) == 1 and "inertia" in sink[0]
    assert (list(logger.handlers), logger.propagate) == before
    assert capsys.readouterr().err == ""


def test_python_log_findings_count_distinct_messages() -> None:
    res = _res()
    python_log_findings(res, "Drake", ["a  b", "a b", "other"])
    # Whitespace does not make a message distinct; the most frequent comes first.
    assert [(f.kind, f.body, f.detail) for f in res.findings] == [
        ("engine_log", None, "Drake logged 2 times: a b"),
        ("engine_log", None, "Drake logged once: other"),
    ]


def test_record_worst_keeps_the_largest_error_and_its_state() -> None:
    res = _res()
    q = np.array([[0.0, 1.0], [2.0, 3.0]])
    v, a = q + 10, q + 20
    res.comparisons = [
        Comparison("gravity", "mtr_dyn~pinocchio", 0, 1e-14, 1e-10, True, 0, [1e-14, 0]),
        Comparison("gravity", "mtr_dyn~mujoco", 0, 3e-12, 1e-10, True, 1, [0, 3e-12]),
        Comparison("mass_matrix", "mtr_dyn~mujoco", 0, 1e-13, 1e-10, True, 1, [0, 1e-13]),
    ]
    M_ours = np.zeros((2, 2, 2))
    M_mj = M_ours.copy()
    M_mj[1, 0, 1] = -4e-13
    values = {"mtr_dyn": {"mass_matrix": M_ours}, "mujoco": {"mass_matrix": M_mj}}
    record_worst(res, values, q, v, a)
    w = res.worst["gravity"]
    assert (w["pair"], w["sample"], w["max_rel"]) == ("mtr_dyn~mujoco", 1, 3e-12)
    assert (w["q"], w["v"], w["a"]) == ([2.0, 3.0], [12.0, 13.0], [22.0, 23.0])
    assert res.mass_matrix_delta["mtr_dyn~mujoco"] == [[0.0, 4e-13], [0.0, 0.0]]


def test_loading_log_findings_name_the_engine() -> None:
    from mtr_dyn.validation.findings import loading_log_findings

    res = RobotResult("r", "mjcf", 0, 0, "agree", None)
    loading_log_findings(res, "Drake", ["/m.xml:9: warning: tag 'general' unsupported",
                                        "/m.xml:12: warning: tag 'general' unsupported"])
    assert [(f.kind, f.detail) for f in res.findings] == [(
        "engine_log",
        "Drake said while loading 2 times: warning: tag 'general' unsupported "
        "(m.xml, first at line 9)",
    )]


def test_a_coriolis_matrix_zero_by_structure_is_not_compared_and_quotes_no_ratio(
    tmp_path,
) -> None:
    """Two independent prismatic fingers: D is constant, C ≡ 0. Pinocchio's
    computeCoriolisMatrix is compared with ours only where C can be nonzero; here the
    finding says why not, with no ratio of round-off (it used to say "differs ...
    1.12e+00; Ḋ = C + Cᵀ holds to 2.7e+280")."""
    import pytest

    pytest.importorskip("pinocchio")
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio
    from mtr_dyn.io.urdf import load_urdf
    from mtr_dyn.validation.findings import coriolis_matrix_finding

    link = (
        '<link name="{}"><inertial><origin xyz="0.01 0.02 0.03"/><mass value="0.1"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="3e-4"/></inertial></link>'
    )
    finger = (
        '<joint name="{0}" type="prismatic"><parent link="hand"/><child link="{0}"/>'
        '<origin xyz="0 0 0.05"/><axis xyz="0 {1} 0"/>'
        '<limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>'
    )
    path = tmp_path / "gripper.urdf"
    path.write_text(
        '<robot name="gripper">' + link.format("hand") + link.format("left")
        + link.format("right") + finger.format("left", 1) + finger.format("right", -1)
        + "</robot>"
    )
    robot = load_urdf(path)
    pin = load_pinocchio(str(path), floating_base=False, joint_names=robot.joint_names)
    rng = np.random.default_rng(0)
    q, v = rng.uniform(0, 0.04, (3, 2)), rng.uniform(-1, 1, (3, 2))
    res = _res()
    coriolis_matrix_finding(res, robot, pin, q, v)
    (f,) = [f for f in res.findings if f.kind == "coriolis_matrix"]
    assert f.detail.startswith("not compared with Pinocchio's computeCoriolisMatrix: C ≡ 0")
    assert "both are zero to round-off" in f.detail and "holds to" not in f.detail
