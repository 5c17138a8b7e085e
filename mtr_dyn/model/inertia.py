"""Inertia tensors: primitives from their integrals, frame changes, sums, validity.

All tensors are (3, 3) in kg m², about the centre of mass unless a function says
otherwise. Lecture: "Calculating Inertia Tensor in Fixed Frame", "Moving Inertia
Tensor Between Frames" (``𝓘 = R I Rᵀ``).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import StateError
from mtr_dyn.model.robot import Finding

Array = NDArray[np.float64]

# Relative tolerance of the validity checks: inertias read from text carry about 6
# significant digits, so a principal-moment sum that misses by less than this
# fraction of the largest moment is a rounding artefact, not a broken body.
INERTIA_CHECK_RTOL = 1e-9
# A radius of gyration below a micrometre is a point mass at the scale of any robot part
# (the smallest, a screw, is millimetres): principal moments within m·(1 µm)² of each
# other are equal, so a point mass's round-off (-1.4e-20 kg m² on an iCub ankle, after
# the rotation of its <inertia>) is no broken triangle inequality.
POINT_MASS_GYRATION = 1e-6


def box_inertia(mass: float, a: float, b: float, c: float) -> Array:
    """Uniform box with sides a, b, c (m) along x, y, z about its centre.

    ``I_xx = ρ abc (b² + c²)/12 = m (b² + c²)/12`` and cyclically (the lecture's
    "Example (Uniform Solid)").
    """
    mass, a, b, c = _reals(mass=mass, a=a, b=b, c=c)
    return (mass / 12.0) * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


def cylinder_inertia(mass: float, radius: float, length: float) -> Array:
    """Solid cylinder along z: ``I_zz = m r²/2``, ``I_xx = I_yy = m (3 r² + h²)/12``."""
    mass, radius, length = _reals(mass=mass, radius=radius, length=length)
    ixx = mass * (3 * radius**2 + length**2) / 12.0
    return np.diag([ixx, ixx, mass * radius**2 / 2.0])


def sphere_inertia(mass: float, radius: float) -> Array:
    """Solid sphere: ``I = (2/5) m r² E``."""
    mass, radius = _reals(mass=mass, radius=radius)
    return np.eye(3) * (0.4 * mass * radius**2)


def rotate_inertia(R_ab: Array, I_b: Array) -> Array:
    """Tensor in frame b to frame a: ``I_a = R_ab I_b R_abᵀ``."""
    R_ab, I_b = _matrices(R_ab=R_ab, I_b=I_b)
    return R_ab @ I_b @ R_ab.T


def parallel_axis(mass: float, I_com: Array, d: Array) -> Array:
    """Inertia about a point displaced by ``-d`` from the com: ``I + m (|d|² E − d dᵀ)``.

    ``d`` is the vector from the new reference point to the centre of mass, in the
    tensor's axes.
    """
    from mtr_dyn.model.state import real_array, real_scalar

    mass = real_scalar(mass, "mass")
    (I_com,) = _matrices(I_com=I_com)
    d = real_array(d, "d")
    if d.shape != (3,):
        raise StateError(f"d has shape {d.shape}; expected (3,)")
    return _shift(mass, I_com, d)


def _shift(mass: float, I_com: Array, d: Array) -> Array:
    return I_com + mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))


def _reals(**values: object) -> list[float]:
    """Each argument as a finite real number (complex, text, NaN: StateError naming it)."""
    from mtr_dyn.model.state import real_scalar

    return [real_scalar(v, k) for k, v in values.items()]


def _matrices(**values: object) -> list[Array]:
    """Each argument as a finite real (3, 3) matrix (StateError naming it otherwise)."""
    from mtr_dyn.model.state import real_array

    out = []
    for k, v in values.items():
        arr = real_array(v, k)
        if arr.shape != (3, 3):
            raise StateError(f"{k} has shape {arr.shape}; expected (3, 3)")
        out.append(arr)
    return out


def combine(parts: Iterable[tuple[float, Array, Array]]) -> tuple[float, Array, Array]:
    """Sum of rigid parts ``(mass, com, I_about_com)``, all in one frame.

    Returns the total mass, the common centre of mass and the inertia about it. A
    massless sum has com 0 and the plain sum of the tensors (which may be nonzero:
    URDF allows rotational inertia with zero mass).
    """
    parts = list(parts)
    mass = float(sum(m for m, _, _ in parts))
    if mass > 0.0:
        com = sum(m * np.asarray(c, dtype=float) for m, c, _ in parts) / mass
    else:
        com = np.zeros(3)
    inertia = np.zeros((3, 3))
    for m, c, I in parts:
        # The unchecked form: callers (the URDF reader) detect overflow of the sum.
        inertia = inertia + _shift(m, np.asarray(I, dtype=float), np.asarray(c) - com)
    return mass, np.asarray(com, dtype=float), inertia


def inertia_findings(name: str, mass: float, inertia: Array) -> list[Finding]:
    """Physical-validity findings for one body (empty when valid).

    Checks: mass > 0; tensor symmetric; positive definite; the triangle inequality
    of the principal moments ``I_a + I_b >= I_c`` (any rigid mass distribution has
    it, since ``I_a + I_b − I_c = 2 ∫ r_c² dm >= 0``).
    """
    out: list[Finding] = []
    if not mass > 0.0:
        out.append(Finding("nonpositive_mass", name, f"mass {mass!r} kg is not > 0"))
    inertia = np.asarray(inertia, dtype=float)
    if not np.all(np.isfinite(inertia)):
        out.append(Finding("non_finite_inertia", name, "the inertia tensor is not finite"))
        return out
    # Every check is relative: work on I / max|I| (eigvalsh fails to converge on
    # entries near 1e308), and give the moments back in kg m².
    scale = float(np.max(np.abs(inertia)))
    if scale == 0.0:
        scale = 1.0
    unit = inertia / scale
    asym = float(np.max(np.abs(unit - unit.T)))
    if asym > INERTIA_CHECK_RTOL:
        out.append(Finding("asymmetric_inertia", name, f"|I - Iᵀ|max = {asym * scale:.3g} kg m²"))
    unit_moments = np.linalg.eigvalsh((unit + unit.T) / 2.0)
    moments = unit_moments * scale
    tol = INERTIA_CHECK_RTOL * max(float(np.max(np.abs(unit_moments))), 1e-300)
    if np.any(unit_moments <= tol) and mass > 0.0:
        out.append(
            Finding(
                "inertia_not_positive_definite",
                name,
                f"principal moments {np.array2string(moments, precision=6)} kg m² are not all > 0",
            )
        )
    a, b, c = np.sort(unit_moments)
    point = max(mass, 0.0) * POINT_MASS_GYRATION**2 / scale  # the floor, in units of I
    if a + b < c - max(tol, point):
        sa, sb, sc = np.sort(moments)
        out.append(
            Finding(
                "inertia_triangle_inequality",
                name,
                f"principal moments {sa:.6g} + {sb:.6g} < {sc:.6g} kg m² "
                "(no rigid body has such a tensor)",
            )
        )
    return out
