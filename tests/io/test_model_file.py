"""One model file, any format: the suffix rule and load_model against the two readers."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import mtr_dyn
from mtr_dyn.io import textbook
from mtr_dyn.io.model_file import load_model, model_format

DATA = Path(__file__).resolve().parents[1] / "data"
MJCF = DATA / "mjcf" / "defaults.xml"


@pytest.mark.parametrize(
    ("name", "fmt"),
    [
        ("arm.urdf", "urdf"),
        ("arm.URDF", "urdf"),
        ("arm", "urdf"),
        ("arm.urdf.xacro.out", "urdf"),
        ("arm.xml", "mjcf"),
        ("arm.XML", "mjcf"),
        ("arm.mjcf", "mjcf"),
        ("cassie.sdf", "sdf"),
    ],
)
def test_the_suffix_decides(name: str, fmt: str) -> None:
    assert model_format(name) == fmt


def _same(a: mtr_dyn.Robot, b: mtr_dyn.Robot) -> None:
    assert a.joint_names == b.joint_names and a.nq == b.nq and a.nv == b.nv
    q = mtr_dyn.random_configuration(a, np.random.default_rng(1))
    assert np.array_equal(mtr_dyn.mass_matrix(a, q), mtr_dyn.mass_matrix(b, q))
    assert np.array_equal(mtr_dyn.gravity_vector(a, q), mtr_dyn.gravity_vector(b, q))


def test_a_urdf_goes_to_the_urdf_reader(tmp_path: Path) -> None:
    urdf = tmp_path / "puma.urdf"
    urdf.write_text(mtr_dyn.to_urdf(textbook.puma560()))
    _same(load_model(urdf), mtr_dyn.load_urdf(urdf))
    _same(load_model(urdf, True), mtr_dyn.load_urdf(urdf, True))
    assert load_model(urdf, True).floating_base and not load_model(urdf).floating_base


def test_an_mjcf_goes_to_the_mjcf_reader() -> None:
    _same(load_model(MJCF), mtr_dyn.load_mjcf(MJCF))


def test_an_mjcf_copy_with_the_other_suffix_is_read_the_same(tmp_path: Path) -> None:
    copy = tmp_path / "model.mjcf"
    shutil.copy(MJCF, copy)
    _same(load_model(copy), mtr_dyn.load_mjcf(MJCF))


def test_sdf_is_refused_naming_the_file(tmp_path: Path) -> None:
    sdf = tmp_path / "cassie.sdf"
    sdf.write_text("<sdf version='1.7'/>")
    with pytest.raises(mtr_dyn.ModelError, match="not SDF") as err:
        load_model(sdf)
    assert err.value.file == str(sdf)


def test_urdf_options_with_an_mjcf_file_are_refused() -> None:
    with pytest.raises(mtr_dyn.ModelError, match="floating_base applies to URDF") as err:
        load_model(MJCF, floating_base=True)
    assert err.value.file == str(MJCF)
    with pytest.raises(mtr_dyn.ModelError, match="armature applies to URDF"):
        load_model(MJCF, armature={"j": 0.1})


def test_load_model_is_public() -> None:
    assert mtr_dyn.load_model is load_model and "load_model" in mtr_dyn.__all__
