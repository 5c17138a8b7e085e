"""The lecture's worked examples in closed form, at random parameters and states.

Cartesian PP robot ("Example 2D Cartesian (PP)") and planar elbow ("Planar
Elbow": D, the Christoffel symbols c_ijk, P, φ, C), written out here from the
lecture, with its slips corrected as ERRATA.md says (5: ``−l_c1 sin q1``;
6: gravity along −y of the plane of motion). PUMA 560: properties and the
q = 0 mass matrix against an independent algorithm (Newton-Euler columns).

Index convention: the lecture's ``c_ijk`` (1-based) is ``christoffel(...)[i-1, j-1, k-1]``.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from helpers.elbow import G_RANGE, RATES, Elbow, bounded, elbows
from helpers.kernel_cases import random_tree
from helpers.tolerances import CLOSED_FORM_RTOL, EPS, pd_rtol, rel_err, sum_rtol
from hypothesis import assume, given
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.euler_lagrange import christoffel, mass_matrix_derivatives
from mtr_dyn.dynamics.newton_euler import newton_euler
from mtr_dyn.errors import StateError
from mtr_dyn.io import textbook
from mtr_dyn.io.registry import load
from mtr_dyn.model.configuration import neutral
from mtr_dyn.model.state import MAX_RESULT_BYTES, check_result_bytes


# ---------------------------------------------------------------- Cartesian PP --
@st.composite
def pp_cases(draw: st.DrawFn) -> tuple[float, float, float, np.ndarray, np.ndarray, np.ndarray]:
    m1, m2 = draw(bounded(1e-2, 1e2)), draw(bounded(1e-2, 1e2))
    q = np.array([draw(bounded(0.0, 1.0)), draw(bounded(-0.5, 0.5))])
    qd = np.array([draw(RATES), draw(RATES)])
    qdd = np.array([draw(bounded(-5.0, 5.0)), draw(bounded(-5.0, 5.0))])
    return m1, m2, draw(G_RANGE), q, qd, qdd


@given(pp_cases())
def test_cartesian_pp_closed_forms(case: tuple) -> None:
    m1, m2, g, q, qd, qdd = case
    robot = textbook.cartesian_pp(m1, m2, g=g)
    M = m1 + m2
    # D = diag(m1 + m2, m2)
    assert rel_err(dyn.mass_matrix(robot, q), np.diag([M, m2])) <= CLOSED_FORM_RTOL
    # P = g (m1 + m2) q1 (the coms sit at the body origins, at the world origin at q = 0)
    P = float(dyn.potential_energy(robot, q))
    assert abs(P - g * M * q[0]) <= CLOSED_FORM_RTOL * g * M * 1.0
    # φ1 = g (m1 + m2), φ2 = 0
    assert rel_err(dyn.gravity_vector(robot, q), [g * M, 0.0]) <= CLOSED_FORM_RTOL
    # Constant D: no Christoffel symbols, no C.
    assert np.all(dyn.christoffel(robot, q) == 0.0)
    assert np.all(dyn.coriolis_matrix(robot, q, qd) == 0.0)
    # (m1 + m2) q̈1 + g (m1 + m2) = f1,  m2 q̈2 = f2
    f = np.array([M * qdd[0] + g * M, m2 * qdd[1]])
    assert rel_err(dyn.inverse_dynamics(robot, q, qd, qdd), f, M * (g + 5.0)) <= CLOSED_FORM_RTOL


# ---------------------------------------------------------------- planar elbow --
@given(elbows())
def test_planar_elbow_mass_matrix(e: Elbow) -> None:
    D = dyn.mass_matrix(e.robot(), e.q)
    assert rel_err(D, e.D()) <= CLOSED_FORM_RTOL


@given(elbows())
def test_planar_elbow_christoffel_symbols_as_listed(e: Elbow) -> None:
    # c111 = 0, c121 = c211 = h, c221 = h, c112 = −h, c122 = c212 = 0, c222 = 0.
    c = dyn.christoffel(e.robot(), e.q)
    # ∂D/∂q is summed from terms as large as the inertia scale m (l1 + l2)² + I, which
    # cancel to h: the round-off is relative to them.
    floor = e.inertia_scale
    assert rel_err(c, e.christoffel(), floor) <= CLOSED_FORM_RTOL


@given(elbows())
def test_planar_elbow_coriolis_matrix(e: Elbow) -> None:
    # C = [[h q̇2, h q̇2 + h q̇1], [−h q̇1, 0]]
    C = dyn.coriolis_matrix(e.robot(), e.q, e.qd)
    floor = e.inertia_scale * float(np.abs(e.qd).sum())  # the summed terms, as above
    assert rel_err(C, e.C(), floor) <= CLOSED_FORM_RTOL


@given(elbows())
def test_planar_elbow_gravity_along_minus_y_of_the_plane(e: Elbow) -> None:
    # ERRATA 6: P1 = m1 g l_c1 sin q1 holds with gravity (0, −g, 0).
    robot = e.robot()
    floor = (e.m1 + e.m2) * (e.l1 + e.l2) * e.g
    assert abs(float(dyn.potential_energy(robot, e.q)) - e.P()) <= CLOSED_FORM_RTOL * floor
    assert rel_err(dyn.gravity_vector(robot, e.q), e.phi(), floor) <= CLOSED_FORM_RTOL


@given(elbows())
def test_planar_elbow_equations_of_motion(e: Elbow) -> None:
    tau = dyn.inverse_dynamics(e.robot(), e.q, e.qd, e.qdd)
    assert rel_err(tau, e.tau(), e.force_scale) <= CLOSED_FORM_RTOL


def notes_christoffel_coriolis(dD: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C from the notes' formula as printed (ERRATA 1), built from ``dD[k, i, j] = ∂d_ij/∂q_k``.

    ``C_kj = Σ_i ½ (∂d_kj/∂q_j + ∂d_ki/∂q_j − ∂d_ij/∂q_k) q̇_i``.
    """
    n = qd.size
    C = np.zeros((n, n))
    for k in range(n):
        for j in range(n):
            for i in range(n):
                C[k, j] += 0.5 * (dD[j, k, j] + dD[j, k, i] - dD[k, i, j]) * qd[i]
    return C


