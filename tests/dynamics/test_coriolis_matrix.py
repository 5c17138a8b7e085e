"""The Boltzmann-Hamel block of the floating-base Coriolis matrix, term by term.

``C q̇`` against Newton-Euler is tested in tests/dynamics/test_properties.py; here the
correction itself: ``H(p_b)`` is skew-symmetric, lives on the base block only, and
``H v`` is ``ad*_v p`` of se(3) with ``p = (D v)_base``.
"""

from __future__ import annotations

import numpy as np
from helpers.strategies import robots, states
from helpers.tolerances import CLOSED_FORM_RTOL
from hypothesis import given
from hypothesis import strategies as st

from mtr_dyn.dynamics import euler_lagrange as dyn


@given(st.data())
def test_hamel_block_is_ad_star_of_the_base_momentum(data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=5, floating_base=True))
    q, v, _ = data.draw(states(robot))
    D = dyn.mass_matrix(robot, q)
    H = dyn.hamel(robot, D[None], v[None])[0]
    np.testing.assert_array_equal(H, -H.T)
    assert not np.any(H[6:, :]) and not np.any(H[:, 6:])
    p = D[:6] @ v
    # ad*_{(v, ω)} (p_lin, p_ang) = (p_lin × ω, p_lin × v + p_ang × ω)
    expected = np.concatenate(
        [np.cross(p[:3], v[3:6]), np.cross(p[:3], v[:3]) + np.cross(p[3:6], v[3:6])]
    )
    scale = float(np.linalg.norm(p) * np.linalg.norm(v[:6]))
    assert np.linalg.norm((H @ v)[:6] - expected) <= CLOSED_FORM_RTOL * max(scale, 1e-300)


def test_hamel_term_is_zero_for_a_fixed_base() -> None:
    from mtr_dyn.io.textbook import planar_elbow

    robot = planar_elbow()
    D = dyn.mass_matrix(robot, np.array([0.3, -0.2]))
    assert not np.any(dyn.hamel(robot, D[None], np.array([[1.0, 2.0]])))
