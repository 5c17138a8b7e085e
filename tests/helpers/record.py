"""Record the largest error each property test sees, for the closing notes.

``record(key, err, tol)`` keeps the session's maximum per key and writes it to
``tests/artifacts/property_errors.json`` (git-ignored), merged with the keys other
test files wrote: ``{key: {"max_rel_error", "tolerance", "examples"}}``. A key
is overwritten by the current run's values, merged over its xdist workers, so the
file shows the last run.
"""

from __future__ import annotations

from helpers.artifacts import RUN, WORKER, merge_json
from helpers.paths import TESTS

ARTIFACT = TESTS / "artifacts" / "property_errors.json"

_seen: dict[str, dict[str, float]] = {}


def _write(key: str, entry: dict[str, float]) -> None:
    """Store this worker's entry for ``key``; the key's figures are the merge of every
    worker of this run (max error, max tolerance, the examples summed)."""

    def merge(data: dict) -> dict:
        old = data.get(key)
        workers = old.get("workers", {}) if isinstance(old, dict) and old.get("run") == RUN else {}
        workers = {**workers, WORKER: entry}
        data[key] = {
            "max_rel_error": max(w["max_rel_error"] for w in workers.values()),
            "tolerance": max(w["tolerance"] for w in workers.values()),
            "examples": sum(w["examples"] for w in workers.values()),
            "run": RUN,
            "workers": workers,
        }
        return data

    merge_json(ARTIFACT, merge)


def record(key: str, err: float, tol: float) -> None:
    """Note one example's relative error ``err`` (checked against ``tol``) under ``key``."""
    entry = _seen.setdefault(key, {"max_rel_error": 0.0, "tolerance": tol, "examples": 0})
    entry["examples"] += 1
    entry["tolerance"] = max(entry["tolerance"], tol)
    entry["max_rel_error"] = max(entry["max_rel_error"], float(err))
    _write(key, dict(entry))
