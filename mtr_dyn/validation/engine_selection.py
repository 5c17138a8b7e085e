"""Which reference engines are installed and selected (``--engines``).

Installed means the engine's Python module and our adapter module are found by
``importlib.util.find_spec``, which does not import them: the main process of a run
never pays for importing an engine it only lists.
"""

from __future__ import annotations

import functools
import importlib.util
from collections.abc import Sequence

from mtr_dyn.engines.base import ENGINES
from mtr_dyn.validation.results import REFERENCE_ENGINES

#: The Python modules each reference engine needs: the engine and our adapter. Found
#: with ``importlib.util.find_spec``, so that asking does not import the engine.
#: (The records' ``modules``.)
ENGINE_MODULES: dict[str, tuple[str, ...]] = {rec.name: rec.modules for rec in ENGINES}
#: How to install each engine (the pins of the ``engines`` extra).
INSTALL_HINTS: dict[str, str] = {rec.name: rec.install_hint for rec in ENGINES}


@functools.cache
def _module_found(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def engine_missing(name: str) -> str | None:
    """``"not installed: <how to install>"`` for an engine that cannot be imported, or
    None when it is installed (its module and our adapter are found)."""
    for module in ENGINE_MODULES[name]:
        if _module_found(module):
            continue
        if module.startswith("mtr_dyn."):
            return f"not installed: this mtr_dyn has no {name} adapter (module {module!r})"
        return f"not installed: {INSTALL_HINTS[name]}; module {module!r} not found"
    return None


def installed_engines() -> tuple[str, ...]:
    """The reference engines that are installed, in REFERENCE_ENGINES order."""
    return tuple(e for e in REFERENCE_ENGINES if engine_missing(e) is None)


def select_engines(engines: Sequence[str] | None) -> tuple[str, ...]:
    """The selected reference engines in REFERENCE_ENGINES order (None: all installed).

    Raises ``ValueError`` naming an unknown engine and the choices.
    """
    if engines is None:
        return installed_engines()
    unknown = [e for e in engines if e not in REFERENCE_ENGINES]
    if unknown:
        raise ValueError(
            f"unknown engine {unknown[0]!r}; choose from {', '.join(REFERENCE_ENGINES)}"
        )
    return tuple(e for e in REFERENCE_ENGINES if e in set(engines))
