"""Kinematics, the lecture's REMINDERs 1-8: forward kinematics, the geometric Jacobian by
columns, singularities and manipulability, pseudo-inverses, resolved-motion rate control
and statics (``τ = Jᵀ F`` and the static force recursion). Imports only :mod:`mtr_dyn.model`.
"""

from mtr_dyn.kinematics.forward import (
    Kinematics,
    com_positions,
    forward_kinematics,
    forward_kinematics_batch,
    frame_pose_batch,
    link_pose,
)

__all__ = [
    "Kinematics",
    "com_positions",
    "forward_kinematics",
    "forward_kinematics_batch",
    "frame_pose_batch",
    "link_pose",
]
