"""engines/conventions/idyntree.py: our layout <-> iDynTree's free-floating vectors, on
hand-built layouts, with and without a root frame moved through ``Ad_root``."""

from __future__ import annotations

import numpy as np
import pytest

from mtr_dyn.engines.conventions.idyntree import (
    IDynTreeLayout,
    idyntree_force_from_ours,
    idyntree_from_ours_vector,
    idyntree_world_base_transform,
    inverse_transform,
    ours_force_from_idyntree,
    ours_from_idyntree_jacobian,
    ours_from_idyntree_matrix,
    ours_from_idyntree_vector,
    twist_adjoint,
)
from mtr_dyn.engines.conventions.joints import matrix_from_quat_xyzw

RNG = np.random.default_rng(13)


def _rotation() -> np.ndarray:
    quat = RNG.normal(size=4)
    return matrix_from_quat_xyzw(quat / np.linalg.norm(quat))


def _H(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = R, p
    return H


R_B, P_B = _rotation(), RNG.normal(size=3)
LAYOUTS = {
    "root is the base": IDynTreeLayout(True, ("a", "b", "c"), (2, 0, 1), 3),
    "root is a frame": IDynTreeLayout(True, ("a", "b", "c"), (2, 0, 1), 3,
                                      twist_adjoint(R_B, P_B)),
    "fixed base": IDynTreeLayout(False, ("a", "b"), (1, 0), 2),
}


def test_twist_adjoint_moves_a_rigid_body_velocity() -> None:
    # A body with origin velocity v_b, angular ω_b (frame b axes). A point at b's origin
    # seen from a = (R, p): ω_a = R ω_b; a's origin sits at −p from b's origin (in a's axes)
    # so its velocity is R v_b + ω_a × (−p).
    R, p = _rotation(), RNG.normal(size=3)
    v_b, w_b = RNG.normal(size=3), RNG.normal(size=3)
    w_a = R @ w_b
    expected = np.r_[R @ v_b + np.cross(w_a, -p), w_a]
    np.testing.assert_allclose(twist_adjoint(R, p) @ np.r_[v_b, w_b], expected, atol=1e-14)


def test_adjoints_compose_like_transforms_and_invert() -> None:
    R1, p1, R2, p2 = _rotation(), RNG.normal(size=3), _rotation(), RNG.normal(size=3)
    H12 = _H(R1, p1) @ _H(R2, p2)
    np.testing.assert_allclose(twist_adjoint(R1, p1) @ twist_adjoint(R2, p2),
                               twist_adjoint(H12[:3, :3], H12[:3, 3]), atol=1e-13)
    Hi = inverse_transform(_H(R1, p1))
    np.testing.assert_allclose(Hi @ _H(R1, p1), np.eye(4), atol=1e-14)
    np.testing.assert_allclose(twist_adjoint(Hi[:3, :3], Hi[:3, 3]),
                               np.linalg.inv(twist_adjoint(R1, p1)), atol=1e-12)


def test_world_base_transform_from_our_quaternion() -> None:
    quat = RNG.normal(size=4)
    quat /= np.linalg.norm(quat)
    p = RNG.normal(size=3)
    H_rb = _H(_rotation(), RNG.normal(size=3))
    H = idyntree_world_base_transform(np.r_[p, quat], H_rb)
    np.testing.assert_allclose(H, _H(matrix_from_quat_xyzw(quat), p) @ H_rb, atol=1e-14)
    np.testing.assert_array_equal(idyntree_world_base_transform(None, H_rb), H_rb)


@pytest.mark.parametrize("name", LAYOUTS)
def test_vectors_and_forces_round_trip_and_keep_the_power(name: str) -> None:
    lay = LAYOUTS[name]
    v, tau = RNG.normal(size=lay.nv), RNG.normal(size=lay.nv)
    nu = idyntree_from_ours_vector(v, lay)
    assert nu.shape == (6 + lay.ndofs,)
    np.testing.assert_allclose(ours_from_idyntree_vector(nu, lay), v, atol=1e-13)
    tau_idt = idyntree_force_from_ours(tau, lay)
    np.testing.assert_allclose(ours_force_from_idyntree(tau_idt, lay), tau, atol=1e-13)
    assert tau_idt @ nu == pytest.approx(tau @ v)
    # Joints by dof offset: joint "a" sits at 6 + dof[0].
    n0 = 6 if lay.floating else 0
    assert nu[6 + lay.dof[0]] == v[n0]
    if not lay.floating:
        assert not nu[:6].any()


@pytest.mark.parametrize("name", LAYOUTS)
def test_matrix_keeps_the_kinetic_energy(name: str) -> None:
    lay = LAYOUTS[name]
    A = RNG.normal(size=(6 + lay.ndofs, 6 + lay.ndofs))
    M_idt = A @ A.T
    v = RNG.normal(size=lay.nv)
    nu = idyntree_from_ours_vector(v, lay)
    assert v @ ours_from_idyntree_matrix(M_idt, lay) @ v == pytest.approx(nu @ M_idt @ nu)


@pytest.mark.parametrize("name", LAYOUTS)
def test_jacobian_gives_the_world_aligned_twist(name: str) -> None:
    lay = LAYOUTS[name]
    J_idt = RNG.normal(size=(6, 6 + lay.ndofs))
    R_wf = _rotation()
    v = RNG.normal(size=lay.nv)
    twist_f = J_idt @ idyntree_from_ours_vector(v, lay)  # in the frame's own axes
    expected = np.r_[R_wf @ twist_f[:3], R_wf @ twist_f[3:]]
    np.testing.assert_allclose(ours_from_idyntree_jacobian(J_idt, R_wf, lay) @ v, expected,
                               atol=1e-12)
