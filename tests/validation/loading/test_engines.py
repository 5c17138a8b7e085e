"""Loading the engines for a check (mtr_dyn/validation/loading/engines.py): the source
kind of a source, the loader table built from the engine records, the outcomes of
:func:`load_reference` in the row (absent, not installed, refused, recorded refusal),
the words of a MuJoCo refusal, and one real load of panda in Pinocchio.
"""

from __future__ import annotations

import pytest

from mtr_dyn.engines import EngineRefused, EngineUnavailable
from mtr_dyn.engines.base import ENGINES, SOURCE_KINDS
from mtr_dyn.validation import sources
from mtr_dyn.validation.loading import engines as le
from mtr_dyn.validation.results import RobotResult
from mtr_dyn.validation.sources import RobotSource


def _req(src=None, robot="ours"):
    src = src or RobotSource("arm", "arm.urdf")
    return le.LoadRequest(src, robot, RobotResult(src.name, src.source, 1, 1, "agree", None))


@pytest.mark.parametrize(
    ("source", "kind"),
    [("urdf", "urdf"), ("example-robot-data", "urdf"), ("textbook DH", "urdf"),
     (sources.AS_LOADED, "as loaded"), (sources.MJCF, "mjcf"), (sources.SDF, "sdf")],
)
def test_source_kind(source, kind):
    assert le.source_kind(RobotSource("x", "x", source=source)) == kind


def test_one_loader_per_record_and_source_kind():
    assert tuple(le.REFERENCE_LOADERS) == SOURCE_KINDS
    for kind, by_engine in le.REFERENCE_LOADERS.items():
        assert list(by_engine) == [r.name for r in ENGINES if kind in r.source_kinds], kind
        assert all(callable(f) for f in by_engine.values())
    loaders = [f for by_engine in le.REFERENCE_LOADERS.values() for f in by_engine.values()]
    assert len(set(loaders)) == len(loaders)  # no loader serves two (engine, kind) cells


def test_refusal_is_error_from_the_records():
    assert le.REFUSAL_IS_ERROR == {r.name for r in ENGINES if r.refusal_is_error}
    assert {"pinocchio", "mujoco"} <= le.REFUSAL_IS_ERROR


def test_an_engine_without_loader_is_absent_with_the_reason():
    req = _req()
    assert le.load_reference("pinocchio", req, loaders={"urdf": {}}) is None
    assert req.res.engines_absent == {"pinocchio": "pinocchio has no loader for urdf sources"}
    assert req.errors == [] and req.res.findings == []


def _raising(exc):
    def loader(req):
        raise exc

    return loader


def test_outcomes_of_a_loader_in_the_row():
    req = _req()
    table = {"urdf": {
        "a": _raising(le.EngineAbsent("reads no such thing")),
        "b": _raising(EngineUnavailable("pip install b")),
        "pinocchio": _raising(EngineRefused("pinocchio", "arm.urdf", "bad  \n joint")),
        "drake": _raising(RuntimeError("ball joint")),
        "engine": lambda req: "adapter",
    }}
    assert le.load_reference("engine", req, table) == "adapter"
    for name in ("a", "b", "pinocchio", "drake"):
        assert le.load_reference(name, req, table) is None
    absent = req.res.engines_absent
    assert absent["a"] == "reads no such thing"
    assert absent["b"] == "not installed: pip install b"
    assert absent["pinocchio"] == "pinocchio refused: bad joint"  # the engine's words
    assert absent["drake"] == "drake refused: ball joint"
    assert "engine" not in absent
    # A Pinocchio refusal is an error row; Drake's (with a model of ours) is not.
    assert req.errors == ["pinocchio: bad joint"]
    kinds = [(f.kind, f.detail.split(":")[0]) for f in req.res.findings]
    assert kinds == [("engine_refused", "pinocchio"), ("engine_refused", "drake")]


def test_any_refusal_is_an_error_without_a_model_of_ours():
    req = _req(RobotSource("c", "c.sdf", source=sources.SDF), robot=None)
    le.load_reference("drake", req, {"sdf": {"drake": _raising(ValueError("no"))}})
    assert req.errors == ["drake: no"]


