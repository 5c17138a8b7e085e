"""The all-terms kernel (mtr_dyn.compiled.kernels.terms), called as
``dynamics.terms._kernel_slice`` calls it, against independent routes per term:

* D: the numpy per-body sum; g, C q̇ and τ: the numpy Newton-Euler recursion;
* K = ½ q̇ᵀ D q̇ with the numpy D, P = −Σ m_b gᵀ c_b over the moving bodies from the
  numpy forward kinematics;
* the link Jacobians: the numpy geometric Jacobian of each link origin;
* ``tau_out`` is left untouched when no acceleration is given.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.kernel_cases import (
    CASES,
    case,
    force_scale,
    inertia_scale,
    numpy_D,
    numpy_tau,
    states,
)
from helpers.tolerances import algorithm_rtol, rel_err, sum_rtol

pytest.importorskip("numba")

from mtr_dyn.compiled.kernels import terms  # noqa: E402
from mtr_dyn.compiled.packing import packed  # noqa: E402
from mtr_dyn.kinematics.forward import forward_kinematics_batch  # noqa: E402
from mtr_dyn.kinematics.jacobian import geometric_jacobian  # noqa: E402

B = 3


def _terms(robot, q, v, a):  # noqa: ANN001, ANN202
    pk = packed(robot)
    names = robot.link_names[0 if robot.floating_base else 1 :]
    frames = [robot.frame(n) for n in names]
    body = np.array([f.body for f in frames], dtype=np.int64)
    point = np.array([f.placement[:3, 3] for f in frames], dtype=float).reshape(-1, 3)
    n = robot.nv
    out = {
        "D": np.empty((B, n, n)), "g": np.empty((B, n)), "c": np.empty((B, n)),
        "tau": np.full((B, n), 7.0) , "J": np.zeros((B, 6 * len(names), n)),
        "K": np.empty(B), "P": np.empty(B),
    }  # fmt: skip
    terms.terms_batch(
        q, v, np.zeros((1, n)) if a is None else a, a is not None, pk.gravity, *pk.model_args,
        pk.col_body, pk.armature, 0 if robot.floating_base else 1, body, point,
        out["D"], out["g"], out["c"], out["tau"], out["J"], out["K"], out["P"],
    )  # fmt: skip
    return out, names


@pytest.mark.parametrize("name", CASES)
def test_every_term_against_its_own_route(name: str) -> None:
    robot = case(name)
    q, v, a = states(robot, B, 1)
    out, names = _terms(robot, q, v, a)
    nb = len(robot.bodies)
    fD, fF = inertia_scale(robot, q), force_scale(robot, q, v, a)
    D = numpy_D(robot, q)
    g = numpy_tau(robot, q, None, None)
    c = numpy_tau(robot, q, v, None, gravity=False)
    tau = numpy_tau(robot, q, v, a)
    kin = forward_kinematics_batch(robot, q)
    first = 0 if robot.floating_base else 1
    masses = np.array([b.mass for b in robot.bodies])[first:]
    P = -np.einsum("n,bnc,c->b", masses, kin.com[:, first:], robot.gravity)
    for s in range(B):
        assert rel_err(out["D"][s], D[s], fD) <= sum_rtol(nb)
        assert rel_err(out["g"][s], g[s], fF) <= algorithm_rtol(nb)
        assert rel_err(out["c"][s], c[s], fF) <= algorithm_rtol(nb)
        assert rel_err(out["tau"][s], tau[s], fF) <= algorithm_rtol(nb)
        K = 0.5 * v[s] @ D[s] @ v[s]
        assert rel_err(out["K"][s], K, fD * (v[s] @ v[s])) <= sum_rtol(nb)
        assert rel_err(out["P"][s], P[s], fF) <= sum_rtol(nb)
        for k, link in enumerate(names):
            J = geometric_jacobian(robot, q[s : s + 1], link)[0]
            assert rel_err(out["J"][s, 6 * k : 6 * k + 6], J, 1.0 + np.abs(J).max()) <= (
                sum_rtol(nb)
            ), link


def test_tau_untouched_without_acceleration() -> None:
    robot = case("tree")
    q, v, _ = states(robot, B, 2)
    out, _ = _terms(robot, q, v, None)
    assert np.all(out["tau"] == 7.0)
