"""Reference engines (Pinocchio, MuJoCo, Drake, iDynTree) behind one interface.

The adapters take and return q, v, a, tau in the mtr_dyn coordinate layout
(see :mod:`mtr_dyn.engines.conventions`); the engines themselves are imported
lazily, so importing this package never requires them. The interface, the errors and the
registry of engines are in :mod:`mtr_dyn.engines.base`.
"""

from __future__ import annotations

from mtr_dyn.engines._lazy import EngineUnavailable, require
from mtr_dyn.engines.base import (
    ENGINES,
    Engine,
    EngineError,
    EngineRecord,
    EngineRefused,
    QuantityUnavailable,
    engine_record,
)


def load_pinocchio(*args, **kwargs):
    """Build a :class:`~mtr_dyn.engines.pinocchio.adapter.PinocchioRobot`; see there."""
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio as _load

    return _load(*args, **kwargs)


def load_mujoco(*args, **kwargs):
    """Build a :class:`~mtr_dyn.engines.mujoco.adapter.MujocoRobot`; see there."""
    from mtr_dyn.engines.mujoco.adapter import load_mujoco as _load

    return _load(*args, **kwargs)


def load_mujoco_mjcf(*args, **kwargs):
    """An MJCF file compiled by MuJoCo behind our layout; see
    :func:`mtr_dyn.engines.mujoco.mjcf.load_mujoco_mjcf`."""
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf as _load

    return _load(*args, **kwargs)


def load_pinocchio_mjcf(*args, **kwargs):
    """An MJCF file built by Pinocchio's ``buildModelFromMJCF`` behind our layout; see
    :func:`mtr_dyn.engines.pinocchio.mjcf.load_pinocchio_mjcf`."""
    from mtr_dyn.engines.pinocchio.mjcf import load_pinocchio_mjcf as _load

    return _load(*args, **kwargs)


def load_drake(*args, **kwargs):
    """Build a :class:`~mtr_dyn.engines.drake.adapter.DrakeRobot` from a URDF; see there."""
    from mtr_dyn.engines.drake.adapter import load_drake as _load

    return _load(*args, **kwargs)


def load_idyntree(*args, **kwargs):
    """Build a :class:`~mtr_dyn.engines.idyntree.adapter.IDynTreeRobot` from a URDF; see there."""
    from mtr_dyn.engines.idyntree.adapter import load_idyntree as _load

    return _load(*args, **kwargs)


__all__ = [
    "ENGINES",
    "Engine",
    "EngineError",
    "EngineRecord",
    "EngineRefused",
    "EngineUnavailable",
    "QuantityUnavailable",
    "engine_record",
    "load_drake",
    "load_idyntree",
    "load_mujoco",
    "load_mujoco_mjcf",
    "load_pinocchio",
    "load_pinocchio_mjcf",
    "require",
]
