"""One model file, any format: which reader a path goes to, and :func:`load_model`.

The rule, in one place (the check, the references and the command line all ask it):
a ``.xml`` or ``.mjcf`` file is MJCF (MuJoCo's own suffixes), a ``.sdf`` file is SDF
(which only Drake reads, so our side refuses it by name), anything else is URDF (URDF
files come as ``.urdf``, ``.urdf.xacro`` output, ``.xacro.urdf`` or without a suffix).
The suffix decides, never the content: a reader that sniffed the root element would
accept a file that an engine, told by the same suffix, reads as another format.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Literal

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mjcf.reader import load_mjcf
from mtr_dyn.io.urdf import load_urdf
from mtr_dyn.model.robot import Robot

#: The suffixes of an MJCF file (lower case): MuJoCo's ``mj_loadXML`` files.
MJCF_SUFFIXES = (".xml", ".mjcf")
#: The suffix of an SDF file: read by Drake only.
SDF_SUFFIXES = (".sdf",)

ModelFormat = Literal["urdf", "mjcf", "sdf"]


def model_format(path: str | os.PathLike[str]) -> ModelFormat:
    """The format of a model file, by its suffix (case-insensitive): ``"mjcf"`` for
    ``.xml``/``.mjcf``, ``"sdf"`` for ``.sdf``, ``"urdf"`` for anything else."""
    suffix = Path(path).suffix.lower()
    if suffix in MJCF_SUFFIXES:
        return "mjcf"
    if suffix in SDF_SUFFIXES:
        return "sdf"
    return "urdf"


def load_model(
    path: str | os.PathLike[str],
    floating_base: bool = False,
    *,
    armature: Mapping[str, float] | None = None,
) -> Robot:
    """Load a URDF or MJCF file into a :class:`Robot`, the reader chosen by
    :func:`model_format`.

    Args:
        path: the model file.
        floating_base: URDF only: give the root link a free 6-dof joint (an MJCF model
            says so itself, with ``<freejoint>``).
        armature: URDF only: rotor inertia (kg m²) per joint name (MJCF has ``armature``).

    Raises:
        ModelError: naming the file for an SDF file (mtr_dyn reads URDF and MJCF) or for
            URDF-only options given with an MJCF file; the readers' own errors otherwise.
    """
    fmt = model_format(path)
    if fmt == "sdf":
        raise ModelError("mtr_dyn reads URDF and MJCF, not SDF", file=str(path))
    if fmt == "mjcf":
        if floating_base or armature:
            option = "floating_base" if floating_base else "armature"
            raise ModelError(
                f"{option} applies to URDF files; an MJCF file declares it itself",
                file=str(path),
            )
        return load_mjcf(path)
    return load_urdf(path, floating_base, armature=armature)
