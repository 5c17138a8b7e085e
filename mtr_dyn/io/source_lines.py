"""Where an element is in a model file: the line of ``<link name="base">``.

For CI annotations (``::error file=robot.urdf,line=N``). The file is read with
expat (no entity declarations allowed, nothing evaluated), so comments, CDATA and
escaped names (``name="a&amp;b"``) are handled as the XML parser sees them.
"""

from __future__ import annotations

import xml.parsers.expat
from pathlib import Path

#: Largest file read for a line number (bytes); a bigger one gets no line.
MAX_SOURCE_BYTES = 64 * 1024 * 1024


class _Refused(Exception):
    """A DTD entity declaration: refused (no expansion of strangers' entities)."""


def element_line(path: str | Path, tag: str, name: str) -> int | None:
    """1-based line of the start tag ``<tag name="name" ...>`` in the XML file ``path``.

    Of several matches the least nested one wins, then the first in the file (a URDF
    ``<joint name="j">`` inside a ``<transmission>`` loses to the joint itself).
    None when the file cannot be read or parsed, is too big, or has no such element.
    """
    try:
        p = Path(path)
        if p.stat().st_size > MAX_SOURCE_BYTES:
            return None
        data = p.read_bytes()
    except (OSError, ValueError):
        return None
    parser = xml.parsers.expat.ParserCreate()
    depth = 0
    best: tuple[int, int] | None = None  # (depth, line)

    def start(el_tag: str, attrs: dict[str, str]) -> None:
        nonlocal depth, best
        depth += 1
        if el_tag == tag and attrs.get("name") == name:
            found = (depth, parser.CurrentLineNumber)
            if best is None or found[0] < best[0]:
                best = found

    def end(_tag: str) -> None:
        nonlocal depth
        depth -= 1

    def entity(*_args: object) -> None:
        raise _Refused

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.EntityDeclHandler = entity
    try:
        parser.Parse(data, True)
    except (xml.parsers.expat.ExpatError, _Refused, ValueError):
        return best[1] if best else None
    return best[1] if best else None
