"""``mtr_dyn.evaluate``: every term from one kinematics equals its single-quantity function.

The fields of :class:`mtr_dyn.Terms` and the single-quantity functions evaluate the
same per-body terms of the lecture's sums with the additions in another order (one
compiled kernel for all terms; the numpy path shares the chunk's frame), so they agree
to the round-off of a sum of per-body terms (:func:`_tolerances.sum_rtol`), relative
to the scale of the summed terms. The cross-check's dict (``evaluate_ours``) is held
to the nine separate calls it made before (kept below as the reference), and the
batch split over threads gives the same bits.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.strategies import ball_robots, robots, states
from helpers.tolerances import EPS, rel_err, sum_rtol
from hypothesis import given, settings
from hypothesis import strategies as st

import mtr_dyn
from mtr_dyn.compiled.threads import MIN_STATES_PER_THREAD
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.errors import SingularMassMatrixError
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.kinematics.jacobian import link_jacobians
from mtr_dyn.model.robot import Body, Robot
from mtr_dyn.validation import evaluate as check_eval

# States per drawn batch: several, so that the kernel's reuse of its work arrays from
# one state to the next is exercised.
BATCH = 3

# q̈ = D⁻¹ (τ − b) is compared by its residual in the other side's equations,
# ‖D_ref q̈ + b_ref − τ‖, which a backward-stable Cholesky solve keeps within
# (sum_rtol + c nv eps) of ‖D‖‖q̈‖ + ‖b‖: the two D and b differ by sum_rtol of their
# scales and the solve adds ~nv eps ‖D‖‖q̈‖ (Higham, Thm 10.3); 64 eps per dof leaves
# a 10x margin. The entries themselves would carry cond(D) times that.
SOLVE_RTOL_PER_DOF = 64 * EPS

needs_numba = pytest.mark.skipif(
    not fastpath.numba_available(), reason="numba is not installed (extra 'fast')"
)
PATHS = [pytest.param(False, id="numpy"), pytest.param(True, id="numba", marks=needs_numba)]


def _use_path(monkeypatch: pytest.MonkeyPatch, numba: bool) -> None:
    if numba:
        monkeypatch.delenv(fastpath.NO_NUMBA_ENV, raising=False)
    else:
        monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")


def _scales(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> dict[str, float]:
    """Scales of the summed terms per quantity (the floors of the relative errors).

    L: the largest distance of a com from the world origin or from a column origin,
    plus 1 m; D: ``M L² + Σ tr I``; forces: ``D-scale (‖v‖² + ‖a‖) + M |g| L``;
    energies: ``D-scale ‖v‖²`` and ``M |g| L``; Jacobians: L per entry of v.
    """
    kin = forward_kinematics_batch(robot, q)
    origins = np.concatenate([kin.p[:, :1], kin.o, np.zeros_like(kin.p[:, :1])], axis=1)
    L = 1.0 + float(np.linalg.norm(kin.com[:, :, None] - origins[:, None], axis=-1).max())
    M = robot.mass
    fD = M * L**2 + sum(float(np.trace(b.inertia)) for b in robot.bodies)
    vv = float(np.linalg.norm(v, axis=-1).max() ** 2)
    gL = M * float(np.linalg.norm(robot.gravity)) * L
    fb = fD * (vv + float(np.linalg.norm(a, axis=-1).max())) + gL
    return {"D": fD, "force": fb, "K": fD * vv, "P": gL, "J": L * robot.nv}


def _single_quantities(robot: Robot, q, v, a, tau) -> dict[str, np.ndarray]:
    """The fields of Terms from the single-quantity functions, one call each."""
    links = list(mtr_dyn.dynamics.terms.moving_links(robot))
    J = link_jacobians(robot, q, links)
    return {
        "D": dyn.mass_matrix(robot, q),
        "coriolis": dyn.coriolis_forces(robot, q, v),
        "gravity": dyn.gravity_vector(robot, q),
        "bias": dyn.bias_forces(robot, q, v),
        "tau": dyn.inverse_dynamics(robot, q, v, a),
        "jacobians": J.reshape(J.shape[:-3] + (-1, robot.nv)),
        "kinetic_energy": dyn.kinetic_energy(robot, q, v),
        "potential_energy": dyn.potential_energy(robot, q),
    }


FLOOR = {
    "D": "D",
    "coriolis": "force",
    "gravity": "force",
    "bias": "force",
    "tau": "force",
    "jacobians": "J",
    "kinetic_energy": "K",
    "potential_energy": "P",
}


def _assert_terms_match(robot: Robot, q, v, a, tau) -> None:
    terms = mtr_dyn.evaluate(robot, q, v, a, tau)
    ref = _single_quantities(robot, q, v, a, tau)
    scales = _scales(robot, np.atleast_2d(q), np.atleast_2d(v), np.atleast_2d(a))
    tol = sum_rtol(len(robot.bodies))
    for name, want in ref.items():
        got = getattr(terms, name)
        assert got.shape == want.shape, name
        err = rel_err(got, want, scales[FLOOR[name]])
        assert err <= tol, f"{name}: evaluate vs single function rel err {err:.3g} > {tol:.3g}"
    # q̈ against forward_dynamics' own D and b: the residual (SOLVE_RTOL_PER_DOF).
    D, b = ref["D"], ref["bias"]
    qdd = terms.qdd
    assert qdd.shape == np.shape(tau)
    resid = np.einsum("...ij,...j->...i", D, qdd) + b - tau
    floor = scales["D"] * float(np.linalg.norm(qdd)) + scales["force"]
    solve_tol = tol + robot.nv * SOLVE_RTOL_PER_DOF
    assert float(np.linalg.norm(resid)) <= solve_tol * floor
    assert terms.links == tuple(check_eval.jacobian_links(robot))


def _draw_batch(data: st.DataObject, robot: Robot) -> tuple[np.ndarray, ...]:
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, a = (np.stack([getattr(s, f) for s in draws]) for f in ("q", "v", "a"))
    tau = dyn.inverse_dynamics(robot, q, v, a) + np.stack(
        [data.draw(states(robot), label=f"extra{i}").a for i in range(BATCH)]
    )
    return q, v, a, tau


@pytest.mark.parametrize("numba", PATHS)
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=20)
@given(data=st.data())
def test_fields_equal_the_single_functions_on_random_trees(
    numba: bool, floating: bool, data: st.DataObject
) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    with pytest.MonkeyPatch.context() as mp:  # per example, not per test
        _use_path(mp, numba)
        _assert_terms_match(robot, *_draw_batch(data, robot))


@settings(max_examples=10)
@given(data=st.data())
def test_fields_equal_the_single_functions_with_ball_joints(data: st.DataObject) -> None:
    robot = data.draw(ball_robots(max_bodies=6), label="robot")  # always the numpy path
    _assert_terms_match(robot, *_draw_batch(data, robot))


@settings(max_examples=10)
@given(data=st.data())
def test_single_state_gives_unbatched_fields(data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=5), label="robot")
    s = data.draw(states(robot), label="state")
    tau = dyn.inverse_dynamics(robot, s.q, s.v, s.a)
    _assert_terms_match(robot, s.q, s.v, s.a, tau)
    terms = mtr_dyn.evaluate(robot, s.q, s.v)
    assert terms.tau is None and terms.qdd is None
    assert terms.D.shape == (robot.nv, robot.nv) and terms.kinetic_energy.shape == ()


def _standard_robot(name: str) -> Robot:
    from mtr_dyn.io.registry import robot_record
    from mtr_dyn.io.srdf import srdf_armature

    rec = robot_record(name)
    probe = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    arm = srdf_armature(rec.srdf_path, probe.joint_names) if rec.has_rotor_parameters else None
    return mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer, armature=arm)


def _standard_states(robot: Robot, B: int, seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    q = np.array([mtr_dyn.random_configuration(robot, rng) for _ in range(B)])
    v, a = rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))
    return q, v, a, dyn.inverse_dynamics(robot, q, v, a) + rng.normal(size=(B, robot.nv))


@pytest.mark.engines
@pytest.mark.parametrize("numba", PATHS)
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_fields_equal_the_single_functions_on_standard_robots(
    name: str, numba: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    _use_path(monkeypatch, numba)
    robot = _standard_robot(name)
    _assert_terms_match(robot, *_standard_states(robot, 8, seed=3))


# ----------------------------------------------------- the cross-check's values --
def _evaluate_ours_before(robot: Robot, q, v, a, tau) -> dict[str, np.ndarray]:
    """The cross-check's values as computed before ``evaluate``: nine separate calls
    (each with its own forward kinematics); the reference for ``evaluate_ours``."""
    out = {"mass_matrix": dyn.mass_matrix(robot, q)}
    out["gravity"] = dyn.gravity_vector(robot, q)
    out["coriolis"] = dyn.coriolis_forces(robot, q, v)
    out["bias_forces"] = out["coriolis"] + out["gravity"]
    out["inverse_dynamics"] = np.einsum("bij,bj->bi", out["mass_matrix"], a) + out["bias_forces"]
    try:
        out["forward_dynamics"] = dyn.forward_dynamics(robot, q, v, tau)
    except np.linalg.LinAlgError:
        out["forward_dynamics"] = np.full_like(tau, np.nan)
    out["kinetic_energy"] = 0.5 * np.einsum("bi,bij,bj->b", v, out["mass_matrix"], v)
    out["potential_energy"] = dyn.potential_energy(robot, q)
    J = link_jacobians(robot, q, check_eval.jacobian_links(robot))
    out["jacobian"] = J.reshape(len(q), -1, robot.nv)
    return out


CHECK_FLOOR = {
    "mass_matrix": "D",
    "gravity": "force",
    "coriolis": "force",
    "bias_forces": "force",
    "inverse_dynamics": "force",
    "jacobian": "J",
    "kinetic_energy": "K",
    "potential_energy": "P",
}


def _assert_check_values_unchanged(robot: Robot, q, v, a, tau) -> None:
    before = _evaluate_ours_before(robot, q, v, a, tau)
    after = check_eval.evaluate_ours(robot, q, v, a, tau, with_derivatives=False)
    assert set(after) == set(before)
    scales = _scales(robot, q, v, a)
    tol = sum_rtol(len(robot.bodies))
    for name, floor in CHECK_FLOOR.items():
        assert after[name].shape == before[name].shape, name
        err = rel_err(after[name], before[name], scales[floor])
        assert err <= tol, f"{name}: after vs before rel err {err:.3g} > {tol:.3g}"
    qdd_a, qdd_b = after["forward_dynamics"], before["forward_dynamics"]
    assert np.array_equal(np.isnan(qdd_a), np.isnan(qdd_b))
    if not np.any(np.isnan(qdd_b)):
        resid = np.einsum("bij,bj->bi", before["mass_matrix"], qdd_a) + before["bias_forces"] - tau
        floor = scales["D"] * float(np.linalg.norm(qdd_a)) + scales["force"]
        assert float(np.linalg.norm(resid)) <= (tol + robot.nv * SOLVE_RTOL_PER_DOF) * floor


@settings(max_examples=20)
@given(data=st.data(), floating=st.booleans())
def test_check_values_unchanged_on_random_trees(data: st.DataObject, floating: bool) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    _assert_check_values_unchanged(robot, *_draw_batch(data, robot))


@pytest.mark.engines
@pytest.mark.parametrize("name", ["panda", "talos", "solo12"])
def test_check_values_unchanged_on_standard_robots(name: str) -> None:
    robot = _standard_robot(name)
    _assert_check_values_unchanged(robot, *_standard_states(robot, 6, seed=4))


def _massless_tip(robot: Robot) -> Robot:
    """``robot`` with its last body massless and without inertia: D is singular."""
    last = robot.bodies[-1]
    bodies = (*robot.bodies[:-1], Body(last.name, 0.0, last.com, np.zeros((3, 3)), last.links))
    return robot.replace(bodies=bodies, armature=None)


def test_singular_mass_matrix() -> None:
    """A massless leaf: ``evaluate`` with τ raises as ``forward_dynamics`` does; the
    check's dict gets NaN q̈ and every other value, as before."""
    robot = _massless_tip(_two_link())
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, (4, robot.nq))
    v, a = rng.normal(size=(2, 4, robot.nv))
    tau = np.zeros((4, robot.nv))
    with pytest.raises(SingularMassMatrixError):
        mtr_dyn.evaluate(robot, q, v, a, tau)
    _assert_check_values_unchanged(robot, q, v, a, tau)
    after = check_eval.evaluate_ours(robot, q, v, a, tau, with_derivatives=False)
    assert np.all(np.isnan(after["forward_dynamics"]))
    assert np.all(np.isfinite(after["mass_matrix"]))


