"""validation/loading/request.py: what a loader gets; each request has its own lists."""

from __future__ import annotations

from mtr_dyn.validation.loading.request import EngineAbsent, LoadRequest
from mtr_dyn.validation.results import RobotResult
from mtr_dyn.validation.sources import RobotSource


def test_defaults_and_independent_mutable_fields() -> None:
    src = RobotSource("arm", "arm.urdf")
    res = RobotResult("arm", "urdf", 1, 1, "agree", None)
    a, b = LoadRequest(src, None, res), LoadRequest(src, None, res)
    assert a.fix_inertias is True and a.conventions is None and a.as_loaded is None
    a.errors.append("x")
    a.extras["structure"] = 1
    assert b.errors == [] and b.extras == {}


def test_engine_absent_carries_its_reason() -> None:
    exc = EngineAbsent("MuJoCo reads no SDF")
    assert isinstance(exc, Exception) and str(exc) == "MuJoCo reads no SDF"
