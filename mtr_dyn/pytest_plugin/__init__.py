"""pytest plugin (entry point ``pytest11``): the cross-check of a user's robots as test
items.

``pytest --mtr-dyn-urdf robot.urdf`` adds one item per robot × quantity × pair, with
the id ``<robot>::<quantity>::<pair>`` (``panda::mass_matrix::mtr_dyn~pinocchio``), so
that ``-k``, ``-x`` and ``--junitxml`` work on them; ``--mtr-dyn-references DIR`` adds
one item ``refs::<file>`` per reference file (``<file>`` its stem; any format
``references update`` writes, verified by :func:`mtr_dyn.references.verify`, failing
with the drift report's lines). A failing item's message is the finding
in words. The fixture :func:`mtr_dyn_check` runs the check from a user's own test.

The plugin is loaded in every pytest run once mtr_dyn is installed: without an
``--mtr-dyn-*`` option it adds no item, and importing it imports no engine (the items
and the check live in :mod:`mtr_dyn.pytest_plugin.items`, imported only when used).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

#: Default ``--mtr-dyn-samples``: the CLI's default of ``mtr-dyn check``.
DEFAULT_SAMPLES = 10
#: Largest ``--mtr-dyn-samples``, the CLI's bound (``cli.MAX_SAMPLES``), repeated here
#: so that parsing the option imports nothing.
MAX_SAMPLES = 100_000


def _samples(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise pytest.UsageError(f"--mtr-dyn-samples: {text!r} is not an integer") from None
    if not 1 <= value <= MAX_SAMPLES:
        raise pytest.UsageError(f"--mtr-dyn-samples: {text!r} is not in [1, {MAX_SAMPLES:,}]")
    return value


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("mtr_dyn", "mtr_dyn: cross-check robot models as test items")
    group.addoption(
        "--mtr-dyn-urdf",
        action="append",
        default=[],
        metavar="PATH",
        help="cross-check this URDF: one item per quantity x pair (repeatable)",
    )
    group.addoption(
        "--mtr-dyn-mjcf",
        action="append",
        default=[],
        metavar="PATH",
        help="cross-check this MJCF file: one item per quantity x pair (repeatable)",
    )
    group.addoption(
        "--mtr-dyn-references",
        metavar="DIR",
        default=None,
        help="verify the frozen references in DIR: one item refs::<file stem> per file",
    )
    group.addoption(
        "--mtr-dyn-samples",
        type=_samples,
        default=DEFAULT_SAMPLES,
        metavar="N",
        help=f"states per robot (default {DEFAULT_SAMPLES})",
    )
    group.addoption(
        "--mtr-dyn-engines",
        default=None,
        metavar="LIST",
        help="reference engines to compare with mtr_dyn, comma-separated, from "
        "pinocchio,mujoco,drake,idyntree (default: all installed)",
    )
    group.addoption(
        "--mtr-dyn-floating-base",
        action="store_true",
        default=False,
        help="give the --mtr-dyn-urdf robots a free-flyer root joint",
    )


def _wanted(config: pytest.Config) -> bool:
    """Whether any option asks for items (else the plugin does nothing)."""
    return bool(
        config.getoption("mtr_dyn_urdf")
        or config.getoption("mtr_dyn_mjcf")
        or config.getoption("mtr_dyn_references")
    )


def pytest_configure(config: pytest.Config) -> None:
    """Checks the engine names up front, as the CLI does (a bad name is a usage error)."""
    text = config.getoption("mtr_dyn_engines")
    if text is None:
        return
    from mtr_dyn.validation.engine_selection import select_engines

    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise pytest.UsageError(f"--mtr-dyn-engines: an empty name in {text!r}")
    try:
        select_engines(names)
    except ValueError as exc:
        raise pytest.UsageError(f"--mtr-dyn-engines: {exc}") from None


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(
    session: pytest.Session, config: pytest.Config, items: list[pytest.Item]
) -> None:
    """Appends the robot and reference items; first, so that ``-k``/``-m`` deselect
    among them like among any test."""
    if not _wanted(config):
        return
    from mtr_dyn.pytest_plugin.items import collect_items

    items.extend(collect_items(session, config))


@pytest.fixture
def mtr_dyn_check() -> Callable[..., Any]:
    """``mtr_dyn_check(urdf=None, mjcf=None, samples=10, engines=None, seed=0,
    floating_base=False)``: runs the cross-check on the given files (a path or a list of
    paths each) and returns the results, one per robot."""
    from mtr_dyn.pytest_plugin.items import run_check

    return run_check
