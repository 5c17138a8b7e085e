"""validation/references/schema.py: a shipped reference file validates unchanged after a
JSON round trip; one edit of its structure is refused with the key it broke."""

from __future__ import annotations

import copy
import json

import pytest
from helpers.paths import ROOT

from mtr_dyn.validation.references.schema import (
    FORMAT,
    NotAReferenceError,
    ReferenceFileError,
    load_json,
    validate_reference,
)

SHIPPED = ROOT / "references" / "double_pendulum_continuous.json"


@pytest.fixture(scope="module")
def doc() -> dict:
    return load_json(SHIPPED)


def test_a_shipped_file_round_trips(doc, tmp_path) -> None:
    assert doc["format"] == FORMAT
    path = tmp_path / SHIPPED.name
    path.write_text(json.dumps(doc))
    again = load_json(path)
    assert validate_reference(again, path) == doc


def _broken(doc: dict, edit) -> dict:
    d = copy.deepcopy(doc)
    edit(d)
    return d


@pytest.mark.parametrize(("edit", "key"), [
    (lambda d: d["layout"].__setitem__("nv", d["layout"]["nq"] + 1), "layout.nq"),
    (lambda d: d["states"]["q"][0].pop(), "states.q"),
    (lambda d: d["values"]["pinocchio"].pop("gravity"), "values.pinocchio.gravity"),
    (lambda d: d["values"]["pinocchio"].__setitem__("coriolis", []), "values.pinocchio.coriolis"),
    (lambda d: d["layout"].__setitem__("floating_base", "no"), "floating_base"),
])
def test_one_edit_is_refused_naming_its_key(doc, edit, key) -> None:
    with pytest.raises(ReferenceFileError, match=key.replace(".", r"\.")):
        validate_reference(_broken(doc, edit), SHIPPED)


def test_the_file_name_must_be_the_robots(doc, tmp_path) -> None:
    with pytest.raises(ReferenceFileError, match="file is named other.json"):
        validate_reference(doc, tmp_path / "other.json")


def test_not_a_reference_file(tmp_path) -> None:
    p = tmp_path / "x.json"
    for text in ("[1, 2]", '{"format": 99}', "{not json"):
        p.write_text(text)
        with pytest.raises(NotAReferenceError):
            load_json(p)
    with pytest.raises(NotAReferenceError, match="format"):
        validate_reference({"robot": "x"}, p)


@pytest.mark.parametrize("fmt", [1, 2, 3])
def test_load_json_reads_every_format_written(tmp_path, fmt) -> None:
    """Format 1 (the standard robots), 2 and 3 (any model: before and with the dynamics
    hash); another number is not a reference file this version reads."""
    path = tmp_path / "r.json"
    path.write_text(json.dumps({"format": fmt}))
    assert load_json(path)["format"] == fmt
    path.write_text(json.dumps({"format": 4}))
    with pytest.raises(NotAReferenceError, match="format"):
        load_json(path)
