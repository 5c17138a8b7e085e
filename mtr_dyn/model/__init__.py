"""The model floor: the frozen :class:`Robot` (a forest of kinematic trees), inertia
tensors, rotations, configurations (neutral, random, integrate), reduced models, and the
input gate every public function uses (:mod:`~mtr_dyn.model.state`).

Imports only :mod:`mtr_dyn.errors` and :mod:`mtr_dyn.atomic` from below.
"""

from mtr_dyn.model.robot import Body, Finding, Frame, Joint, Mimic, Robot, transform

__all__ = ["Body", "Finding", "Frame", "Joint", "Mimic", "Robot", "transform"]
