"""The "as loaded" rows: the model example_robot_data.load(name) returns, compared with
our model rebuilt the loader's way, and with MuJoCo, Drake and iDynTree on the same
structure (the URDF, or the loader's reduction written out as URDF)."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")
erd = pytest.importorskip("example_robot_data")

from mtr_dyn.io import registry  # noqa: E402
from mtr_dyn.validation import check_robot  # noqa: E402
from mtr_dyn.validation.run import start_order  # noqa: E402
from mtr_dyn.validation.sources import (  # noqa: E402
    AS_LOADED,
    as_loaded_sources,
    default_sources,
)


def _source(name: str):
    (src,) = as_loaded_sources([name])
    return src


def test_loader_joint_order_is_pinocchios_for_every_standard_robot() -> None:
    # talos_legs keeps "the joints with id < 14": our rebuild needs Pinocchio's ids.
    for record in registry.standard_robots():
        if record.urdf_path is None:
            continue
        model = pin.buildModelFromUrdf(str(record.urdf_path), mimic=False)
        assert registry.loader_joint_order(record.urdf_path) == tuple(model.names)[1:], record.name


def test_default_rows_are_the_robots_whose_loader_changes_the_model() -> None:
    names = {s.robot for s in as_loaded_sources()}
    assert {"talos_legs", "human", "talos", "talos_arm", "solo12"} <= names
    # Loaders that only parse the URDF (no free flyer, no rotor parameters) get no row;
    # cassie has no URDF to rebuild ours from.
    assert not names & {"panda", "panda_collision", "ur5", "double_pendulum", "cassie"}
    for src in as_loaded_sources():
        assert src.source == AS_LOADED and src.name == f"{src.robot} (as loaded)"
        assert src.notes, src.name  # what the loader does, in words


def test_default_sources_hold_every_kind(tmp_path) -> None:
    from mtr_dyn.validation.loading.engines import installed_engines

    kinds = {s.source for s in default_sources(tmp_path)}
    # cassie ships only an SDF, which only Drake reads.
    sdf = {"sdf"} if "drake" in installed_engines() else set()
    assert kinds == {"example-robot-data", "textbook DH", AS_LOADED, "mjcf"} | sdf
    names = [s.name for s in default_sources(tmp_path)]
    assert len(names) == len(set(names))


def test_the_pool_starts_as_loaded_rows_first(tmp_path) -> None:
    srcs = default_sources(tmp_path)
    order = start_order([(s, 1, 0, True) for s in srcs])
    n = sum(s.source == AS_LOADED for s in srcs)
    assert all(srcs[i].source == AS_LOADED for i in order[:n])
    assert sorted(order) == list(range(len(srcs)))


def test_rebuilt_talos_legs_has_the_loaders_joints() -> None:
    ours = registry.as_loaded_model("talos_legs")
    loaded = erd.load("talos_legs").model
    assert ours.joint_names == tuple(loaded.names)[2:]
    assert ours.floating_base
    assert "torso_1_link" not in {b.name for b in ours.bodies}  # dropped, not merged


def test_talos_legs_loader_counts_fixed_links_twice() -> None:
    """TalosLegsLoader copies the frames with addFrame, which appends each frame's
    inertia to its joint again: the sole links (fixed on leg_*_6) count twice. The
    amount expected here comes from the full model's frames, not from the check."""
    res = check_robot(_source("talos_legs"), samples=3)
    assert res.status == "disagree"
    full = erd.load("talos").model
    extra = {}
    for side in ("left", "right"):
        jid = full.getJointId(f"leg_{side}_6_joint")
        extra[f"leg_{side}_6_link"] = sum(
            f.inertia.mass for f in full.frames if f.parentJoint == jid
        )
    rows = {r["body"]: r for r in res.body_table}
    for body, dm in extra.items():
        assert dm > 0
        row = rows[body]
        assert row["differs"] == ["as_loaded"]
        assert row["as_loaded"]["mass"] - row["mtr_dyn"]["mass"] == pytest.approx(dm, rel=1e-9)
        assert row["pinocchio"]["mass"] == pytest.approx(row["mtr_dyn"]["mass"], rel=1e-12)
    found = [f for f in res.findings if f.kind == "body_model_differs"]
    assert {f.body for f in found} == set(extra)
    assert any("as_loaded mass 1.61457 kg" in f.detail for f in found)
    disagree = [f.detail for f in res.findings if f.kind == "quantity_disagrees"]
    assert any(
        d.startswith("mass_matrix mtr_dyn~pinocchio") and "leg_left_6_link" in d for d in disagree
    )
    # MuJoCo, Drake and iDynTree read the loader's reduction: the loader stands alone
    # against four readers, and the vote names it, with a body whose frames it counted
    # twice and the amount (the smallest of its differences from the four).
    from mtr_dyn.validation.loading.engines import installed_engines

    if set(installed_engines()) != {"pinocchio", "mujoco", "drake", "idyntree"}:
        pytest.skip("the four engines are needed for the five-way vote")
    assert res.engines_loaded == ["mtr_dyn", "pinocchio", "mujoco", "drake", "idyntree"]
    by_pair = {(c.quantity, c.pair): c for c in res.comparisons}
    mm = next(v for v in res.votes if v["quantity"] == "mass_matrix")
    assert mm["verdict"] == "odd_one_out" and mm["odd"] == "pinocchio"
    assert mm["body"] in extra
    loader_pairs = [c for (q, p), c in by_pair.items() if q == "mass_matrix" and "pinocchio" in p]
    assert all(not c.passed for c in loader_pairs) and len(loader_pairs) == 4
    others = [c for (q, p), c in by_pair.items() if q == "mass_matrix" and "pinocchio" not in p]
    assert all(c.passed for c in others) and len(others) == 6
    assert mm["amount"] == min(c.max_rel for c in loader_pairs)
    assert mm["text"].startswith(
        "pinocchio (the loader's model) differs from the other four: mass_matrix, body 'leg_"
    )


