"""validation/document.py: the results document's header: versions of what can change a
result, the engines block (selected only if asked and installed), the tolerances."""

from __future__ import annotations

import importlib.metadata as md
import json
import platform

import numpy as np

from mtr_dyn.validation.document import engines_block, results_document, versions
from mtr_dyn.validation.results import TOLERANCES


def test_versions_are_the_installed_ones() -> None:
    v = versions()
    assert v["python"] == platform.python_version() and v["numpy"] == np.__version__
    try:
        expected = md.version("pin")
    except md.PackageNotFoundError:
        expected = "not installed"
    assert v["pinocchio"] == expected


def test_engines_block_marks_only_the_selected_ones() -> None:
    block = engines_block(["pinocchio"])
    assert block["pinocchio"]["selected"] is True
    assert all(not e["selected"] for name, e in block.items() if name != "pinocchio")
    for e in block.values():
        # A version exactly when installed; a reason exactly when not.
        assert (e["version"] is not None) == e["installed"] == (e["message"] is None)


def test_results_document_is_json_and_lists_ours_first() -> None:
    doc = results_document([{"name": "arm"}], seed=3, samples=4, command="mtr-dyn check",
                           engines=["pinocchio"])
    again = json.loads(json.dumps(doc))
    assert again["robots"] == [{"name": "arm"}] and (again["seed"], again["samples"]) == (3, 4)
    assert again["implementations"][0] == "mtr_dyn"
    installed = doc["engines"]["pinocchio"]["installed"]
    assert again["implementations"] == (["mtr_dyn", "pinocchio"] if installed else ["mtr_dyn"])
    assert again["tolerances"] == dict(TOLERANCES)
    assert again["command"] == "mtr-dyn check"


def test_results_document_carries_the_defect_catalogue_of_its_rows() -> None:
    row = {"name": "bolt", "source": "example-robot-data", "findings": [
        {"kind": "drake_importer_changed", "body": "FL_FOOT",
         "detail": "Drake's parser changed mass: URDF 0. -> Drake 1.; inertia: ..."}]}
    doc = results_document([row], seed=0, samples=1)
    (d,) = doc["defects"]
    assert (d["id"], d["robots"], d["version"]) == (
        "drake-massless_link_mass", ["bolt"], doc["versions"]["drake"])
    assert results_document([{"name": "arm"}], seed=0, samples=1)["defects"] == []