@given(elbows())
def test_notes_christoffel_formula_breaks_skew_symmetry_ours_keeps_it(e: Elbow) -> None:
    robot = e.robot()
    dD = dyn.mass_matrix_derivatives(robot, e.q)
    Ddot = dyn.mass_matrix_rate(robot, e.q, e.qd)
    wrong = Ddot - 2.0 * notes_christoffel_coriolis(dD, e.qd)
    right = Ddot - 2.0 * dyn.coriolis_matrix(robot, e.q, e.qd)
    floor = e.inertia_scale * float(np.abs(e.qd).sum())  # the summed terms, as above
    # By hand, the notes' C gives (Ḋ − 2C) + (Ḋ − 2C)ᵀ = h [[4 q̇2, q̇2 − q̇1], [q̇2 − q̇1, 0]],
    # which vanishes only when h = 0 (sin q2 = 0 or l_c2 = 0) or q̇ = 0.
    h, (qd1, qd2) = e.h, e.qd
    by_hand = h * np.array([[4 * qd2, qd2 - qd1], [qd2 - qd1, 0.0]])
    assert rel_err(wrong + wrong.T, by_hand, floor) <= CLOSED_FORM_RTOL
    assert rel_err(right + right.T, np.zeros((2, 2)), floor) <= CLOSED_FORM_RTOL
    # Away from those cases the notes' residual is of the size of h q̇, far above the
    # round-off (CLOSED_FORM_RTOL × floor ≈ 1e-14 floor).
    hq = abs(h) * float(np.linalg.norm(e.qd))
    assume(hq > 1e-3 * floor)
    assert np.linalg.norm(wrong + wrong.T) > 0.01 * hq


# ----------------------------------------------------------------- PUMA 560 --
PUMA = textbook.puma560()
PUMA_MOTORS = textbook.puma560(motor_inertia=True)


@st.composite
def puma_configurations(draw: st.DrawFn) -> np.ndarray:
    return np.array([draw(bounded(j.lower, j.upper)) for j in PUMA.joints])


