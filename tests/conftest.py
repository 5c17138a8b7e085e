"""Shared test set-up: Hypothesis profiles and the ``engines`` marker.

Hypothesis profiles: ``dev`` (quick, random) and ``ci`` (more examples,
derandomised so a CI failure reproduces).  ``HYPOTHESIS_PROFILE`` picks one;
it defaults to ``ci`` when ``CI=true`` and ``dev`` otherwise.

Tests marked ``engines`` need Pinocchio, MuJoCo and example-robot-data.  Without
them the tests are skipped locally, but fail under ``CI=true``: CI installs the
``engines`` extra, so a missing engine there is a broken set-up, not a reason
to pass quietly.
"""

from __future__ import annotations

import importlib.util
import os

import pytest
from hypothesis import settings

from mtr_dyn.engines.base import ENGINES

ON_CI = os.environ.get("CI", "").lower() == "true"

settings.register_profile("dev", max_examples=30, deadline=None)
settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if ON_CI else "dev"))

#: Modules a test marked ``engines`` needs (import name): each engine's (its record's
#: first module) and example-robot-data's.
ENGINE_MODULES = (*(rec.modules[0] for rec in ENGINES), "example_robot_data")


def _missing_engines() -> list[str]:
    return [name for name in ENGINE_MODULES if importlib.util.find_spec(name) is None]


def pytest_runtest_setup(item: pytest.Item) -> None:
    if item.get_closest_marker("engines") is None:
        return
    missing = _missing_engines()
    if not missing:
        return
    reason = (
        f"needs {', '.join(missing)}: install the engines extra "
        "(pip install -e '.[engines]', or run `make test`)"
    )
    if ON_CI:
        pytest.fail(f"CI=true but {reason}", pytrace=False)
    pytest.skip(reason)
