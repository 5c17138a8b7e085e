"""Inertia tensors against the lecture's definitions, integrated numerically here.

Lecture, "Calculating Inertia Tensor in Fixed Frame":
``I_xx = ∫ (y² + z²) ρ dV`` (and cyclically), ``I_xy = −∫ x y ρ dV`` (and so on),
i.e. ``I = ∫ (|r|² E − r rᵀ) ρ dV``. The quadratures below evaluate exactly that
integrand at nodes; they never use the closed forms under test.

Quadrature error. The integrand is a polynomial of degree 2 in Cartesian
coordinates. Gauss-Legendre with n nodes is exact for degree ≤ 2n − 1, and the
trapezoid rule with N equal steps over a period is exact for trigonometric
polynomials of degree < N. So every quadrature here is exact in exact arithmetic
and the comparison only sees round-off: a weighted sum of ~10³ nodes of O(1)
terms, relative error ≲ 10³ eps, hence ``QUADRATURE_RTOL``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.tolerances import EPS, rel_err
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.errors import StateError
from mtr_dyn.model.inertia import (
    box_inertia,
    combine,
    cylinder_inertia,
    inertia_findings,
    parallel_axis,
    rotate_inertia,
    sphere_inertia,
)
from mtr_dyn.model.rotations import matrix_from_rpy

# Exact quadratures (see the module docstring): only the round-off of summing
# ≲ 10³ weighted nodes remains, relative Frobenius error ≲ 10³ eps.
QUADRATURE_RTOL = 1e3 * EPS
# Gauss nodes per axis (exact to degree 5 ≥ 2) and trapezoid steps in angle
# (exact to trigonometric degree 7 ≥ 2, the degree of cos², sin cos).
GAUSS_NODES = 3
ANGLE_STEPS = 8


def bounded(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def tensor_of_points(points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """``Σ w (|r|² E − r rᵀ)``: the lecture's integrand summed at quadrature nodes."""
    r2 = np.einsum("ni,ni->n", points, points)
    return np.einsum("n,ij->ij", weights * r2, np.eye(3)) - np.einsum(
        "n,ni,nj->ij", weights, points, points
    )


def gauss(lo: float, hi: float, n: int = GAUSS_NODES) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    half = (hi - lo) / 2.0
    return lo + half * (x + 1.0), half * w


def box_nodes(a: float, b: float, c: float) -> tuple[np.ndarray, np.ndarray]:
    """Tensor-product Gauss nodes (N, 3) and volume weights over the centred box."""
    (x, wx), (y, wy), (z, wz) = gauss(-a / 2, a / 2), gauss(-b / 2, b / 2), gauss(-c / 2, c / 2)
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    W = np.einsum("i,j,k->ijk", wx, wy, wz)
    return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1), W.ravel()


def box_integral(mass: float, a: float, b: float, c: float) -> np.ndarray:
    pts, w = box_nodes(a, b, c)
    return tensor_of_points(pts, w * mass / (a * b * c))


def cylinder_integral(mass: float, radius: float, length: float) -> np.ndarray:
    """Polar coordinates: dV = r dr dθ dz; r, z by Gauss, θ by the periodic trapezoid rule."""
    r, wr = gauss(0.0, radius)
    z, wz = gauss(-length / 2, length / 2)
    th = 2 * np.pi * np.arange(ANGLE_STEPS) / ANGLE_STEPS
    wth = np.full(ANGLE_STEPS, 2 * np.pi / ANGLE_STEPS)
    R, TH, Z = np.meshgrid(r, th, z, indexing="ij")
    W = np.einsum("i,j,k->ijk", wr * r, wth, wz)  # the r of dV = r dr dθ dz
    pts = np.stack([(R * np.cos(TH)).ravel(), (R * np.sin(TH)).ravel(), Z.ravel()], axis=1)
    rho = mass / (np.pi * radius**2 * length)
    return tensor_of_points(pts, W.ravel() * rho)


def sphere_integral(mass: float, radius: float) -> np.ndarray:
    """Spherical coordinates with u = cos φ: dV = r² dr du dθ; r, u Gauss, θ trapezoid."""
    r, wr = gauss(0.0, radius)
    u, wu = gauss(-1.0, 1.0)
    th = 2 * np.pi * np.arange(ANGLE_STEPS) / ANGLE_STEPS
    wth = np.full(ANGLE_STEPS, 2 * np.pi / ANGLE_STEPS)
    Rr, U, TH = np.meshgrid(r, u, th, indexing="ij")
    W = np.einsum("i,j,k->ijk", wr * r**2, wu, wth)
    s = np.sqrt(1.0 - U**2)
    pts = np.stack(
        [(Rr * s * np.cos(TH)).ravel(), (Rr * s * np.sin(TH)).ravel(), (Rr * U).ravel()], axis=1
    )
    rho = mass / (4.0 / 3.0 * np.pi * radius**3)
    return tensor_of_points(pts, W.ravel() * rho)