@pytest.mark.parametrize("robot", [PUMA, PUMA_MOTORS], ids=["links", "links+motors"])
@given(q=puma_configurations())
def test_puma560_mass_matrix_symmetric_positive_definite(robot, q: np.ndarray) -> None:  # noqa: ANN001
    D = dyn.mass_matrix(robot, q)
    assert rel_err(D.T, D) <= sum_rtol(len(robot.bodies))
    s = 1.0 / np.sqrt(np.diag(D))
    lam = np.linalg.eigvalsh(D * s[:, None] * s[None, :])
    assert lam[0] > pd_rtol(robot.nv) * lam[-1]


def newton_euler_mass_matrix(robot, q: np.ndarray) -> np.ndarray:  # noqa: ANN001
    """Column k of D is the torque for q̈ = e_k at rest without gravity (recursive NE)."""
    eye, rest = np.eye(robot.nv), np.zeros(robot.nv)
    cols = [newton_euler(robot, q, rest, eye[k], gravity=False) for k in range(robot.nv)]
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("robot", [PUMA, PUMA_MOTORS], ids=["links", "links+motors"])
def test_puma560_mass_matrix_at_zero(robot) -> None:  # noqa: ANN001
    """D(0) against Newton-Euler columns, and the entries one can do by hand.

    Published values: for Armstrong's parameters (links only) this gives
    d11 ≈ 3.18 kg m²; with the reflected motor inertia Jm G² (0.784 kg m² on
    joint 1) d11 ≈ 3.96, which is, as far as I recall, what Corke's toolbox prints for
    ``p560.inertia(qz)``; other PUMA parameter sets in the literature give d11 in
    roughly 2.7-3.8 kg m². None of these recalled numbers is asserted.
    """
    q = np.zeros(6)
    D = dyn.mass_matrix(robot, q)
    assert rel_err(D, newton_euler_mass_matrix(robot, q)) <= sum_rtol(len(robot.bodies))
    # By hand: joint 6 turns about z5 = z6, and link 6's com (0, 0, 0.032) lies on
    # that axis, so d66 = I6_zz (+ the armature Jm6 G6²).
    jm, gr = textbook.PUMA_MOTOR_INERTIA[5], textbook.PUMA_GEAR_RATIO[5]
    d66 = textbook.PUMA_INERTIAS[5][2] + (jm * gr**2 if robot is PUMA_MOTORS else 0.0)
    assert D[5, 5] == pytest.approx(d66, rel=16 * EPS, abs=0.0)
    # Armature adds Jm G² on the diagonal and nothing else.
    if robot is PUMA_MOTORS:
        arm = np.array(textbook.PUMA_MOTOR_INERTIA) * np.array(textbook.PUMA_GEAR_RATIO) ** 2
        assert rel_err(D - dyn.mass_matrix(PUMA, q), np.diag(arm)) <= sum_rtol(6)


# ------------------------------------------------------------------ memory --
def test_nv_cubed_results_past_the_limit_are_refused_at_once() -> None:
    """talos at B = 20,000 asked for 8.8 GB and ran out of memory; now the call is
    refused before anything is allocated, naming the size (the limit
    mass_matrix_second_derivatives uses)."""
    talos = load("talos")
    B = 20_000
    assert 8 * B * talos.nv**3 == 8_779_520_000  # nv = 38: the 8.8 GB
    q = neutral(talos, B)
    for f in (christoffel, mass_matrix_derivatives):
        tracemalloc.start()  # numpy reports its buffers to tracemalloc
        try:
            with pytest.raises(StateError, match=rf"{f.__name__} of robot 'talos': 20000 "
                               r"state\(s\) × nv³ = 20000 × 38³ float64 is 8,779,520,000 "
                               "bytes"):
                f(talos, q)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak < 10 * q.nbytes  # refused before the result (or a chunk) is allocated
    assert 8 * 2 * talos.nv**3 < MAX_RESULT_BYTES  # a small batch is computed
    assert christoffel(talos, neutral(talos, 2)).shape == (2, 38, 38, 38)


def test_the_size_gate_is_exact_at_its_limit() -> None:
    robot = random_tree(0)  # nv = 7
    limit = 8 * 10 * robot.nv**3
    check_result_bytes(robot, 10, 3, "f", limit=limit)  # exactly at the limit: allowed
    with pytest.raises(StateError, match=r"f of robot .*: 11 state\(s\) × nv³"):
        check_result_bytes(robot, 11, 3, "f", limit=limit)
