"""Numeric input and output rules of every public function (issue 10, items 4, 6, 11,
12, 14, 15, 16): see :mod:`mtr_dyn.state`.

* every numeric argument is a finite real array: complex (whose imaginary part
  would be dropped), text, bool and objects are refused with StateError;
* a bad entry is reported as ``q[3]`` (single state) or ``q[1, 3]`` (batch), the
  value as plain ``nan``;
* a batch of B = 0 states gives an empty result of the right shape;
* a result is never non-finite: an input that overflows is a StateError naming it;
* unknown link and joint names, singular mass matrices, bad tolerances and
  dampings are the package's errors, not numpy's or Python's;
* ``solve_ik`` and ``rotation_vector_from_matrix`` refuse what is not a rotation;
* ``neutral`` and ``random_configuration`` give admissible configurations.

The ``CALLS`` table names every public numeric function with good arguments; a
test checks that no function of ``mtr_dyn.__all__`` is missing from it.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from test_batching import _robot

import mtr_dyn
from mtr_dyn import dynamics as dyn
from mtr_dyn import fastpath
from mtr_dyn.rotations import matrix_from_quaternion, rotation_vector_from_matrix
from mtr_dyn.state import QUATERNION_NORM_TOL

Args = dict[str, np.ndarray]

# Link names of the test tree (tests/test_batching.py): "c" is the tip of the
# chain base -> a -> b -> c, "d" a fixed link merged into "a".
TIP = "c"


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
        "q": _q(robot),
        "qd": rng.uniform(-1, 1, robot.nv),
        "qdd": rng.uniform(-1, 1, robot.nv),
        "tau": rng.uniform(-1, 1, robot.nv),
        "wrench": rng.uniform(-1, 1, 6),
        "point": np.array([0.01, 0.02, 0.03]),
    }


def _q(robot: mtr_dyn.Robot) -> np.ndarray:
    """A fixed q away from singularities: joints at 0.3, base turned by 0.5 rad."""
    q = np.full(robot.nq, 0.3)
    if robot.floating_base:
        q[3:7] = [math.sin(0.25), 0.0, 0.0, math.cos(0.25)]
    return q


def _pick(*names: str) -> Callable[[mtr_dyn.Robot], Args]:
    return lambda robot: {k: v for k, v in _state(robot).items() if k in names}


def _J(robot: mtr_dyn.Robot) -> np.ndarray:
    return np.random.default_rng(3).normal(size=(6, 7))


def _target(robot: mtr_dyn.Robot) -> np.ndarray:
    q = _q(robot)
    q[robot.base_nq :] += 0.1
    return mtr_dyn.link_pose(robot, q, TIP)


def _ik_numbers(res: mtr_dyn.IKResult) -> np.ndarray:
    return np.concatenate([res.q, [res.position_error, res.rotation_error]])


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
        lambda r: {"q0": _q(r), "T_target": _target(r)},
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
    "sphere_inertia", "from_dh", "to_urdf", "load_urdf", "robot_from_urdf_text",
}  # fmt: skip


@functools.cache
def tree(floating: bool) -> mtr_dyn.Robot:
    return _robot(floating)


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
    # Both paths of mtr_dyn.fastpath (the environment switch is read per call).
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
    q = _q(robot)
    q[2] = np.nan
    with pytest.raises(mtr_dyn.StateError) as info:
        mtr_dyn.mass_matrix(robot, q)
    msg = str(info.value)
    assert "non-finite entry nan at q[2]" in msg and "np.float64" not in msg


def test_nan_in_a_batch_is_reported_at_row_and_column() -> None:
    robot = tree(False)
    q = np.tile(_q(robot), (4, 1))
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
        q = _q(robot)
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
    q, v = _q(robot), np.zeros(robot.nv)
    if arg == "q":
        q = _huge(robot, "q", 1e300)
    else:
        v = _huge(robot, "qd", 1e200)
    with pytest.raises(mtr_dyn.StateError, match=rf"overflowed float64.*{re.escape(index)}"):
        call(robot, q, v)


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize(
    "name", ["gravity_vector", "bias_forces", "inverse_dynamics", "newton_euler",
             "forward_dynamics"],
)  # fmt: skip
def test_a_non_finite_model_gravity_is_never_returned(name: str) -> None:
    robot = tree(False).replace(gravity=np.array([np.nan, 0.0, 0.0]))
    call = CALLS[name]
    expected = r"the model's gravity \[nan, 0.0, 0.0\] is not finite"
    with pytest.raises(mtr_dyn.StateError, match=expected):
        call.fn(robot, **call.args(robot))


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


# ------------------------------------------------------------ unknown names --
LINK_CALLS = {
    "link_pose": lambda r, q, link: mtr_dyn.link_pose(r, q, link),
    "geometric_jacobian": lambda r, q, link: mtr_dyn.geometric_jacobian(r, q, link),
    "link_jacobians": lambda r, q, link: mtr_dyn.link_jacobians(r, q, [TIP, link]),
    "solve_ik": lambda r, q, link: mtr_dyn.solve_ik(r, q, link, np.eye(4)),
    "joint_torques_from_wrench": lambda r, q, link: mtr_dyn.joint_torques_from_wrench(
        r, q, link, np.zeros(6)
    ),
    "static_recursion": lambda r, q, link: mtr_dyn.static_recursion(r, q, link, np.zeros(6)),
}


@pytest.mark.parametrize("name", sorted(LINK_CALLS))
def test_an_unknown_link_is_a_package_error_and_a_key_error(name: str) -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.UnknownNameError) as info:
        LINK_CALLS[name](robot, _q(robot), "cc")
    err = info.value
    assert isinstance(err, KeyError) and isinstance(err, mtr_dyn.MtrDynError)
    assert str(err) == (
        "robot 'tree' has no link 'cc' (did you mean 'c'?); links: base, a, b, c, d"
    )
    assert (err.robot, err.kind, err.name, err.suggestions) == ("tree", "link", "cc", ("c",))


def test_an_unknown_joint_is_a_package_error_and_a_key_error() -> None:
    with pytest.raises(KeyError) as info:
        tree(False).joint_index("JA")
    assert isinstance(info.value, mtr_dyn.UnknownNameError)
    assert "robot 'tree' has no joint 'JA'" in str(info.value) and "joints: ja, jb, jc" in str(
        info.value
    )


def test_a_non_string_link_name_is_an_unknown_name() -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.UnknownNameError, match="has no link 3"):
        robot.frame(3)  # type: ignore[arg-type]
    with pytest.raises(mtr_dyn.StateError, match="a list of link names"):
        mtr_dyn.link_jacobians(robot, _q(robot), "c")  # type: ignore[arg-type]


def test_a_long_list_of_names_is_cut() -> None:
    names = tuple(f"link_{i}" for i in range(1000))
    err = mtr_dyn.UnknownNameError.lookup("big", "link", "link_x", names)
    assert len(str(err)) < 1000 and "(1000 in all: robot.link_names)" in str(err)


# ------------------------------------------------------- singular mass matrix --
def _massless_tip() -> mtr_dyn.Robot:
    robot = tree(False)
    bodies = list(robot.bodies)
    bodies[-1] = dataclasses.replace(bodies[-1], mass=0.0, inertia=np.zeros((3, 3)))
    return robot.replace(bodies=tuple(bodies))


def test_forward_dynamics_with_a_massless_moving_body_names_it() -> None:
    robot = _massless_tip()
    with pytest.raises(mtr_dyn.SingularMassMatrixError) as info:
        mtr_dyn.forward_dynamics(robot, _q(robot), np.zeros(robot.nv), np.zeros(robot.nv))
    err = info.value
    assert isinstance(err, mtr_dyn.StateError) and isinstance(err, np.linalg.LinAlgError)
    msg = str(err)
    assert "dofs jc move no mass" in msg and "massless bodies: c" in msg


def test_a_singular_state_of_a_batch_is_located() -> None:
    robot = _massless_tip()
    q = np.tile(_q(robot), (3, 1))
    with pytest.raises(mtr_dyn.SingularMassMatrixError, match=r"state 0 of the batch"):
        mtr_dyn.forward_dynamics(robot, q, np.zeros(robot.nv), np.zeros(robot.nv))


def test_armature_makes_the_massless_body_solvable() -> None:
    robot = _massless_tip().replace(armature=np.full(3, 0.1))
    qdd = mtr_dyn.forward_dynamics(robot, _q(robot), np.zeros(3), np.zeros(3))
    assert np.all(np.isfinite(qdd))


# --------------------------------------------------------------- rotations ----
NOT_ROTATIONS = {
    "reflection": np.diag([1.0, 1.0, -1.0]),
    "zero": np.zeros((3, 3)),
    "two_identity": 2.0 * np.eye(3),
    "minus_identity": -np.eye(3),
    "shear": np.array([[1.0, 1e-3, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
}


@pytest.mark.parametrize("case", sorted(NOT_ROTATIONS))
def test_rotation_vector_refuses_non_rotations(case: str) -> None:
    with pytest.raises(mtr_dyn.StateError, match="not a rotation"):
        rotation_vector_from_matrix(NOT_ROTATIONS[case])


def test_rotation_vector_refuses_one_bad_matrix_of_a_batch() -> None:
    R = np.stack([np.eye(3), np.diag([1.0, 1.0, -1.0])])
    with pytest.raises(mtr_dyn.StateError, match=r"batch index \(1,\)"):
        rotation_vector_from_matrix(R)


@pytest.mark.parametrize("case", sorted(NOT_ROTATIONS))
def test_solve_ik_refuses_a_target_that_is_not_a_pose(case: str) -> None:
    robot = tree(False)
    T = np.eye(4)
    T[:3, :3] = NOT_ROTATIONS[case]
    with pytest.raises(mtr_dyn.StateError, match="rotation block of T_target is not a rotation"):
        mtr_dyn.solve_ik(robot, _q(robot), TIP, T)


@pytest.mark.parametrize("row", [[0, 0, 0, 0], [0, 0, 0, 2], [1, 0, 0, 1]])
def test_solve_ik_refuses_a_bad_last_row(row) -> None:
    robot = tree(False)
    T = np.eye(4)
    T[3] = row
    with pytest.raises(mtr_dyn.StateError, match="last row"):
        mtr_dyn.solve_ik(robot, _q(robot), TIP, T)


def test_solve_ik_accepts_a_rotation_within_the_tolerance() -> None:
    # A pose the arm reaches, written to 7 digits as in a text file: within
    # ROTATION_TOL of SO(3); the solver works on its nearest rotation and converges.
    from mtr_dyn.rotations import ROTATION_TOL
    from mtr_dyn.textbook import puma560

    robot = puma560()
    q_star = np.array([0.3, -0.5, 0.4, 0.8, -0.9, 0.2])
    T = np.round(mtr_dyn.link_pose(robot, q_star, "link6"), 7)
    err = np.max(np.abs(T[:3, :3].T @ T[:3, :3] - np.eye(3)))
    assert 1e-12 < err < ROTATION_TOL
    res = mtr_dyn.solve_ik(robot, q_star + 0.1, "link6", T)
    assert res.converged


@pytest.mark.parametrize(
    "kw", [{"tol_pos": math.nan}, {"tol_rot": -1.0}, {"step_limit": 0.0}, {"damping": math.inf},
           {"singular_threshold": 1j}, {"max_steps": 2.5}, {"max_steps": -1}],
    ids=lambda kw: "-".join(f"{k}={v}" for k, v in kw.items()),
)  # fmt: skip
def test_solve_ik_refuses_bad_parameters(kw) -> None:
    robot = tree(False)
    with pytest.raises(mtr_dyn.StateError, match=next(iter(kw))):
        mtr_dyn.solve_ik(robot, _q(robot), TIP, np.eye(4), **kw)


# ------------------------------------------------- neutral and random q ------
def _limited_robot() -> mtr_dyn.Robot:
    """The tree with a half-bounded revolute joint (ja: lower only) and its other
    joints as parsed (jb prismatic [-2, 2], jc continuous)."""
    robot = tree(True)
    joints = list(robot.joints)
    joints[0] = dataclasses.replace(joints[0], lower=0.5, upper=math.inf)
    return robot.replace(joints=tuple(joints))


def test_neutral_is_zero_with_the_identity_quaternion() -> None:
    expected = np.zeros(10)
    expected[6] = 1.0
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(True)), expected)
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(False)), np.zeros(3))
    np.testing.assert_array_equal(mtr_dyn.neutral(tree(True), 2), np.stack([expected] * 2))
    mtr_dyn.mass_matrix(tree(True), mtr_dyn.neutral(tree(True)))  # accepted


N_RANDOM = 4000


@pytest.fixture(scope="module")
def random_q() -> np.ndarray:
    return mtr_dyn.random_configuration(_limited_robot(), np.random.default_rng(2026), N_RANDOM)


def test_random_configurations_are_accepted_by_every_formula(random_q) -> None:
    robot = _limited_robot()
    D = mtr_dyn.mass_matrix(robot, random_q)
    assert D.shape == (N_RANDOM, robot.nv, robot.nv)
    assert np.all(np.linalg.eigvalsh(D)[:, 0] > 0)


# Shoemake's quaternion has norm sqrt((1 − u) + u) = 1 up to a few roundings.
UNIT_NORM_ATOL = 8 * np.finfo(float).eps


def test_random_quaternions_are_unit(random_q) -> None:
    norm = np.linalg.norm(random_q[:, 3:7], axis=1)
    assert np.max(np.abs(norm - 1.0)) <= UNIT_NORM_ATOL < QUATERNION_NORM_TOL


def test_random_joints_are_within_their_limits_or_the_documented_ranges(random_q) -> None:
    from mtr_dyn.configuration import UNBOUNDED_ANGLE_RANGE, UNBOUNDED_LENGTH_RANGE

    robot = _limited_robot()
    qj = random_q[:, robot.base_nq :]
    ranges = {
        "ja": (0.5, 0.5 + 2 * UNBOUNDED_ANGLE_RANGE),  # half-bounded: one turn from lower
        "jb": (-2.0, 2.0),  # the URDF limits
        "jc": (-UNBOUNDED_ANGLE_RANGE, UNBOUNDED_ANGLE_RANGE),  # continuous
    }
    for j, name in enumerate(robot.joint_names):
        lo, hi = ranges[name]
        assert np.all((lo <= qj[:, j]) & (qj[:, j] <= hi)), name
        # Uniform: the draws fill the range (4000 draws leave no gap of 1 % of it).
        assert np.min(qj[:, j]) - lo < 0.01 * (hi - lo) and hi - np.max(qj[:, j]) < 0.01 * (hi - lo)
    base = random_q[:, 0:3]
    assert np.all(np.abs(base) <= UNBOUNDED_LENGTH_RANGE)


def test_random_rotations_are_uniform_on_so3(random_q) -> None:
    # Haar measure on SO(3): the rotation angle θ has CDF F(θ) = (θ − sin θ)/π,
    # and E[R] = 0. Kolmogorov-Smirnov bound 1.95/√N is the 0.1 % level; the
    # seed is fixed, so the test is deterministic.
    R = matrix_from_quaternion(random_q[:, 3:7])
    theta = np.sort(np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)))
    F = (theta - np.sin(theta)) / np.pi
    ecdf = np.arange(1, N_RANDOM + 1) / N_RANDOM
    ks = max(np.max(ecdf - F), np.max(F - (ecdf - 1 / N_RANDOM)))
    assert ks < 1.95 / math.sqrt(N_RANDOM)
    # Each entry of R has variance 1/3: 5 standard deviations of the mean.
    assert np.max(np.abs(R.mean(axis=0))) < 5 * math.sqrt(1 / 3 / N_RANDOM)


def test_random_configuration_is_deterministic_for_a_seed() -> None:
    robot = _limited_robot()
    a = mtr_dyn.random_configuration(robot, np.random.default_rng(7), 5)
    b = mtr_dyn.random_configuration(robot, np.random.default_rng(7), 5)
    c = mtr_dyn.random_configuration(robot, np.random.default_rng(8), 5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert mtr_dyn.random_configuration(robot, np.random.default_rng(7)).shape == (robot.nq,)


@pytest.mark.parametrize("rng", [0, None, np.random.RandomState(0)])
def test_random_configuration_needs_a_generator(rng) -> None:
    with pytest.raises(mtr_dyn.StateError, match="numpy.random.Generator"):
        mtr_dyn.random_configuration(tree(False), rng)


@pytest.mark.parametrize("size", [-1, 2.5, "3", True])
def test_a_bad_size_is_a_state_error(size) -> None:
    with pytest.raises(mtr_dyn.StateError, match="size"):
        mtr_dyn.neutral(tree(False), size)


def test_limits_that_exclude_every_q_are_a_model_error() -> None:
    robot = tree(False)
    joints = list(robot.joints)
    joints[1] = dataclasses.replace(joints[1], lower=1.0, upper=-1.0)
    with pytest.raises(mtr_dyn.ModelError, match="jb.*lower limit 1.0 > upper limit -1.0"):
        mtr_dyn.random_configuration(robot.replace(joints=tuple(joints)), np.random.default_rng(0))


def test_signatures_are_typed() -> None:
    for fn in (mtr_dyn.neutral, mtr_dyn.random_configuration):
        sig = inspect.signature(fn)
        assert sig.return_annotation != inspect.Signature.empty
        assert all(p.annotation != inspect.Parameter.empty for p in sig.parameters.values())


# ------------------------------------------- against Pinocchio's own helpers --
ENGINE_ROBOTS = ["panda", "solo12", "talos"]  # fixed base; floating; 32 joints, other order


def _pin_q(robot: mtr_dyn.Robot, model, q: np.ndarray) -> np.ndarray:
    """Our q in Pinocchio's layout, joints matched by name (continuous: cos, sin)."""
    q_pin = np.zeros(model.nq)
    if robot.floating_base:
        q_pin[:7] = q[:7]
    for j, name in enumerate(robot.joint_names):
        jid = model.getJointId(name)
        iq, x = model.idx_qs[jid], q[robot.base_nq + j]
        q_pin[iq : iq + model.nqs[jid]] = [math.cos(x), math.sin(x)] if model.nqs[jid] == 2 else x
    return q_pin


@pytest.mark.engines
@pytest.mark.parametrize("name", ENGINE_ROBOTS)
def test_neutral_and_random_agree_with_pinocchio(name: str) -> None:
    import pinocchio as pin

    from mtr_dyn.robots import robot_record

    rec = robot_record(name)
    robot = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    model = (pin.buildModelFromUrdf(rec.urdf_path, pin.JointModelFreeFlyer())
             if rec.free_flyer else pin.buildModelFromUrdf(rec.urdf_path))  # fmt: skip
    np.testing.assert_array_equal(_pin_q(robot, model, mtr_dyn.neutral(robot)), pin.neutral(model))
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    one_dof = [model.idx_qs[model.getJointId(n)] for n in robot.joint_names
               if model.nqs[model.getJointId(n)] == 1]  # fmt: skip
    for q in mtr_dyn.random_configuration(robot, np.random.default_rng(4), 50):
        q_pin = _pin_q(robot, model, q)
        assert np.all((lo[one_dof] <= q_pin[one_dof]) & (q_pin[one_dof] <= hi[one_dof]))
        if robot.floating_base:
            assert abs(np.linalg.norm(q_pin[3:7]) - 1.0) <= UNIT_NORM_ATOL
