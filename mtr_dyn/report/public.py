"""What of a cross-check document may be published: text that encodes, paths that do not
reveal the machine.

* A file name with a byte that is not UTF-8 reaches Python as a lone surrogate
  (``os.fsdecode(b"ro\\xffbot")`` is ``"ro\\udcffbot"``), which no UTF-8 encoder
  accepts: every such character is written as a backslash escape (``\\xff``, or
  ``\\ud800`` for a surrogate that is not an escaped byte).
* Absolute paths are shown relative to the example-robot-data package
  (``example-robot-data:robots/panda_description/urdf/panda.urdf``), to the current
  folder, to ``site-packages`` or to the home folder (``~/``), in every string.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

#: How example-robot-data paths are written: ``ERD_PREFIX + "robots/..."``.
ERD_PREFIX = "example-robot-data:"
_SURROGATE = re.compile("[\ud800-\udfff]")
# A path up to the data package's folder: any run of path characters before it.
_PATH_CHARS = r"[^\s'\"<>,;:()\[\]{}=]*"
_ERD = re.compile(_PATH_CHARS + r"/example-robot-data/(?=robots/)")
_SITE = re.compile(_PATH_CHARS + r"/(?:site|dist)-packages/")


def escape_surrogates(text: str) -> str:
    """``text`` with every lone surrogate as a backslash escape (encodes as UTF-8)."""

    def one(m: re.Match[str]) -> str:
        c = ord(m.group())
        return f"\\x{c - 0xDC00:02x}" if 0xDC80 <= c <= 0xDCFF else f"\\u{c:04x}"

    return _SURROGATE.sub(one, text)


def _prefixes() -> list[tuple[str, str]]:
    """(absolute folder + '/', replacement), longest first within each kind."""
    out = []
    for folder, short in ((Path.cwd(), ""), (Path.home(), "~/")):
        for form in {str(folder), os.path.realpath(folder)}:
            if form not in ("/", ""):
                out.append((form.rstrip("/") + "/", short))
    out.sort(key=lambda p: (p[1] != "", -len(p[0])))  # the current folder first
    return out


def shorten_paths(text: str, prefixes: list[tuple[str, str]] | None = None) -> str:
    """Absolute paths in ``text`` written relative to the data package, site-packages,
    the current folder or the home folder (in that order of preference)."""
    text = _ERD.sub(ERD_PREFIX, text)
    text = _SITE.sub("site-packages:", text)
    for prefix, short in _prefixes() if prefixes is None else prefixes:
        text = text.replace(prefix, short)
    return text


def public(doc: Any) -> Any:
    """A copy of a JSON-ready document with every string (keys too) passed through
    :func:`escape_surrogates` and :func:`shorten_paths`."""
    prefixes = _prefixes()

    def walk(x: Any) -> Any:
        if isinstance(x, os.PathLike):
            x = os.fspath(x)
        if isinstance(x, bytes):
            x = os.fsdecode(x)
        if isinstance(x, str):
            return shorten_paths(escape_surrogates(x), prefixes)
        if isinstance(x, dict):
            return {walk(k) if isinstance(k, str) else k: walk(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [walk(v) for v in x]
        return x

    return walk(doc)


__all__ = ["ERD_PREFIX", "escape_surrogates", "public", "shorten_paths"]
