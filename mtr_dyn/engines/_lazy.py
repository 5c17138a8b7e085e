"""Lazy import of the optional reference engines (Pinocchio, MuJoCo, Drake, iDynTree)."""

from __future__ import annotations

import importlib
import sys
from types import ModuleType

#: Import name -> distribution name, for the error message.
_DISTRIBUTIONS = {
    "pinocchio": "pin",
    "mujoco": "mujoco",
    "pydrake": "drake",
    "pydrake.multibody.plant": "drake",
    "idyntree": "idyntree",
    "idyntree.bindings": "idyntree",
    "example_robot_data": "example-robot-data",
}


try:
    from mtr_dyn.errors import MtrDynError as _Base
except ImportError:  # pragma: no cover - errors module not present yet
    _Base = Exception


class EngineUnavailable(_Base, ImportError):
    """A reference engine (Pinocchio, MuJoCo, Drake or iDynTree) is not installed."""


def require(module_name: str) -> ModuleType:
    """Import an optional engine module, or explain how to install it.

    Args:
        module_name: ``"pinocchio"``, ``"mujoco"`` or ``"example_robot_data"``.

    Returns:
        The imported module.

    Raises:
        EngineUnavailable: if the module cannot be imported.
    """
    # sys.modules first: adapters call this in per-state loops, and import_module's
    # bookkeeping would cost more than the engine call itself.
    module = sys.modules.get(module_name)
    if module is not None:
        return module
    try:
        return importlib.import_module(module_name)
    except ImportError as exc:
        dist = _DISTRIBUTIONS.get(module_name, module_name)
        raise EngineUnavailable(
            f"optional engine {module_name!r} (distribution {dist!r}) is not installed: "
            f'pip install "mtr_dyn[engines]" (or run `make test`); original error: {exc}'
        ) from exc
