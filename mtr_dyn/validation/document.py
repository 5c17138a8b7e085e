"""The results document: versions of everything that can change a result, the run's
settings and the robots."""

from __future__ import annotations

import platform
from typing import Any

import numpy as np

from .results import TOLERANCES


# ------------------------------------------------------------------ many robots --
def versions() -> dict[str, str]:
    """Versions of everything that can change a result."""
    import importlib.metadata as md

    from .. import __version__

    out = {"mtr_dyn": __version__, "python": platform.python_version(), "numpy": np.__version__}
    for dist, key in (
        ("pin", "pinocchio"),
        ("mujoco", "mujoco"),
        ("example-robot-data", "example-robot-data"),
        ("example-robot-data-loaders", "example-robot-data-loaders"),
    ):
        try:
            out[key] = md.version(dist)
        except md.PackageNotFoundError:
            out[key] = "not installed"
    return out


def results_document(
    robots: list[dict[str, Any]], seed: int, samples: int, command: str = ""
) -> dict[str, Any]:
    """The JSON document: versions, seed, samples, tolerances, robots."""
    import datetime

    return {
        "versions": versions(),
        "seed": seed,
        "samples": samples,
        "tolerances": TOLERANCES,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": command,
        "robots": robots,
    }
