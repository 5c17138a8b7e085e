"""Numeric input and output rules of every public function (issue 10, items 4, 6, 11,
12, 14, 15, 16): see :mod:`mtr_dyn.model.state`.

* every numeric argument is a finite real array: complex (whose imaginary part
  would be dropped), text, bool and objects are refused with StateError;
* a bad entry is reported as ``q[3]`` (single state) or ``q[1, 3]`` (batch), the
  value as plain ``nan``;
* a batch of B = 0 states gives an empty result of the right shape;
* a result is never non-finite: an input that overflows is a StateError naming it;
* bad tolerances and dampings are StateErrors, not numpy's errors.

Unknown names, singular D and rotations: tests/test_errors.py; neutral
and random q: tests/model/test_configuration.py.

The ``CALLS`` table names every public numeric function with good arguments; a
test checks that no function of ``mtr_dyn.__all__`` is missing from it.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from helpers.paths import TESTS
from helpers.small_tree import TIP, fixed_q, tree

import mtr_dyn
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath

Args = dict[str, np.ndarray]

FAR_URDF = TESTS / "data" / "far_joint_origin.urdf"


@dataclass(frozen=True)
class Call:
    """A public function with good arguments for a robot.

    ``args(robot)`` gives the numeric arguments of one state (or one matrix);
    ``batched`` are the ones that take a leading batch axis.
    """

    fn: Callable[..., object]
    args: Callable[[mtr_dyn.Robot], Args]
    batched: tuple[str, ...]


def _state(robot: mtr_dyn.Robot) -> Args:
    rng = np.random.default_rng(11)
    return {
        "q": fixed_q(robot),
        "qd": rng.uniform(-1, 1, robot.nv),
        "qdd": rng.uniform(-1, 1, robot.nv),
        "tau": rng.uniform(-1, 1, robot.nv),
        "wrench": rng.uniform(-1, 1, 6),
        "point": np.array([0.01, 0.02, 0.03]),
    }


def _pick(*names: str) -> Callable[[mtr_dyn.Robot], Args]:
    return lambda robot: {k: v for k, v in _state(robot).items() if k in names}


def _J(robot: mtr_dyn.Robot) -> np.ndarray:
    return np.random.default_rng(3).normal(size=(6, 7))


def _target(robot: mtr_dyn.Robot) -> np.ndarray:
    q = fixed_q(robot)
    q[robot.base_nq :] += 0.1
    return mtr_dyn.link_pose(robot, q, TIP)


def _ik_numbers(res: mtr_dyn.IKResult) -> np.ndarray:
    return np.concatenate([res.q, [res.position_error, res.rotation_error]])


def _terms_numbers(t: mtr_dyn.Terms) -> np.ndarray:
    """Every numeric field of ``t``, flattened per state and joined: (…, k)."""
    fields = (t.D, t.coriolis, t.gravity, t.bias, t.tau, t.qdd, t.jacobians,
              t.kinetic_energy[..., None], t.potential_energy[..., None])  # fmt: skip
    lead = t.gravity.shape[:-1]
    # An explicit width, not -1: an empty batch has no size to infer it from.
    flat = [np.reshape(f, lead + (math.prod(f.shape[len(lead) :]),)) for f in fields]
    return np.concatenate(flat, axis=-1)


S = ("q", "qd", "qdd", "tau", "wrench")  # the state arguments that take a batch axis
CALLS: dict[str, Call] = {
    "mass_matrix": Call(lambda r, q: dyn.mass_matrix(r, q), _pick("q"), S),
    "mass_matrix_derivatives": Call(
        lambda r, q: dyn.mass_matrix_derivatives(r, q), _pick("q"), S
    ),
    "christoffel": Call(lambda r, q: dyn.christoffel(r, q), _pick("q"), S),
    "coriolis_matrix": Call(lambda r, q, qd: dyn.coriolis_matrix(r, q, qd), _pick("q", "qd"), S),
    "mass_matrix_rate": Call(lambda r, q, qd: dyn.mass_matrix_rate(r, q, qd), _pick("q", "qd"), S),
    "gravity_vector": Call(lambda r, q: dyn.gravity_vector(r, q), _pick("q"), S),
    "gravity_derivatives": Call(
        lambda r, q: mtr_dyn.gravity_derivatives(r, q), _pick("q"), S
    ),
    "mass_matrix_second_derivatives": Call(
        lambda r, q: mtr_dyn.mass_matrix_second_derivatives(r, q), _pick("q"), S
    ),
    "coriolis_force_derivatives": Call(
        lambda r, q, qd: mtr_dyn.coriolis_force_derivatives(r, q, qd), _pick("q", "qd"), S
    ),
    "coriolis_force_velocity_derivatives": Call(
        lambda r, q, qd: mtr_dyn.coriolis_force_velocity_derivatives(r, q, qd),
        _pick("q", "qd"),
        S,
    ),
    # The derivative functions return tuples: joined along the last axis, (…, nv, k nv).
    "inverse_dynamics_derivatives": Call(
        lambda r, q, qd, qdd: np.concatenate(
            mtr_dyn.inverse_dynamics_derivatives(r, q, qd, qdd), axis=-1
        ),
        _pick("q", "qd", "qdd"),
        S,
    ),
    "inverse_dynamics_derivative_terms": Call(
        lambda r, q, qd, qdd: np.concatenate(
            mtr_dyn.inverse_dynamics_derivative_terms(r, q, qd, qdd), axis=-1
        ),
        _pick("q", "qd", "qdd"),
        S,
    ),
    "forward_dynamics_derivatives": Call(
        lambda r, q, qd, tau: np.concatenate(
            mtr_dyn.forward_dynamics_derivatives(r, q, qd, tau), axis=-1
        ),
        _pick("q", "qd", "tau"),
        S,
    ),
    "coriolis_forces": Call(lambda r, q, qd: dyn.coriolis_forces(r, q, qd), _pick("q", "qd"), S),
    "bias_forces": Call(lambda r, q, qd: dyn.bias_forces(r, q, qd), _pick("q", "qd"), S),
    "inverse_dynamics": Call(
        lambda r, q, qd, qdd: dyn.inverse_dynamics(r, q, qd, qdd), _pick("q", "qd", "qdd"), S
    ),
    "forward_dynamics": Call(
        lambda r, q, qd, tau: dyn.forward_dynamics(r, q, qd, tau), _pick("q", "qd", "tau"), S
    ),
    "kinetic_energy": Call(lambda r, q, qd: dyn.kinetic_energy(r, q, qd), _pick("q", "qd"), S),
    "potential_energy": Call(lambda r, q: dyn.potential_energy(r, q), _pick("q"), S),
    # evaluate returns a record: its numeric fields joined into one vector per state.
    "evaluate": Call(
        lambda r, q, qd, qdd, tau: _terms_numbers(mtr_dyn.evaluate(r, q, qd, qdd, tau)),
        _pick("q", "qd", "qdd", "tau"),
        S,
    ),
    "newton_euler": Call(
        lambda r, q, qd, qdd: mtr_dyn.newton_euler(r, q, qd, qdd), _pick("q", "qd", "qdd"), S
    ),
    "forward_kinematics": Call(  # always batched (documented): unbatch it here
        lambda r, q: mtr_dyn.forward_kinematics(r, q).com[0 if np.ndim(q) == 1 else slice(None)],
        _pick("q"),
        S,
    ),
    "link_pose": Call(lambda r, q: mtr_dyn.link_pose(r, q, TIP), _pick("q"), S),
    "com_positions": Call(lambda r, q: mtr_dyn.com_positions(r, q), _pick("q"), S),
    "geometric_jacobian": Call(
        lambda r, q, point: mtr_dyn.geometric_jacobian(r, q, TIP, point), _pick("q", "point"), S
    ),
    "link_jacobians": Call(lambda r, q: mtr_dyn.link_jacobians(r, q, [TIP, "d"]), _pick("q"), S),
    "joint_torques_from_wrench": Call(
        lambda r, q, wrench, point: mtr_dyn.joint_torques_from_wrench(r, q, TIP, wrench, point),
        _pick("q", "wrench", "point"),
        S,
    ),
    "static_recursion": Call(
        lambda r, q, wrench, point: mtr_dyn.static_recursion(r, q, TIP, wrench, point),
        _pick("q", "wrench", "point"),
        S,
    ),
    "solve_ik": Call(
        lambda r, q0, T_target: _ik_numbers(mtr_dyn.solve_ik(r, q0, TIP, T_target, max_steps=3)),
        lambda r: {"q0": fixed_q(r), "T_target": _target(r)},
        (),
    ),
    "pinv": Call(lambda r, J, rtol: mtr_dyn.pinv(J, rtol), lambda r: {"J": _J(r), "rtol": 1e-10},
                 ("J",)),
    "pinv_definition": Call(
        lambda r, J, rtol: mtr_dyn.pinv_definition(J, rtol),
        lambda r: {"J": _J(r), "rtol": np.float64(1e-10)},
        ("J",),
    ),
    "damped_pinv": Call(
        lambda r, J, damping: mtr_dyn.damped_pinv(J, damping),
        lambda r: {"J": _J(r), "damping": np.float64(0.1)},
        ("J",),
    ),
    "manipulability": Call(lambda r, J: mtr_dyn.manipulability(J), lambda r: {"J": _J(r)}, ("J",)),
    "condition_number": Call(
        lambda r, J: mtr_dyn.condition_number(J), lambda r: {"J": _J(r)}, ("J",)
    ),
    "singular_directions": Call(
        lambda r, J, rtol: mtr_dyn.singular_directions(J, rtol).sigma,
        lambda r: {"J": _J(r), "rtol": np.float64(1e-10)},
        ("J",),
    ),
    "elbow_determinant": Call(
        lambda r, a2, a3, q: mtr_dyn.elbow_determinant(a2, a3, q),
        lambda r: {"a2": np.float64(0.4), "a3": np.float64(0.3), "q": np.array([0.1, 0.2, 0.3])},
        ("q",),
    ),
    "wrist_singular": Call(
        lambda r, q5, atol: mtr_dyn.wrist_singular(q5, atol),
        lambda r: {"q5": np.array([0.0, 1.0]), "atol": np.float64(1e-9)},
        ("q5",),
    ),
    "neutral": Call(lambda r: mtr_dyn.neutral(r), lambda r: {}, ()),
    "random_configuration": Call(
        lambda r: mtr_dyn.random_configuration(r, np.random.default_rng(0)), lambda r: {}, ()
    ),
}

# Public callables of __all__ that take no numeric state, or belong to another
# module's tests: model building, URDF and DH I/O, inertia helpers, error classes.
NOT_NUMERIC_STATE = {
    "Body", "DHRow", "Finding", "Frame", "IKResult", "Joint", "Mimic", "Robot",
    "box_inertia", "cylinder_inertia", "inertia_findings", "parallel_axis", "rotate_inertia",
    "sphere_inertia", "from_dh", "to_urdf", "load", "load_urdf", "robot_from_urdf_text",
    "lock_joints",  # model building: its q_ref errors are tested in tests/model/test_reduction.py
    "load_mjcf", "load_model",
    "check",  # the cross-check: its samples/seed errors are tested in tests/test_check_api.py
    "compare",  # model against model: its argument errors are tested in tests/test_compare_api.py
}  # fmt: skip


FLOATING = pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])


def test_every_public_numeric_function_is_in_the_table() -> None:
    public = {
        name
        for name in mtr_dyn.__all__
        if callable(getattr(mtr_dyn, name))
        and not isinstance(getattr(mtr_dyn, name), type)
        and name not in NOT_NUMERIC_STATE
    }
    assert public - set(CALLS) == set()


@FLOATING
@pytest.mark.parametrize("name", sorted(CALLS))
def test_good_arguments_give_finite_results(name: str, floating: bool) -> None:
    robot = tree(floating)
    call = CALLS[name]
    out = np.asarray(call.fn(robot, **call.args(robot)))
    assert np.all(np.isfinite(out)) or name == "condition_number"


# ------------------------------------------------------------------- B = 0 -----
def _empty_batch(call: Call, args: Args) -> Args:
    return {k: (v[None][:0] if k in call.batched else v) for k, v in args.items()}


BATCHED = sorted(n for n, c in CALLS.items() if c.batched)


@pytest.mark.parametrize("path", ["numba", "numpy"])
@FLOATING
@pytest.mark.parametrize("name", BATCHED)
def test_an_empty_batch_gives_an_empty_result(
    name: str, floating: bool, path: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Both paths of mtr_dyn.dynamics.fast.dispatch (the environment switch is read per call).
    if path == "numpy":
        monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")
    else:
        monkeypatch.delenv(fastpath.NO_NUMBA_ENV, raising=False)
    robot = tree(floating)
    call = CALLS[name]
    args = call.args(robot)
    single = np.asarray(call.fn(robot, **args))
    empty = np.asarray(call.fn(robot, **_empty_batch(call, args)))
    assert empty.shape == (0,) + single.shape


@FLOATING
def test_configuration_helpers_take_size_zero(floating: bool) -> None:
    robot = tree(floating)
    assert mtr_dyn.neutral(robot, 0).shape == (0, robot.nq)
    assert mtr_dyn.random_configuration(robot, np.random.default_rng(0), 0).shape == (0, robot.nq)


# ------------------------------------------------- complex, text and objects --
NOT_REAL: dict[str, Callable[[np.ndarray], object]] = {
    "complex": lambda x: np.asarray(x) + 1e-3j,
    "complex_zero_imaginary": lambda x: np.asarray(x).astype(complex),
    "numeric_text": lambda x: np.asarray(x).astype(str),
    "bool": lambda x: np.ones(np.shape(x), dtype=bool),
    "objects": lambda x: np.asarray(x).astype(object),
}


def _arguments() -> list[tuple[str, str]]:
    robot = tree(False)
    return [(name, arg) for name in sorted(CALLS) for arg in CALLS[name].args(robot)]


@pytest.mark.parametrize("kind", sorted(NOT_REAL))
@pytest.mark.parametrize(("name", "arg"), _arguments())
def test_non_real_input_is_a_state_error(name: str, arg: str, kind: str) -> None:
    robot = tree(True)
    call = CALLS[name]
    args = call.args(robot)
    args[arg] = NOT_REAL[kind](args[arg])
    with pytest.raises(mtr_dyn.StateError, match=rf"\b{arg}\b.*not real numeric"):
        call.fn(robot, **args)


@pytest.mark.parametrize(("name", "arg"), _arguments())
def test_text_is_a_state_error(name: str, arg: str) -> None:
    robot = tree(False)
    call = CALLS[name]
    args = call.args(robot)
    args[arg] = "abc"
    with pytest.raises(mtr_dyn.StateError, match=rf"\b{arg}\b"):
        call.fn(robot, **args)


# ---------------------------------------------------- where the bad entry is --
def test_nan_in_a_single_state_is_reported_at_its_index() -> None:
    robot = tree(False)
    q = fixed_q(robot)
    q[2] = np.nan
    with pytest.raises(mtr_dyn.StateError) as info:
        mtr_dyn.mass_matrix(robot, q)
    msg = str(info.value)
    assert "non-finite entry nan at q[2]" in msg and "np.float64" not in msg


def test_nan_in_a_batch_is_reported_at_row_and_column() -> None:
    robot = tree(False)
    q = np.tile(fixed_q(robot), (4, 1))
    q[3, 1] = -np.inf
    with pytest.raises(mtr_dyn.StateError, match=r"non-finite entry -inf at q\[3, 1\]"):
        mtr_dyn.mass_matrix(robot, q)


def test_nan_in_a_matrix_is_reported_at_its_index() -> None:
    J = np.ones((2, 6, 7))
    J[1, 4, 5] = np.nan
    with pytest.raises(mtr_dyn.StateError, match=r"J has a non-finite entry nan at J\[1, 4, 5\]"):
        mtr_dyn.pinv(J)


# ------------------------------------------------------ never a non-finite result --
def _huge(robot: mtr_dyn.Robot, name: str, value: float) -> np.ndarray:
    """q: the prismatic joint jb at ``value`` (m); v, a, tau: ``value`` on the revolute
    joint ja (a prismatic rate alone causes no centrifugal force to overflow)."""
    if name in ("q", "q0"):
        q = fixed_q(robot)
        q[robot.base_nq + robot.joint_index("jb")] = value
        return q
    x = np.zeros(robot.nv)
    x[robot.base_nv + robot.joint_index("ja")] = value
    return x


HUGE = {"q": 1e300, "q0": 1e300, "qd": 1e200, "qdd": 1e300, "tau": 1e300}


# numpy warns on the way to the overflow; the StateError is what is tested.
@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@FLOATING
@pytest.mark.parametrize(("name", "arg"), [(n, a) for n, a in _arguments() if a in HUGE])
def test_overflowing_input_is_refused_or_gives_finite_results(
    name: str, arg: str, floating: bool
) -> None:
    robot = tree(floating)
    call = CALLS[name]
    args = call.args(robot)
    args[arg] = _huge(robot, arg, HUGE[arg])
    try:
        out = np.asarray(call.fn(robot, **args))
    except mtr_dyn.StateError as exc:
        assert f"max |{arg}| = {HUGE[arg]:.3g}" in str(exc)  # the input that overflowed
    else:
        assert np.all(np.isfinite(out))


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize(
    ("call", "arg", "index"),
    [
        (lambda r, q, v: mtr_dyn.mass_matrix(r, q), "q", "q[1]"),
        (lambda r, q, v: mtr_dyn.bias_forces(r, q, v), "qd", "qd[0]"),
        (lambda r, q, v: mtr_dyn.kinetic_energy(r, q, v), "qd", "qd[0]"),
    ],
)
def test_the_overflowing_input_is_named(call, arg: str, index: str) -> None:
    robot = tree(False)
    q, v = fixed_q(robot), np.zeros(robot.nv)
    if arg == "q":
        q = _huge(robot, "q", 1e300)
    else:
        v = _huge(robot, "qd", 1e200)
    with pytest.raises(mtr_dyn.StateError, match=rf"overflowed float64.*{re.escape(index)}"):
        call(robot, q, v)


def test_a_non_finite_model_gravity_cannot_be_built() -> None:
    """A model cannot carry a non-finite gravity (the Robot refuses it), so no result
    can be computed from one: the guard is at construction."""
    with pytest.raises(mtr_dyn.ModelError, match="gravity"):
        tree(False).replace(gravity=np.array([np.nan, 0.0, 0.0]))


# ------------------------------------------------------- tolerances and damping --
@pytest.mark.parametrize("rtol", [math.nan, -1.0, math.inf, 1.0, 1e-10 + 0j, "1e-10", None])
@pytest.mark.parametrize("fn", [mtr_dyn.pinv, mtr_dyn.pinv_definition, mtr_dyn.singular_directions])
def test_a_bad_rtol_is_a_state_error(fn, rtol) -> None:
    with pytest.raises(mtr_dyn.StateError, match="rtol"):
        fn(np.eye(3), rtol)


def test_rtol_bounds_are_accepted() -> None:
    np.testing.assert_array_equal(mtr_dyn.pinv(np.eye(2), 0.0), np.eye(2))
    np.testing.assert_array_equal(mtr_dyn.pinv(np.diag([1.0, 1e-3]), 0.5), np.diag([1.0, 0.0]))


@pytest.mark.parametrize("damping", [np.zeros(4), np.zeros((2, 2)), -0.1, math.nan, 0.1j])
def test_a_bad_damping_is_a_state_error(damping) -> None:
    with pytest.raises(mtr_dyn.StateError, match="damping"):
        mtr_dyn.damped_pinv(np.ones((3, 6, 7)), damping)


def test_damping_per_matrix_is_accepted() -> None:
    J = np.random.default_rng(0).normal(size=(3, 6, 7))
    out = mtr_dyn.damped_pinv(J, np.array([0.1, 0.2, 0.3]))
    np.testing.assert_array_equal(out[2], mtr_dyn.damped_pinv(J[2], 0.3))


@pytest.mark.parametrize(
    "J", [np.array([[1.0, 2.0], [2.0, 4.0]]), np.zeros((2, 3)), np.ones((6, 3))],
    ids=["rank_1", "zero", "tall"],
)
def test_undamped_pinv_of_a_rank_deficient_J_is_a_state_error(J) -> None:
    with pytest.raises(mtr_dyn.StateError, match="rank deficient.*damping is 0.0"):
        mtr_dyn.damped_pinv(J, 0.0)


def test_a_damping_whose_square_underflows_is_refused_on_a_singular_J() -> None:
    with pytest.raises(mtr_dyn.StateError, match="rank deficient"):
        mtr_dyn.damped_pinv(np.array([[1.0, 2.0], [2.0, 4.0]]), 1e-200)


# Scaling J by 2^k scales J⁺ by 2^-k exactly, so tiny and huge J give the exact
# scaled pseudo-inverse (σ = 2^-1000 ≈ 1e-301 and 2^1000 ≈ 1e301).
@pytest.mark.filterwarnings("error")  # nor does the validation of 2^1000 warn
@pytest.mark.parametrize("k", [-1000, 1000])
def test_definition_and_damped_forms_are_scale_free(k: int) -> None:
    A = np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 1.0]])
    scale = math.ldexp(1.0, k)
    np.testing.assert_array_equal(
        mtr_dyn.pinv_definition(A * scale), mtr_dyn.pinv_definition(A) / scale
    )
    np.testing.assert_array_equal(
        mtr_dyn.damped_pinv(A * scale, 0.1 * scale), mtr_dyn.damped_pinv(A, 0.1) / scale
    )


@pytest.mark.filterwarnings("error")
def test_pinv_definition_of_1e_300_identity() -> None:
    # 1e-300 is not a power of two: the result is 1/1e-300 to round-off.
    out = mtr_dyn.pinv_definition(1e-300 * np.eye(3))
    np.testing.assert_allclose(out * 1e-300, np.eye(3), rtol=4 * np.finfo(float).eps, atol=0)


def test_pinv_of_a_subnormal_J_is_refused_not_inf() -> None:
    with pytest.raises(mtr_dyn.StateError, match="pinv overflowed"):
        mtr_dyn.pinv(np.diag([1e-310, 1e-310]))


@pytest.mark.parametrize("atol", [-1.0, math.nan, 1j])
def test_a_bad_wrist_tolerance_is_a_state_error(atol) -> None:
    with pytest.raises(mtr_dyn.StateError, match="atol"):
        mtr_dyn.wrist_singular(0.1, atol)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_an_overflowing_model_number_is_named() -> None:
    # Moderate inputs, a joint origin at 1e300 m behind a revolute joint: D overflows.
    with open(FAR_URDF) as f:
        robot = mtr_dyn.robot_from_urdf_text(f.read(), False, file="far.urdf")
    with pytest.raises(mtr_dyn.StateError, match=r"largest joint origin 1e\+300 m \(joint 'j2'\)"):
        mtr_dyn.mass_matrix(robot, [0.1, 0.2])