masses = bounded(1e-3, 1e3)
sides = bounded(1e-2, 2.0)


def test_quadrature_reproduces_the_lecture_example() -> None:
    # The lecture's "Example (Uniform Solid)": I_xx = ρ abc (b² + c²)/12, by hand.
    a, b, c, rho = 0.3, 0.5, 0.7, 2.0
    expected_ixx = rho * a * b * c * (b * b + c * c) / 12.0
    got = box_integral(rho * a * b * c, a, b, c)
    assert got[0, 0] == pytest.approx(expected_ixx, rel=QUADRATURE_RTOL, abs=0.0)


@given(masses, sides, sides, sides)
def test_box_inertia_is_the_integral(m: float, a: float, b: float, c: float) -> None:
    assert rel_err(box_inertia(m, a, b, c), box_integral(m, a, b, c)) <= QUADRATURE_RTOL


@given(masses, sides, sides)
def test_cylinder_inertia_is_the_integral(m: float, r: float, h: float) -> None:
    assert rel_err(cylinder_inertia(m, r, h), cylinder_integral(m, r, h)) <= QUADRATURE_RTOL


@given(masses, sides)
def test_sphere_inertia_is_the_integral(m: float, r: float) -> None:
    assert rel_err(sphere_inertia(m, r), sphere_integral(m, r)) <= QUADRATURE_RTOL


angles = st.tuples(*(bounded(-math.pi, math.pi) for _ in range(3)))
offsets = st.tuples(*(bounded(-2.0, 2.0) for _ in range(3)))


@given(masses, sides, sides, sides, angles)
def test_rotate_inertia_is_the_integral_of_the_rotated_body(
    m: float, a: float, b: float, c: float, rpy: tuple[float, float, float]
) -> None:
    # Lecture "Moving Inertia Tensor Between Frames": 𝓘 = R I Rᵀ. Integrate the
    # rotated box directly: every node r_b moves to R r_b.
    R = matrix_from_rpy(np.array(rpy))
    pts, w = box_nodes(a, b, c)
    direct = tensor_of_points(pts @ R.T, w * m / (a * b * c))
    assert rel_err(rotate_inertia(R, box_inertia(m, a, b, c)), direct) <= QUADRATURE_RTOL


@given(masses, sides, sides, sides, angles, offsets)
def test_parallel_axis_is_the_integral_about_a_shifted_point(
    m: float,
    a: float,
    b: float,
    c: float,
    rpy: tuple[float, float, float],
    d: tuple[float, float, float],
) -> None:
    # A rotated box (so the tensor is full) whose com sits at d from the new
    # reference point: every node is at d + R r_b seen from that point.
    R = matrix_from_rpy(np.array(rpy))
    pts, w = box_nodes(a, b, c)
    about_point = tensor_of_points(pts @ R.T + np.array(d), w * m / (a * b * c))
    got = parallel_axis(m, rotate_inertia(R, box_inertia(m, a, b, c)), np.array(d))
    # Round-off is relative to the largest addend m (|d|² + side²), as in the sum.
    floor = m * (float(np.dot(d, d)) + a * a + b * b + c * c)
    assert rel_err(got, about_point, floor) <= QUADRATURE_RTOL


@given(masses, sides, sides, sides)
def test_two_boxes_combine_into_one_of_double_length(
    m: float, a: float, b: float, c: float
) -> None:
    left = (m, np.array([-a / 2, 0.0, 0.0]), box_inertia(m, a, b, c))
    right = (m, np.array([a / 2, 0.0, 0.0]), box_inertia(m, a, b, c))
    mass, com, inertia = combine([left, right])
    assert mass == pytest.approx(2 * m, rel=4 * EPS, abs=0.0)
    assert np.linalg.norm(com) <= 4 * EPS * a
    assert rel_err(inertia, box_integral(2 * m, 2 * a, b, c)) <= QUADRATURE_RTOL


# ------------------------------------------------------------ validity checks --
def kinds(mass: float, inertia: np.ndarray) -> set[str]:
    return {f.kind for f in inertia_findings("link", mass, np.asarray(inertia, dtype=float))}


@st.composite
def mass_distributions(draw: st.DrawFn) -> tuple[float, np.ndarray]:
    """A rigid body as 1..12 small uniform cubes (side s) at random points.

    Its tensor about the com comes from the definition: point terms
    ``Σ m_i (|r_i|² E − r_i r_iᵀ)`` plus each cube's own ``m_i s²/6 E``, so it is a
    valid body by construction (positive definite, strict triangle inequality).
    """
    n = draw(st.integers(1, 12))
    m = np.array([draw(bounded(1e-3, 1e3)) for _ in range(n)])
    pts = np.array([[draw(bounded(-1.0, 1.0)) for _ in range(3)] for _ in range(n)])
    side = draw(bounded(1e-2, 0.5))
    com = m @ pts / m.sum()
    r = pts - com
    inertia = tensor_of_points(r, m) + np.eye(3) * (m.sum() * side**2 / 6.0)
    return float(m.sum()), inertia


