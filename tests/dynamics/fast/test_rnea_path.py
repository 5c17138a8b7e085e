"""The compiled Newton-Euler kernel (``mtr_dyn.dynamics.fast.rnea_path``) against the other
formulas.

``C q̇ + g``, ``C q̇``, g and ``τ = D q̈ + C q̇ + g`` by the O(n) recursion equal, on
random trees (fixed and floating bases; revolute, continuous, prismatic and fixed
joints) and on panda and talos: the per-body virtual-work sum of the older kernel
(``_numba_kernels.bias_batch``), the numpy per-group path, the numpy Newton-Euler
(``newton_euler_numpy``) and the Christoffel tensor path ``C(q, q̇) q̇ + g + D q̈``.
These are different algorithms for the same quantity, so they agree to
:func:`tests._tolerances.algorithm_rtol` relative to the scale of the summed terms.
q̈ by the tree Cholesky is checked by its residual against D and the bias; a split
of the batch over threads gives the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.strategies import robots, states
from helpers.tolerances import EPS, algorithm_rtol, rel_err
from hypothesis import given, settings
from hypothesis import strategies as st

from mtr_dyn.compiled import packing as layout
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.dynamics.fast import rnea_path
from mtr_dyn.dynamics.newton_euler import newton_euler, newton_euler_numpy
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import configuration

needs_numba = pytest.mark.skipif(
    not fastpath.numba_available(),
    reason="numba is not installed (extra 'fast': pip install -e '.[fast]')",
)

# A backward-stable Cholesky solve leaves a residual ‖D x − r‖ ≤ c n eps ‖D‖ ‖x‖
# (Higham, Accuracy and Stability, §10.1, c small); 8 eps per dof leaves a wide margin
# for c and does not depend on the conditioning of D.
RESIDUAL_RTOL_PER_DOF = 8 * EPS

BATCH = 3


def _floor(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
    """Scale of the summed terms of a bias: ``(M L² + Σ tr I)(‖v‖² + ‖a‖) + M |g| L``,
    L the largest com distance from a body or joint origin plus 1 m."""
    kin = forward_kinematics_batch(robot, q)
    origins = np.concatenate([kin.p, kin.o], axis=1)
    L = 1.0 + float(np.abs(kin.com[:, :, None] - origins[:, None]).max())
    M = robot.mass
    inertia = M * L**2 + sum(float(np.trace(b.inertia)) for b in robot.bodies)
    rates = float(np.linalg.norm(v, axis=-1).max() ** 2 + np.linalg.norm(a, axis=-1).max())
    return inertia * rates + M * float(np.linalg.norm(robot.gravity)) * L


def _per_body_kernel(robot: Robot, q, v, a, gravity: bool) -> np.ndarray:
    """The per-body sum ``Σ_b J_bᵀ F_b`` of :mod:`mtr_dyn.compiled.kernels.literal` (the old
    path)."""
    from mtr_dyn.compiled.kernels import literal as _numba_kernels

    pk = layout.packed(robot)
    out = np.empty((q.shape[0], robot.nv))
    zero = np.zeros((1, robot.nv))
    _numba_kernels.bias_batch(
        q, zero if v is None else v, zero if a is None else a, v is not None, a is not None,
        pk.gravity if gravity else np.zeros(3), *pk.model_args, pk.col_body, pk.armature, out,
    )  # fmt: skip
    return out


def _tensor(robot: Robot, q, v, a, gravity: bool) -> np.ndarray:
    """``C(q, q̇) q̇ (+ g) (+ D q̈)`` from the Christoffel symbols and the literal D."""
    out = np.zeros((q.shape[0], robot.nv))
    if v is not None:
        out += np.einsum("bij,bj->bi", dyn.coriolis_matrix(robot, q, v), v)
    if gravity:
        out += dyn.gravity_vector(robot, q)
    if a is not None:
        out += np.einsum("bij,bj->bi", dyn.mass_matrix(robot, q), a)
    return out


def _check_all(robot: Robot, q, v, a) -> None:
    floor = _floor(robot, q, v, a)
    tol = algorithm_rtol(len(robot.bodies))
    cases = {
        "C qd + g": (v, None, True),
        "C qd": (v, None, False),
        "g": (None, None, True),
        "tau": (v, a, True),
    }
    for name, (vv, aa, grav) in cases.items():
        ours = rnea_path.bias(robot, q, vv, aa, gravity=grav)
        refs = {
            "per-body kernel": _per_body_kernel(robot, q, vv, aa, grav),
            "numpy per-group": fastpath.bias_chunk(
                robot, q, np.zeros_like(v) if vv is None else vv, aa, gravity=grav, numba=False
            ),
            "tensor": _tensor(robot, q, vv, aa, grav),
        }
        if vv is not None:
            refs["numpy newton_euler"] = newton_euler_numpy(
                robot, q, vv, np.zeros_like(v) if aa is None else aa, gravity=grav
            )
        for ref_name, ref in refs.items():
            err = max(rel_err(ours[i], ref[i], floor) for i in range(q.shape[0]))
            assert err <= tol, f"{name} vs {ref_name}: rel err {err:.3g} > {tol:.3g}"


@needs_numba
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=25)
@given(data=st.data())
def test_random_trees_equal_the_other_formulas(floating: bool, data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, a = (np.stack([getattr(s, f) for s in draws]) for f in ("q", "v", "a"))
    q, _ = configuration(robot, q)
    _check_all(robot, q, v, a)


@needs_numba
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=25)
@given(data=st.data())
def test_random_trees_forward_dynamics_solves_the_equation(
    floating: bool, data: st.DataObject
) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, tau = (np.stack([getattr(s, f) for s in draws]) for f in ("q", "v", "a"))
    q, _ = configuration(robot, q)
    _check_residual(robot, q, v, tau)


def _check_residual(robot: Robot, q, v, tau) -> None:
    """``D q̈ = τ − C q̇ − g`` with D and the bias of the numpy path, to the residual of a
    stable solve plus the bias's round-off between two algorithms."""
    qdd = dyn.forward_dynamics(robot, q, v, tau)
    D = fastpath.mass_matrix_chunk(robot, q, numba=False)
    b = fastpath.bias_chunk(robot, q, v, numba=False)
    floor = _floor(robot, q, v, qdd)
    for i in range(q.shape[0]):
        res = float(np.linalg.norm(D[i] @ qdd[i] - (tau[i] - b[i])))
        bound = RESIDUAL_RTOL_PER_DOF * robot.nv * np.linalg.norm(D[i]) * np.linalg.norm(qdd[i])
        bound += algorithm_rtol(len(robot.bodies)) * floor
        assert res <= bound, f"state {i}: residual {res:.3g} > {bound:.3g}"