def test_human_agrees_in_the_loaders_coordinates() -> None:
    from mtr_dyn.validation.loading.engines import installed_engines
    from mtr_dyn.validation.results import pairs_of

    res = check_robot(_source("human"), samples=3)
    assert res.status == "agree", res.error
    # The loader's structure is the URDF's: every installed engine is compared.
    assert res.engines_loaded == ["mtr_dyn", *installed_engines()]
    assert {c.pair for c in res.comparisons} == set(pairs_of(res.engines_loaded)) >= {
        "mtr_dyn~pinocchio",
        "mtr_dyn~mujoco",
        "pinocchio~mujoco",
    }
    assert any(f.kind == "as_loaded_root_rotation" for f in res.findings)


def test_human_without_the_root_rotation_disagrees(monkeypatch) -> None:
    # The comparison sees the rotation: rebuilt without it, gravity is wrong.
    record = registry.robot_record("human")
    import dataclasses

    plain = dataclasses.replace(record, root_joint_rotation=None)
    monkeypatch.setattr(registry, "robot_record", lambda name: plain)
    res = check_robot(_source("human"), samples=3)
    assert res.status == "disagree"
    failed = {(c.quantity, c.pair) for c in res.comparisons if not c.passed}
    assert ("gravity", "mtr_dyn~pinocchio") in failed
    assert ("mass_matrix", "mtr_dyn~pinocchio") not in failed  # D does not see gravity


def test_talos_arm_reads_the_rotor_parameters_as_the_loader_does() -> None:
    res = check_robot(_source("talos_arm"), samples=3)
    assert res.status == "agree", res.error
    assert any(res.conventions["armature"].values())
    # Every body of the table has the loader's column next to the others.
    for row in res.body_table:
        assert {"mtr_dyn", "pinocchio", "mujoco", "as_loaded", "urdf"} <= set(row), row["body"]


def test_structure_difference_is_a_disagreement(monkeypatch) -> None:
    # Rebuilt without talos_legs' reduction, our model has joints the loader dropped.
    import dataclasses

    record = registry.robot_record("talos_legs")
    monkeypatch.setattr(
        registry, "robot_record", lambda name: dataclasses.replace(record, keep_joints_below=None)
    )
    res = check_robot(_source("talos_legs"), samples=2)
    assert res.status == "disagree"
    (f,) = [f for f in res.findings if f.kind == "as_loaded_structure"]
    assert "missing ['arm_left_1_joint'" in f.detail


def test_report_shows_the_as_loaded_column() -> None:
    from mtr_dyn.report import body_source_labels

    assert body_source_labels({"source": AS_LOADED})["as_loaded"] == "as loaded"
    assert body_source_labels({"source": AS_LOADED})["pinocchio"] == "pinocchio (URDF)"
    assert body_source_labels({"source": "urdf"})["pinocchio"] == "pinocchio"


def _fingerprint(model) -> list:
    """Everything of a Pinocchio model that dynamics reads, as plain numbers."""
    out = [model.nq, model.nv, list(model.names), list(model.parents)]
    for arr in (model.armature, model.lowerPositionLimit, model.upperPositionLimit,
                model.effortLimit, model.velocityLimit, model.gravity.vector):
        out.append(np.array(arr).tolist())
    out += [M.homogeneous.tolist() for M in model.jointPlacements]
    out += [(Y.mass, Y.lever.tolist(), Y.inertia.tolist()) for Y in model.inertias]
    out += [
        (f.name, f.parentJoint, f.parentFrame, int(f.type), f.placement.homogeneous.tolist(),
         f.inertia.mass)
        for f in model.frames
    ]
    return out


@pytest.mark.parametrize("name", ["talos_legs", "human", "panda_collision", "talos_arm", "solo12"])
def test_the_loader_without_meshes_gives_the_same_model(name) -> None:
    # The check skips geometry (0.1-6 s of meshes per robot); the model must not change.
    # (Run for every as-loaded robot once: 43 robots identical, 39 s -> 0.2 s.)
    from mtr_dyn.engines.pinocchio.as_loaded import run_loader

    full = run_loader(name, meshes=True)
    bare = run_loader(name)
    assert len(full.visual_model.geometryObjects) > 0
    assert len(bare.visual_model.geometryObjects) == 0
    assert _fingerprint(bare.model) == _fingerprint(full.model)