@given(mass_distributions())
def test_valid_mass_distributions_raise_no_finding(body: tuple[float, np.ndarray]) -> None:
    mass, inertia = body
    assert kinds(mass, inertia) == set()


@given(mass_distributions(), angles, bounded(1e-6, 1.0))
def test_a_tensor_outside_the_triangle_is_not_a_valid_body(
    body: tuple[float, np.ndarray], rpy: tuple[float, float, float], excess: float
) -> None:
    # Keep the principal axes (rotated at random) but make the largest moment
    # exceed the sum of the other two: positive definite, yet no mass
    # distribution has it (I_a + I_b − I_c = 2 ∫ r_c² dm ≥ 0).
    mass, inertia = body
    moments = np.linalg.eigvalsh(inertia)
    bad = np.array([moments[0], moments[1], (moments[0] + moments[1]) * (1.0 + excess)])
    R = matrix_from_rpy(np.array(rpy))
    found = kinds(mass, R @ np.diag(bad) @ R.T)
    assert "inertia_triangle_inequality" in found
    assert "inertia_not_positive_definite" not in found


@pytest.mark.parametrize("mass", [0.0, -1.0, float("nan")])
def test_nonpositive_mass_is_flagged(mass: float) -> None:
    assert "nonpositive_mass" in kinds(mass, box_inertia(1.0, 0.1, 0.2, 0.3))


@pytest.mark.parametrize(
    "moments",
    [(0.0, 1.0, 1.0), (-0.1, 1.0, 1.0), (-1.0, -1.0, -1.0)],
    ids=["zero", "negative", "all_negative"],
)
def test_non_positive_definite_is_flagged(moments: tuple[float, float, float]) -> None:
    R = matrix_from_rpy(np.array([0.3, -0.7, 1.1]))
    assert "inertia_not_positive_definite" in kinds(1.0, R @ np.diag(moments) @ R.T)


def test_triangle_violation_is_flagged() -> None:
    assert kinds(1.0, np.diag([1.0, 1.0, 3.0])) == {"inertia_triangle_inequality"}


def test_flat_lamina_is_on_the_triangle_boundary_and_valid() -> None:
    # A thin square plate in the x-y plane: I_zz = I_xx + I_yy exactly (limit case).
    assert kinds(1.0, np.diag([1.0, 1.0, 2.0])) == set()


def test_asymmetric_tensor_is_flagged() -> None:
    inertia = box_inertia(1.0, 0.1, 0.2, 0.3)
    inertia[0, 1] += 1e-3
    assert "asymmetric_inertia" in kinds(1.0, inertia)


@pytest.mark.parametrize(
    "call",
    [
        lambda: box_inertia(1 + 2j, 1, 1, 1),
        lambda: cylinder_inertia(1.0, 0.1j, 1.0),
        lambda: sphere_inertia(1.0, "0.1"),
        lambda: rotate_inertia(np.eye(3) * (1 + 0j), np.eye(3)),
        lambda: parallel_axis(1.0, np.eye(3), [0.0, 1j, 0.0]),
        lambda: parallel_axis(1.0, np.eye(3), [0.0, 1.0]),
        lambda: box_inertia(float("nan"), 1, 1, 1),
    ],
    ids=["box-complex", "cylinder-complex", "sphere-text", "rotate-complex", "axis-complex",
         "axis-shape", "box-nan"],
)  # fmt: skip
def test_primitives_refuse_what_is_not_a_finite_real(call) -> None:
    """Complex values used to pass through (a complex tensor came back)."""
    with pytest.raises(StateError):
        call()


def test_a_point_mass_with_round_off_keeps_the_triangle_but_a_placeholder_does_not() -> None:
    """iCub's ankle: a point mass whose rotated <inertia> comes out as moments
    (-1.4e-20, 0, 1.4e-20) kg m², far below m·(1 µm)²: it is a point mass (not positive
    definite, a warning elsewhere), not a broken triangle. ANYmal's placeholder, every
    entry 1e-6 at 1e-6 kg, has moments (0, 0, 3e-6) kg m²: a radius of gyration of
    1.7 m on a microgram, which no body has."""
    point = np.diag([-1.35525e-20, 0.0, 1.35525e-20])
    assert kinds(0.5, point) == {"inertia_not_positive_definite"}
    placeholder = np.full((3, 3), 1e-6)
    assert "inertia_triangle_inequality" in kinds(1e-6, placeholder)