def _standard(name: str) -> Robot:
    import mtr_dyn
    from mtr_dyn.io.registry import robot_record
    from mtr_dyn.io.srdf import srdf_armature

    rec = robot_record(name)
    probe = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    arm = srdf_armature(rec.srdf_path, probe.joint_names) if rec.has_rotor_parameters else None
    return mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer, armature=arm)


def _random_states(robot: Robot, B: int, seed: int):
    rng = np.random.default_rng(seed)
    q = np.zeros((B, robot.nq))
    q[:, robot.base_nq :] = rng.uniform(-np.pi, np.pi, (B, robot.n_joints))
    if robot.floating_base:
        q[:, 0:3] = rng.normal(size=(B, 3))
        quat = rng.normal(size=(B, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return q, rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))


@needs_numba
@pytest.mark.engines
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_standard_robots_equal_the_other_formulas(name: str) -> None:
    robot = _standard(name)
    q, v, a = _random_states(robot, 6, 11)
    _check_all(robot, q, v, a)


@needs_numba
@pytest.mark.engines
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_forward_dynamics_solves_the_equation(name: str) -> None:
    """``D q̈ = τ − C q̇ − g`` for the compiled q̈ (tree Cholesky)."""
    robot = _standard(name)
    q, v, tau = _random_states(robot, 8, 12)
    _check_residual(robot, q, v, tau)


@needs_numba
def test_forward_dynamics_not_positive_definite_still_names_the_cause() -> None:
    """A massless moving body: the compiled path gives up and the reference path
    raises SingularMassMatrixError, as before."""
    from mtr_dyn.errors import SingularMassMatrixError
    from mtr_dyn.io.urdf import robot_from_urdf_text

    text = """<robot name="limp">
      <link name="l0"/><link name="l1"/>
      <joint name="j1" type="continuous"><parent link="l0"/><child link="l1"/>
        <axis xyz="0 0 1"/></joint></robot>"""
    robot = robot_from_urdf_text(text)
    with pytest.raises(SingularMassMatrixError, match="j1"):
        dyn.forward_dynamics(robot, np.zeros(1), np.zeros(1), np.ones(1))


@needs_numba
def test_thread_split_is_bit_identical() -> None:
    robot = _chain(6)
    q, v, a = _random_states(robot, 700, 3)
    one = rnea_path.bias(robot, q, v, a, threads=1)
    assert np.array_equal(one, rnea_path.bias(robot, q, v, a, threads=2))
    assert np.array_equal(one[100:400], rnea_path.bias(robot, q[100:400], v[100:400], a[100:400]))
    x1, ok1 = rnea_path.forward_dynamics(robot, q, v, a, threads=1)
    x2, ok2 = rnea_path.forward_dynamics(robot, q, v, a, threads=2)
    assert ok1 and ok2 and np.array_equal(x1, x2)


@needs_numba
def test_newton_euler_public_function_takes_the_kernel_and_keeps_its_shapes() -> None:
    robot = _chain(5)
    q, v, a = _random_states(robot, 4, 5)
    fast = newton_euler(robot, q, v, a)
    ref = newton_euler(robot, q, v, a, numba=False)
    tol = algorithm_rtol(len(robot.bodies))
    assert rel_err(fast, ref, _floor(robot, q, v, a)) <= tol
    one = newton_euler(robot, q[0], v[0], a[0])
    assert one.shape == (robot.nv,)
    assert np.array_equal(one, fast[0])
    no_g = newton_euler(robot, q, v, a, gravity=False)
    assert rel_err(no_g, newton_euler(robot, q, v, a, gravity=False, numba=False), 1.0) <= tol


def _chain(n: int) -> Robot:
    """A serial chain alternating revolute and prismatic joints, offset coms."""
    from mtr_dyn.io.urdf import robot_from_urdf_text

    links, joints = [], []
    for i in range(n + 1):
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="0.1 {0.01 * i} 0.02"/>'
            f'<mass value="{1.0 + 0.3 * i}"/><inertia ixx="0.01" ixy="0.001" ixz="0" '
            'iyy="0.02" iyz="0" izz="0.03"/></inertial></link>'
        )
    for i in range(1, n + 1):
        kind = "prismatic" if i % 3 == 0 else "continuous"
        lim = '<limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>' if i % 3 == 0 else ""
        joints.append(
            f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0.2 0 0.05" rpy="0.3 0.1 0"/><axis xyz="0 {i % 2} 1"/>{lim}</joint>'
        )
    return robot_from_urdf_text('<robot name="chain">' + "".join(links + joints) + "</robot>")
