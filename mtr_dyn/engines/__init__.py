"""Reference engines (Pinocchio, MuJoCo, Drake, iDynTree) behind one interface.

The adapters take and return q, v, a, tau in the mtr_dyn coordinate layout
(see :mod:`mtr_dyn.engines.conventions.common`); the engines themselves are imported
lazily, so importing this package never requires them.
"""

from __future__ import annotations

from mtr_dyn.engines._lazy import EngineUnavailable, require

try:
    from mtr_dyn.errors import MtrDynError as _Base
except ImportError:  # pragma: no cover - errors module not present yet
    _Base = Exception


class EngineError(_Base):
    """Base class of errors raised by the engine adapters."""


class EngineRefused(EngineError):
    """An engine refused to build the model; carries the engine's own message.

    Attributes:
        engine: ``"mujoco"`` or ``"pinocchio"``.
        path: the model file that was refused.
        engine_message: the engine's error text, verbatim.
    """

    def __init__(self, engine: str, path: str, engine_message: str) -> None:
        self.engine = engine
        self.path = str(path)
        self.engine_message = engine_message
        super().__init__(f"{engine} refused {self.path}: {engine_message}")


class QuantityUnavailable(EngineError):
    """An engine cannot give one quantity for this model (the others still compare).

    The message is the reason in words, shown in the report's "not compared" list,
    e.g. "iDynTree has no derivatives of the dynamics".
    """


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
    :func:`mtr_dyn.engines.mjcf_engines.load_mujoco_mjcf`."""
    from mtr_dyn.engines.mjcf_engines import load_mujoco_mjcf as _load

    return _load(*args, **kwargs)


def load_pinocchio_mjcf(*args, **kwargs):
    """An MJCF file built by Pinocchio's ``buildModelFromMJCF`` behind our layout; see
    :func:`mtr_dyn.engines.mjcf_engines.load_pinocchio_mjcf`."""
    from mtr_dyn.engines.mjcf_engines import load_pinocchio_mjcf as _load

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
    "EngineError",
    "EngineRefused",
    "EngineUnavailable",
    "QuantityUnavailable",
    "load_drake",
    "load_idyntree",
    "load_mujoco",
    "load_mujoco_mjcf",
    "load_pinocchio",
    "load_pinocchio_mjcf",
    "require",
]
