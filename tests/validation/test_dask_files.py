"""validation/dask_files.py: the worker plugin writes each shipped file where it is
absent, leaves an identical one alone, refuses a different one, and removes only what
it wrote."""

from __future__ import annotations

import pytest

pytest.importorskip("distributed")

from mtr_dyn.errors import MtrDynError  # noqa: E402
from mtr_dyn.validation.dask_files import ShippedFiles  # noqa: E402


def test_absent_files_are_written_and_removed_at_teardown(tmp_path) -> None:
    a, b = tmp_path / "sub" / "a.urdf", tmp_path / "b.urdf"
    plugin = ShippedFiles({str(a): b"<robot/>", str(b): b"xyz"})
    plugin.setup()
    assert a.read_bytes() == b"<robot/>" and b.read_bytes() == b"xyz"
    assert not list(tmp_path.rglob(".*.part"))  # no partial file left
    plugin.teardown()
    assert not a.exists() and not b.exists()
    assert plugin.written == []


def test_an_identical_file_is_kept_and_not_removed(tmp_path) -> None:
    p = tmp_path / "arm.urdf"
    p.write_bytes(b"same")
    plugin = ShippedFiles({str(p): b"same"})
    plugin.setup()
    plugin.teardown()
    assert p.read_bytes() == b"same"


def test_a_different_file_at_the_path_is_refused(tmp_path) -> None:
    p = tmp_path / "arm.urdf"
    p.write_bytes(b"theirs")
    with pytest.raises(MtrDynError, match="different file"):
        ShippedFiles({str(p): b"ours"}).setup()
    assert p.read_bytes() == b"theirs"
