"""``MTR_DYN_NO_NUMBA``, read at each call, cheaply (the fast paths' dispatch rule).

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