def _two_link(floating: bool = False) -> Robot:
    """Two revolute links with offset coms on a fixed (or free-flying) base."""
    from mtr_dyn.io.urdf import robot_from_urdf_text

    inertia = '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>'
    link = (
        '<link name="{0}"><inertial><origin xyz="0.1 0 0.3"/><mass value="{1}"/>{2}'
        "</inertial></link>"
    )
    joint = (
        '<joint name="{0}" type="revolute"><parent link="{1}"/><child link="{2}"/>'
        '<origin xyz="0 0 0.5"/><axis xyz="{3}"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
    )
    urdf = (
        '<robot name="two">'
        + link.format("base", 1.0, inertia)
        + link.format("arm", 2.0, inertia)
        + link.format("tip", 1.5, inertia)
        + joint.format("j1", "base", "arm", "0 1 0")
        + joint.format("j2", "arm", "tip", "1 0 0")
        + "</robot>"
    )
    return robot_from_urdf_text(urdf, floating, file="two.urdf")


# ------------------------------------------------------------------- threads --
@pytest.mark.parametrize("numba", PATHS)
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
def test_threads_give_the_same_bits(
    numba: bool, floating: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    """threads=1 and threads=2 on a batch that is split (≥ 2 × MIN_STATES_PER_THREAD)."""
    _use_path(monkeypatch, numba)
    robot = _two_link(floating)
    B = 2 * MIN_STATES_PER_THREAD + 3
    rng = np.random.default_rng(2)
    q = np.array([mtr_dyn.random_configuration(robot, rng) for _ in range(B)])
    v, a, tau = rng.normal(size=(3, B, robot.nv))
    one = mtr_dyn.evaluate(robot, q, v, a, tau, threads=1)
    two = mtr_dyn.evaluate(robot, q, v, a, tau, threads=2)
    for name in ("D", "coriolis", "gravity", "bias", "tau", "qdd", "jacobians"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name
    for name in ("kinetic_energy", "potential_energy"):
        assert np.array_equal(getattr(one, name), getattr(two, name)), name


@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
def test_empty_batch_gives_empty_fields(floating: bool) -> None:
    robot = _two_link(floating)
    zeros = np.zeros((0, robot.nv))
    terms = mtr_dyn.evaluate(robot, np.zeros((0, robot.nq)), zeros, zeros, zeros)
    n, L = robot.nv, len(terms.links)
    assert terms.D.shape == (0, n, n) and terms.qdd.shape == terms.tau.shape == (0, n)
    assert terms.jacobians.shape == (0, 6 * L, n) and terms.potential_energy.shape == (0,)
