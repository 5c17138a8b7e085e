"""What an engine loader of the check gets (:class:`LoadRequest`) and the signal that
an engine does not apply to a source (:class:`EngineAbsent`); see
:mod:`~mtr_dyn.validation.loading.engines`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.results import RobotResult
from mtr_dyn.validation.sources import RobotSource


class EngineAbsent(Exception):
    """An engine that does not apply to a source (MuJoCo reads no SDF); the reason."""


@dataclass
class LoadRequest:
    """What a loader gets: the source, our model of it (None for SDF), the row (for
    findings), the run's settings, the errors list, the engine messages, the
    as-loaded run of the loader, and ``extras`` a loader may leave for the check
    (``structure``: joints Pinocchio's MJCF model lacks; ``pinocchio_mjcf``: that
    model in its own order, for the MuJoCo/Pinocchio model differences); ``conventions``:
    the maps of the adapters' layouts (None: the engines' own; see
    :class:`~mtr_dyn.validation.implementations.Conventions`)."""

    src: RobotSource
    robot: Robot | None
    res: RobotResult
    fix_inertias: bool = True
    errors: list[str] = field(default_factory=list)
    messages: Any = None
    as_loaded: Any = None
    extras: dict[str, Any] = field(default_factory=dict)
    conventions: Any = None


Loader = Callable[[LoadRequest], Any]
