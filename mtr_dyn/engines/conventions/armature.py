"""Armature (reflected rotor inertia) of each joint, from an SRDF's rotor parameters."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np


def armature_from_rotor(rotor_inertia: float, gear_ratio: float) -> float:
    """Reflected rotor inertia ``I_rotor n²`` added to the joint's diagonal entry of M.

    A rotor spinning at ``n q̇`` stores ``½ I_rotor n² q̇²``; both engines add the
    armature to ``M[i, i]`` (Pinocchio ``model.armature``, MuJoCo ``dof_armature``).
    """
    return float(rotor_inertia) * float(gear_ratio) ** 2


def armature_from_srdf(srdf_path: str | Path, joint_names: Sequence[str]) -> np.ndarray:
    """Armature per joint (in ``joint_names`` order) from an SRDF's ``<rotor_params>``.

    ``mass`` is the rotor inertia (Pinocchio's ``loadRotorParameters`` reads it so);
    joints without rotor parameters get 0. The one SRDF parser of the project is
    :func:`mtr_dyn.io.registry.srdf_armature`; this gives its result as an array.
    """
    from mtr_dyn.io.srdf import srdf_armature

    arm = srdf_armature(srdf_path, list(joint_names))
    return np.array([arm[n] for n in joint_names], dtype=float)


__all__ = [
    "armature_from_rotor",
    "armature_from_srdf",
]
