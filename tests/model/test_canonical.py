"""The canonical form of a Robot: exact round trip, and a hash that follows the
dynamics, not the file's text."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers.kernel_cases import random_tree
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.errors import ModelError
from mtr_dyn.io.urdf import robot_from_urdf_text
from mtr_dyn.model.canonical import (
    canonical_model,
    canonical_text,
    dynamics_sha256,
    robot_from_canonical,
)

ARM = """<robot name="arm">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
    {visual}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 {z}"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
</robot>"""


def _arm(z: str = "0.2", visual: str = "") -> object:
    return robot_from_urdf_text(ARM.format(z=z, visual=visual))


@given(st.integers(0, 2**32 - 1), st.booleans())
def test_round_trip_is_exact(seed: int, floating: bool) -> None:
    """Reading the canonical form back gives the same model, bit for bit, through JSON."""
    robot = random_tree(seed, floating=floating)
    doc = json.loads(json.dumps(canonical_model(robot), allow_nan=False))
    back = robot_from_canonical(doc, name=robot.name)
    assert canonical_text(back) == canonical_text(robot)
    moving = slice(0 if floating else 1, None)  # a fixed base's inertia is not kept
    assert back.bodies[0].mass == (robot.bodies[0].mass if floating else 0.0)
    for b0, b1 in zip(robot.bodies[moving], back.bodies[moving], strict=True):
        assert b0.mass == b1.mass
        assert np.array_equal(b0.inertia, b1.inertia) and np.array_equal(b0.com, b1.com)
    for j0, j1 in zip(robot.joints, back.joints, strict=True):
        assert np.array_equal(j0.placement, j1.placement) and np.array_equal(j0.axis, j1.axis)


def test_hash_ignores_formatting_comments_and_visuals() -> None:
    """Another spelling of the same numbers, a comment, a visual: the same hash."""
    plain = dynamics_sha256(_arm("0.2"))
    assert dynamics_sha256(_arm("2e-1")) == plain
    assert dynamics_sha256(_arm("0.20000", "<!-- a comment -->")) == plain
    visual = '<visual><geometry><box size="1 2 3"/></geometry></visual>'
    assert dynamics_sha256(_arm("0.2", visual)) == plain


def test_hash_follows_every_dynamic_edit() -> None:
    """A moved origin, another mass, a limit: each a new hash."""
    plain = dynamics_sha256(_arm())
    assert dynamics_sha256(_arm("0.205")) != plain
    heavier = robot_from_urdf_text(ARM.format(z="0.2", visual="").replace("1.5", "2.25"))
    assert dynamics_sha256(heavier) != plain
    wider = robot_from_urdf_text(ARM.format(z="0.2", visual="").replace('upper="1"',
                                                                        'upper="1.5"'))
    assert dynamics_sha256(wider) != plain


def test_a_fixed_base_inertia_is_not_dynamics() -> None:
    """The base of a fixed-base robot never moves: its mass changes no hash."""
    robot = random_tree(2)
    bodies = list(robot.bodies)
    bodies[0] = type(bodies[0])("b0", 99.0, [1.0, 2.0, 3.0], 5 * np.eye(3))
    assert dynamics_sha256(robot.replace(bodies=tuple(bodies))) == dynamics_sha256(robot)
    floating = random_tree(2, floating=True)
    assert dynamics_sha256(floating.replace(bodies=tuple(bodies))) != dynamics_sha256(floating)


def test_infinite_limits_and_negative_zero_are_json() -> None:
    """JSON has no inf: it is the string "inf"; -0.0 is written 0.0 (the same zero)."""
    robot = random_tree(0)
    doc = canonical_model(robot)
    assert doc["joints"][0]["upper"] == "inf" and doc["joints"][0]["lower"] == "-inf"
    text = canonical_text(robot)
    assert "Infinity" not in text and "-0.0," not in text
    assert dynamics_sha256(robot.replace(name="other", source="x.urdf")) == dynamics_sha256(robot)


def test_bad_data_is_named() -> None:
    doc = canonical_model(random_tree(1))
    doc["joints"][2]["axis"] = [1, 0]
    with pytest.raises(ModelError, match=r"model\.joints\[2\]\.axis"):
        robot_from_canonical(doc, file="refs/tree.json")
    doc = canonical_model(random_tree(1))
    del doc["bodies"][3]["mass"]
    with pytest.raises(ModelError, match=r"model\.bodies\[3\]\.mass is missing"):
        robot_from_canonical(doc)
    with pytest.raises(ModelError, match="model.version"):
        robot_from_canonical({**doc, "version": 99})