def test_a_loader_that_recorded_its_refusal():
    def recorded(req):
        req.errors.append("mujoco: it said no")
        return None

    req = _req()
    assert le.load_reference("mujoco", req, {"urdf": {"mujoco": recorded}}) is None
    assert req.res.engines_absent == {"mujoco": "mujoco: it said no"}
    req = _req()
    le.load_reference("mujoco", req, {"urdf": {"mujoco": lambda r: None}})
    assert req.res.engines_absent == {"mujoco": "mujoco refused the model"}


def test_the_body_named_in_a_mujoco_message():
    class Robot:
        link_names = ("base", "upper")

    msg = ("mass and inertia of moving bodies must be larger than mjMINVAL\n"
           "Element name 'upper', id 2")
    assert le.body_in_message(Robot(), msg) == "upper"
    assert le.body_in_message(Robot(), "Element name 'other', id 3") is None
    assert le.body_in_message(Robot(), "no element") is None


def test_describe_change_both_values():
    text = le.describe_change({"mass": {"urdf": 0.0, "compiled": 1e-5}})
    assert text == "mass: URDF 0. -> MuJoCo 1.e-05"


@pytest.mark.engines
def test_panda_in_pinocchio_has_our_dofs():
    (src,) = sources.standard_sources(["panda"])
    robot = sources.load_source_model(src)
    req = _req(src, robot)
    engine = le.load_reference("pinocchio", req)
    assert engine is not None, req.res.engines_absent
    assert engine.nv == robot.nv
    assert tuple(engine.joint_names) == tuple(robot.joint_names)
    assert req.errors == [] and req.res.engines_absent == {}


# ------------------------------------------------ as loaded: the reduced URDF --
def _as_loaded_req(name):
    from mtr_dyn.io.registry import as_loaded_model

    (src,) = sources.as_loaded_sources([name])
    return _req(src, as_loaded_model(name))


def test_a_reduction_is_written_to_a_temporary_urdf_and_removed(tmp_path, monkeypatch):
    """talos_legs: inside the block the engines get a file holding the loader's
    reduction (the kept joints, not the torso's); on leaving, nothing is left, also when
    the engine's load raises."""
    pytest.importorskip("example_robot_data")
    import tempfile

    from mtr_dyn.io.urdf import load_urdf

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    req = _as_loaded_req("talos_legs")
    with le._as_loaded_urdf(req) as sub:
        path = sub.src.urdf_path
        assert path != req.src.urdf_path and path.startswith(str(tmp_path))
        read = load_urdf(path, floating_base=True)
        assert set(read.joint_names) == set(req.robot.joint_names)
        assert "torso_1_joint" not in read.joint_names and "torso_1_joint" in load_urdf(
            req.src.urdf_path, floating_base=True).joint_names
        assert sub.res is req.res and sub.robot is req.robot
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(RuntimeError), le._as_loaded_urdf(req) as sub:
        raise RuntimeError("the engine refused")
    assert list(tmp_path.iterdir()) == []
    said = [f for f in req.res.findings if f.kind == le.REDUCED_URDF]
    assert len(said) == 1  # once per row, however many engines read the file


def test_a_loader_that_keeps_the_structure_reads_the_urdf_itself():
    pytest.importorskip("example_robot_data")
    req = _as_loaded_req("solo12")
    with le._as_loaded_urdf(req) as sub:
        assert sub is req
    assert not req.res.findings


def test_the_reduction_is_read_from_the_source_not_the_checks_model():
    """A fault handed to the check (our model of the row) must not reach the engines:
    the text is built from the source."""
    pytest.importorskip("example_robot_data")
    import dataclasses

    from mtr_dyn.io.dh import to_urdf

    req = _as_loaded_req("talos_legs")
    faulty = req.robot.replace(
        bodies=tuple(dataclasses.replace(b, mass=2.0 * b.mass) for b in req.robot.bodies)
    )
    text = le.reduced_urdf_text(req.src)
    assert text == to_urdf(req.robot) != to_urdf(faulty)
    with le._as_loaded_urdf(le.LoadRequest(req.src, faulty, req.res)) as sub:
        with open(sub.src.urdf_path, encoding="utf-8") as fh:
            assert fh.read() == text
