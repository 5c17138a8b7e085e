"""Pinocchio as a user gets it: the model that ``example_robot_data.load(name)`` returns.

The loader runs as shipped; by default only its first step, ``RobotWrapper.BuildFromURDF``,
is told to build no geometry (``geometry_types=[]``): reading and meshing the visual and
collision files takes 0.1-6 s per robot, and Pinocchio builds geometry from a *const*
model (``buildGeomFromUrdf(const Model &, ...)``), so ``robot.model`` is the same
(tests/engines/pinocchio/test_as_loaded.py compares both ways for several robots). ``meshes=True``
runs the loader untouched. Its ``robot.model`` is then spoken in the mtr_dyn layout like
:class:`~mtr_dyn.engines.pinocchio.adapter.PinocchioRobot`, with one difference: q is
passed through unchanged, in the loader's own coordinates. A root joint placement
``[R0, p0]`` the loader sets (human) is not undone: our model of the loaded robot
lives in the root joint's parent frame (gravity ``R0ᵀ g``, see
:func:`mtr_dyn.io.registry.as_loaded_model`), so Pinocchio's world-aligned Jacobians
are rotated into that frame's axes, ``J = blkdiag(R0ᵀ, R0ᵀ) J_world``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.base import EngineError, EngineRefused
from mtr_dyn.engines.pinocchio.adapter import PinocchioRobot, pinocchio_layout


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


#: Positional arguments of ``buildModelsFromUrdf`` after the file name, as the loaders
#: pass them (``RobotWrapper.BuildFromURDF(path, [package_dir], root_joint)``).
_URDF_ARGS = ("package_dirs", "root_joint")


def _model_only_build(original):  # type: ignore[no-untyped-def]
    """``buildModelsFromUrdf`` that builds the model and empty geometry models."""
    pin = require("pinocchio")

    def build(filename, *args, **kwargs):  # type: ignore[no-untyped-def]
        if len(args) > len(_URDF_ARGS):  # another calling convention: leave it alone
            return original(filename, *args, **kwargs)
        kwargs.update(zip(_URDF_ARGS, args, strict=False))  # fewer args: defaults
        (model,) = original(filename, **{**kwargs, "geometry_types": []})
        return model, pin.GeometryModel(), pin.GeometryModel()

    return build


def run_loader(name: str, *, meshes: bool = False):  # type: ignore[no-untyped-def]
    """``example_robot_data.load(name)``; without ``meshes``, no geometry is built."""
    erd = require("example_robot_data")
    if meshes:
        return erd.load(name)
    from unittest import mock

    import pinocchio.robot_wrapper as rw

    with mock.patch.object(rw, "buildModelsFromUrdf", _model_only_build(rw.buildModelsFromUrdf)):
        return erd.load(name)


def load_as_loaded(
    name: str, *, joint_names: Sequence[str] | None = None, meshes: bool = False,
    conventions: Any = None,
) -> LoadedPinocchioRobot:
    """Run ``example_robot_data.load(name)`` and wrap its ``robot.model``.

    Args:
        name: a key of ``example_robot_data.ROBOTS``.
        joint_names: our order of the 1-dof joints (default: Pinocchio's order).
        meshes: run the loader untouched, geometry included (see the module docstring).
        conventions: the maps of the layout (``index_by_name``, ``cos_sin_from_angle``);
            None: :mod:`mtr_dyn.engines.conventions.common`'s.

    Raises:
        EngineRefused: the loader raised (its message is kept).
        StructureDiffers: the loaded joints are not ``joint_names``.
    """
    try:
        wrapper = run_loader(name, meshes=meshes)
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
        layout = pinocchio_layout(model, joint_names, floating, conventions)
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
        conventions=conventions,
    )
