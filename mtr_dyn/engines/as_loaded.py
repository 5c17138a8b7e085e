"""Pinocchio as a user gets it: the model that ``example_robot_data.load(name)`` returns.

The loader runs in full (meshes and collision geometry included, ~0.1-5 s per robot);
its ``robot.model`` is then spoken in the mtr_dyn layout like
:class:`~mtr_dyn.engines.pinocchio_engine.PinocchioRobot`, with one difference: q is
passed through unchanged, in the loader's own coordinates. A root joint placement
``[R0, p0]`` the loader sets (human) is not undone: our model of the loaded robot
lives in the root joint's parent frame (gravity ``R0ᵀ g``, see
:func:`mtr_dyn.io.registry.as_loaded_model`), so Pinocchio's world-aligned Jacobians
are rotated into that frame's axes, ``J = blkdiag(R0ᵀ, R0ᵀ) J_world``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mtr_dyn.engines import EngineError, EngineRefused
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.pinocchio_engine import PinocchioRobot, _layout


class StructureDiffers(EngineError):
    """The loaded model's joints are not those of our rebuilt model.

    Attributes:
        missing: joints of ours the loaded model lacks; extra: the reverse.
    """

    def __init__(self, name: str, missing: list[str], extra: list[str]) -> None:
        self.missing, self.extra = missing, extra
        super().__init__(
            f"example_robot_data.load({name!r}) has other joints than our rebuilt model: "
            f"missing {missing}, extra {extra}"
        )


@dataclass(frozen=True)
class LoadedPinocchioRobot(PinocchioRobot):
    """The loader's Pinocchio model behind the mtr_dyn layout, in the loader's q."""

    robot_name: str = ""
    root_rotation: np.ndarray = field(default_factory=lambda: np.eye(3), repr=False)

    def _root(self):  # type: ignore[no-untyped-def]
        # The loader's coordinates are ours (see the module docstring): no base map.
        return None, None

    def jacobians(self, q, link_names) -> list[np.ndarray]:
        """World-aligned Jacobians, in the axes of the root joint's parent frame."""
        out = PinocchioRobot.jacobians(self, q, link_names)
        if np.array_equal(self.root_rotation, np.eye(3)):
            return out
        Rt = self.root_rotation.T
        return [np.vstack([Rt @ J[:3], Rt @ J[3:]]) for J in out]


def root_placement(model, floating: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(R0, p0)`` of the root joint's placement (identity for a fixed base)."""
    if not floating:
        return np.eye(3), np.zeros(3)
    M = model.jointPlacements[1]
    return np.array(M.rotation), np.array(M.translation)


def load_as_loaded(name: str, *, joint_names: Sequence[str] | None = None) -> LoadedPinocchioRobot:
    """Run ``example_robot_data.load(name)`` and wrap its ``robot.model``.

    Args:
        name: a key of ``example_robot_data.ROBOTS``.
        joint_names: our order of the 1-dof joints (default: Pinocchio's order).

    Raises:
        EngineRefused: the loader raised (its message is kept).
        StructureDiffers: the loaded joints are not ``joint_names``.
    """
    erd = require("example_robot_data")
    try:
        wrapper = erd.load(name)
    except Exception as exc:  # noqa: BLE001 - any loader failure is the loader's refusal
        raise EngineRefused("example_robot_data", name, f"{type(exc).__name__}: {exc}") from exc
    model = wrapper.model
    floating = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"
    loaded = [model.names[j] for j in range(2 if floating else 1, model.njoints)]
    if joint_names is not None and sorted(joint_names) != sorted(loaded):
        raise StructureDiffers(
            name,
            sorted(set(joint_names) - set(loaded)),
            sorted(set(loaded) - set(joint_names)),
        )
    try:
        layout = _layout(model, joint_names, floating)
    except EngineRefused as exc:
        raise EngineRefused("example_robot_data", name, exc.engine_message) from exc
    armature = np.array(model.armature)[list(layout.idx_v)].copy()
    armature.setflags(write=False)
    R0, _ = root_placement(model, floating)
    return LoadedPinocchioRobot(
        urdf_path=str(getattr(wrapper, "urdf", name)),
        floating_base=floating,
        joint_names=layout.joint_names,
        model=model,
        data=model.createData(),
        layout=layout,
        armature=armature,
        robot_name=name,
        root_rotation=R0,
    )
