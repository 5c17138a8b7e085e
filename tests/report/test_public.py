"""``mtr_dyn.report.public``: what of a document may be published. Every string
encodes as UTF-8 (lone surrogates escaped) and no absolute path names this machine."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.report.public import ERD_PREFIX, escape_surrogates, public, shorten_paths


def test_a_file_name_byte_that_is_not_utf8_is_escaped_as_the_byte() -> None:
    name = os.fsdecode(b"ro\xffbot.urdf")  # how Python shows the file name
    assert escape_surrogates(name) == "ro\\xffbot.urdf"


def test_a_surrogate_that_is_no_escaped_byte_is_escaped_as_a_code_point() -> None:
    assert escape_surrogates("a\ud800b") == "a\\ud800b"


@given(st.text())
def test_escaped_text_always_encodes_and_plain_text_is_unchanged(text: str) -> None:
    out = escape_surrogates(text)
    out.encode("utf-8")  # must not raise
    if not any(0xD800 <= ord(c) <= 0xDFFF for c in text):
        assert out == text


def test_example_robot_data_paths_are_relative_to_the_package() -> None:
    text = "loaded /opt/venv/share/example-robot-data/robots/panda_description/urdf/panda.urdf"
    assert shorten_paths(text, []) == (
        f"loaded {ERD_PREFIX}robots/panda_description/urdf/panda.urdf"
    )


def test_site_packages_paths_lose_their_prefix() -> None:
    text = "'/usr/lib/python3/dist-packages/pinocchio/x.py', /a/site-packages/mujoco/y.so"
    assert shorten_paths(text, []) == "'site-packages:pinocchio/x.py', site-packages:mujoco/y.so"


def test_given_prefixes_are_replaced_in_order() -> None:
    prefixes = [("/home/u/work/", ""), ("/home/u/", "~/")]
    text = "/home/u/work/arm.urdf and /home/u/other/b.urdf"
    assert shorten_paths(text, prefixes) == "arm.urdf and ~/other/b.urdf"


def test_the_current_folder_and_home_are_hidden(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    home = tmp_path / "home"
    work = home / "work"
    work.mkdir(parents=True)
    monkeypatch.setenv("HOME", str(home))
    monkeypatch.chdir(work)
    text = f"{work}/arm.urdf {home}/b.urdf"
    assert shorten_paths(text) == "arm.urdf ~/b.urdf"


def test_public_walks_keys_values_paths_and_bytes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    doc = {
        "robots": [
            {
                "urdf_path": tmp_path / "arm.urdf",
                "name": os.fsencode(os.fsdecode(b"r\xfe")),
                f"{tmp_path}/key": ("a\udcff", 3, None, 1.5),
            }
        ],
        7: True,
    }
    out = public(doc)
    assert out == {
        "robots": [{"urdf_path": "arm.urdf", "name": "r\\xfe", "key": ["a\\xff", 3, None, 1.5]}],
        7: True,
    }
    json.dumps(out).encode("utf-8")
    assert doc["robots"][0]["urdf_path"] == tmp_path / "arm.urdf"  # a copy, not in place
