"""The results document: versions of everything that can change a result, the run's
settings and the robots."""

from __future__ import annotations

import platform
from collections.abc import Sequence
from typing import Any

import numpy as np

from mtr_dyn.engines.base import ENGINES
from mtr_dyn.validation.results import REFERENCE_ENGINES, TOLERANCES

#: Distribution of each reference engine (the version the document records).
ENGINE_DISTRIBUTIONS: dict[str, str] = {rec.name: rec.distribution for rec in ENGINES}


# ------------------------------------------------------------------ many robots --
def versions() -> dict[str, str]:
    """Versions of everything that can change a result."""
    import importlib.metadata as md

    from mtr_dyn import __version__

    out = {"mtr_dyn": __version__, "python": platform.python_version(), "numpy": np.__version__}
    for dist, key in (
        *((d, e) for e, d in ENGINE_DISTRIBUTIONS.items()),
        ("example-robot-data", "example-robot-data"),
        ("example-robot-data-loaders", "example-robot-data-loaders"),
    ):
        try:
            out[key] = md.version(dist)
        except md.PackageNotFoundError:
            out[key] = "not installed"
    return out


def engines_block(engines: Sequence[str] | None = None) -> dict[str, dict[str, Any]]:
    """Per reference engine: ``selected`` (``engines``, None: all installed),
    ``installed``, ``version`` (None when not installed) and ``message`` (why it is
    not installed, else None)."""
    from mtr_dyn.validation.loading.engines import engine_missing, select_engines

    chosen = select_engines(engines)
    found = versions()
    out: dict[str, dict[str, Any]] = {}
    for name in REFERENCE_ENGINES:
        missing = engine_missing(name)
        version = found.get(name)
        out[name] = {
            "selected": name in chosen,
            "installed": missing is None,
            "version": None if missing or version == "not installed" else version,
            "message": missing,
        }
    return out


def results_document(
    robots: list[dict[str, Any]],
    seed: int,
    samples: int,
    command: str = "",
    engines: Sequence[str] | None = None,
) -> dict[str, Any]:
    """The JSON document: versions, the engines (selected, installed, version, why
    not), the implementations compared (mtr_dyn first), seed, samples, tolerances
    (and the finite-difference one of the derivatives), the catalogue of engine defects
    (``defects``: :func:`~mtr_dyn.validation.defects.catalogue.catalogue`), robots."""
    import datetime

    from mtr_dyn.validation.compare import finite_difference_rtol, finite_difference_step
    from mtr_dyn.validation.defects.catalogue import catalogue

    block = engines_block(engines)
    found = versions()
    return {
        "versions": found,
        "engines": block,
        "implementations": ["mtr_dyn"]
        + [n for n, e in block.items() if e["selected"] and e["installed"]],
        "seed": seed,
        "samples": samples,
        "tolerances": TOLERANCES,
        # Derivatives of a pair with a finite-difference engine (per pair, see compare).
        "finite_difference_tolerance": {
            "rtol": finite_difference_rtol(),
            "step": finite_difference_step(),
        },
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "command": command,
        "defects": catalogue(robots, found),
        "robots": robots,
    }
