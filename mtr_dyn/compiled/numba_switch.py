"""The fast paths' dispatch rule: ``MTR_DYN_NO_NUMBA`` read at each call, cheaply, and
whether the compiled kernels are used (:func:`use_numba`, :func:`kernel_path`).

The rule sits here, below every formula module, so that a formula module (composite
bodies, the Newton-Euler path, the derivatives) can pick its own compiled loop without
importing :mod:`mtr_dyn.dynamics.fast.dispatch`, which imports them.

``os.environ.get`` of a missing variable costs ~1 µs (a KeyError raised and caught
inside the Mapping): at B = 1 that is as much as panda's whole D, and the batch path
read it twice per call. On CPython the environment's own dict (``os.environ._data``:
bytes keys on POSIX, upper-case str on Windows, which ``encodekey`` produces) answers
the same question in ~50 ns; ``os.environ`` reads and writes through it, so
``monkeypatch.setenv`` and ``os.environ[...] = ...`` are seen at once. Elsewhere the
public mapping is read.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from mtr_dyn.model.robot import Robot

#: Set to ``1`` (or ``true``, ``yes``) to force the numpy path even when numba is installed.
NO_NUMBA_ENV = "MTR_DYN_NO_NUMBA"
_ON = ("1", "true", "yes")

_ENV = os.environ
_DATA: dict | None = getattr(_ENV, "_data", None)
if _DATA is not None:
    _KEY = _ENV.encodekey(NO_NUMBA_ENV)  # type: ignore[attr-defined]
    _ON_ENCODED = frozenset(_ENV.encodevalue(v) for v in _ON)  # type: ignore[attr-defined]


def numba_switched_off() -> bool:
    """True when ``MTR_DYN_NO_NUMBA`` is ``1``, ``true`` or ``yes``."""
    if _DATA is not None:
        return _DATA.get(_KEY) in _ON_ENCODED
    return _ENV.get(NO_NUMBA_ENV, "") in _ON


# ------------------------------------------------------- the dispatch rule --
_KERNELS: list[bool] = []  # [True] once numba imported, [False] once the import failed


def numba_available() -> bool:
    """True when the compiled kernels can be used (numba imports; tried once)."""
    if not _KERNELS:
        try:
            import numba  # noqa: F401
        except ImportError:
            _KERNELS.append(False)
        else:
            _KERNELS.append(True)
    return _KERNELS[0]


def use_numba(numba: bool | None) -> bool:
    """The dispatch rule: an explicit argument wins, else the environment, else numba's presence."""
    if numba is None:
        return not numba_switched_off() and numba_available()  # ~50 ns, not ~1 µs
    if numba and not numba_available():
        raise ImportError("numba=True but numba is not installed (extra 'fast')")
    return numba


def kernel_path(robot: Robot | None, numba: bool | None) -> bool:
    """:func:`use_numba`, except that a robot with ball joints takes the numpy path (the
    compiled kernels handle 1-dof joints only)."""
    if robot is not None and robot.has_ball:
        return False
    return use_numba(numba)
