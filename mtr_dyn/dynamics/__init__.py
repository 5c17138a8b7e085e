"""Dynamics: Euler-Lagrange D(q), C(q, q̇) by Christoffel symbols and g(q)
(:mod:`~mtr_dyn.dynamics.euler_lagrange`), D by composite bodies, recursive
Newton-Euler, exact derivatives, ∂²D, and every term at once (:mod:`~mtr_dyn.dynamics.terms`).
The compiled and batched arrangements of the same formulas are in :mod:`mtr_dyn.dynamics.fast`.
"""

from mtr_dyn.dynamics.euler_lagrange import (
    bias_forces,
    christoffel,
    coriolis_forces,
    coriolis_matrix,
    coriolis_matrix_tensor,
    forward_dynamics,
    gravity_vector,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    mass_matrix_derivatives,
    mass_matrix_rate,
    potential_energy,
)

__all__ = [
    "bias_forces",
    "christoffel",
    "coriolis_forces",
    "coriolis_matrix",
    "coriolis_matrix_tensor",
    "forward_dynamics",
    "gravity_vector",
    "inverse_dynamics",
    "kinetic_energy",
    "mass_matrix",
    "mass_matrix_derivatives",
    "mass_matrix_rate",
    "potential_energy",
]
