"""``mtr_dyn.io.mjcf.schema.check_attributes``: an attribute MuJoCo does not define for
an element the reader interprets is an error naming it (a typo must not drop a value);
defaults take the element's attributes but ``name`` and ``class``."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mjcf.schema import ATTRIBUTES, DEFAULTABLE, check_attributes


def test_known_attributes_pass_and_a_typo_is_named() -> None:
    check_attributes(ET.Element("joint", {"name": "j", "armature": "0.1"}), "m.xml", "w")
    with pytest.raises(ModelError) as info:
        check_attributes(ET.Element("joint", {"armture": "0.1"}), "m.xml", "<joint name='j'>")
    text = str(info.value)
    assert "'armture'" in text and "armature" in text and "m.xml" in text


def test_defaults_refuse_name_and_class() -> None:
    check_attributes(ET.Element("geom", {"density": "5"}), "m.xml", "d", in_default=True)
    for attr in ("name", "class"):
        with pytest.raises(ModelError, match=repr(attr)):
            check_attributes(ET.Element("geom", {attr: "x"}), "m.xml", "d", in_default=True)


def test_elements_outside_the_schema_are_not_checked() -> None:
    assert "light" not in ATTRIBUTES
    check_attributes(ET.Element("light", {"anything": "1"}), "m.xml", "w")


def test_the_schema_covers_what_the_reader_reads() -> None:
    for tag in ("body", "joint", "geom", "inertial", "site", "frame", "compiler", *DEFAULTABLE):
        assert tag in ATTRIBUTES, tag
    for tag in ("body", "geom", "site", "frame"):
        assert {"pos", "quat", "euler", "axisangle", "xyaxes", "zaxis"} <= ATTRIBUTES[tag], tag
