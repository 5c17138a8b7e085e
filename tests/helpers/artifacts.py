"""One writer at a time for the JSON files of ``tests/artifacts/`` (property errors, for
the closing notes): the tests run in several pytest-xdist workers, each a process, and
a read-merge-write of one file by two of them at once would lose a worker's keys.

:func:`merge_json` holds an exclusive ``fcntl`` lock on ``<file>.lock`` across the
read, the merge and the atomic replace.
"""

from __future__ import annotations

import fcntl
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: This run of the suite (the same in every xdist worker; the pid without xdist), so a
#: key written earlier by another worker of this run is merged, one of an earlier run
#: replaced.
RUN = os.environ.get("PYTEST_XDIST_TESTRUNUID") or f"pid{os.getpid()}"
#: This worker ("gw0", ...; "main" without xdist).
WORKER = os.environ.get("PYTEST_XDIST_WORKER", "main")


def merge_json(path: Path, merge: Callable[[dict[str, Any]], dict[str, Any]]) -> None:
    """Replace the JSON object at ``path`` by ``merge(old)`` (``{}`` when missing or not
    an object), under an exclusive lock, atomically."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(path.name + ".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            old = json.loads(path.read_text())
            if not isinstance(old, dict):
                old = {}
        except (OSError, ValueError):
            old = {}
        new = merge(old)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".json.tmp")
        with os.fdopen(fd, "w") as fh:
            json.dump(new, fh, indent=2, sort_keys=True)
            fh.write("\n")
        os.replace(tmp, path)
