"""engines/_lazy.py: ``require`` imports an optional engine, or raises EngineUnavailable
(an ImportError and an MtrDynError) that says how to install it."""

from __future__ import annotations

import sys
import types

import pytest

from mtr_dyn.engines._lazy import EngineUnavailable, require
from mtr_dyn.errors import MtrDynError


def test_an_importable_module_is_returned() -> None:
    import json

    assert require("json") is json


def test_a_module_already_in_sys_modules_is_taken_from_there(monkeypatch) -> None:
    fake = types.ModuleType("mtr_dyn_test_fake_engine")
    monkeypatch.setitem(sys.modules, "mtr_dyn_test_fake_engine", fake)
    assert require("mtr_dyn_test_fake_engine") is fake


def test_a_missing_module_names_itself_its_distribution_and_the_extra(monkeypatch) -> None:
    # None in sys.modules makes the import fail as if the package were not installed.
    monkeypatch.setitem(sys.modules, "pydrake", None)
    with pytest.raises(EngineUnavailable) as info:
        require("pydrake")
    text = str(info.value)
    assert "'pydrake'" in text and "'drake'" in text and "mtr_dyn[engines]" in text
    assert isinstance(info.value, ImportError) and isinstance(info.value, MtrDynError)
    assert isinstance(info.value.__cause__, ImportError)


def test_an_unknown_module_is_its_own_distribution() -> None:
    with pytest.raises(EngineUnavailable, match="distribution 'no_such_engine_xyz'"):
        require("no_such_engine_xyz")
