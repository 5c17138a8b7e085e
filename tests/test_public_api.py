"""The public API: every name in ``__all__`` exists, and the core imports no engine."""

from __future__ import annotations

import subprocess
import sys

import mtr_dyn


def test_every_name_in_all_exists() -> None:
    missing = [name for name in mtr_dyn.__all__ if not hasattr(mtr_dyn, name)]
    assert missing == []


def test_core_import_needs_no_engine() -> None:
    # A fresh interpreter: importing the package and computing D must not pull in
    # Pinocchio or MuJoCo (engines are imported lazily where they are used).
    code = (
        "import sys, mtr_dyn\n"
        "from mtr_dyn.io.textbook import planar_elbow\n"
        "r = planar_elbow()\n"
        "mtr_dyn.mass_matrix(r, [0.1, 0.2])\n"
        "bad = [m for m in ('pinocchio', 'mujoco', 'example_robot_data') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
