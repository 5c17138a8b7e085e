"""Record the largest error each property test sees, for the closing notes.

``record(key, err, tol)`` keeps the session's maximum per key and writes it to
``tests/artifacts/property_errors.json`` (git-ignored), merged with the keys other
test files wrote: ``{key: {"max_rel_error", "tolerance", "examples"}}``. A key
is overwritten by the current session's values, so the file shows the last run.
"""

from __future__ import annotations

import json
import os
import tempfile

from helpers.paths import TESTS

ARTIFACT = TESTS / "artifacts" / "property_errors.json"

_seen: dict[str, dict[str, float]] = {}


def _write(key: str, entry: dict[str, float]) -> None:
    ARTIFACT.parent.mkdir(parents=True, exist_ok=True)
    try:
        data = json.loads(ARTIFACT.read_text())
        if not isinstance(data, dict):
            data = {}
    except (OSError, ValueError):
        data = {}
    data[key] = entry
    fd, tmp = tempfile.mkstemp(dir=ARTIFACT.parent, suffix=".json.tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(data, fh, indent=2, sort_keys=True)
        fh.write("\n")
    os.replace(tmp, ARTIFACT)


def record(key: str, err: float, tol: float) -> None:
    """Note one example's relative error ``err`` (checked against ``tol``) under ``key``."""
    entry = _seen.setdefault(key, {"max_rel_error": 0.0, "tolerance": tol, "examples": 0})
    entry["examples"] += 1
    entry["tolerance"] = max(entry["tolerance"], tol)
    entry["max_rel_error"] = max(entry["max_rel_error"], float(err))
    _write(key, dict(entry))
