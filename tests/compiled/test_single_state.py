"""The single-state path (mtr_dyn.compiled.single_state) gives the full path's results and
refuses
what the full path refuses.

* Values. D (the batch kernel's loop, today the same bits; the batch D kernel may
  change), the Jacobian (forward kinematics along the root path) and C(q, q̇) (prefix
  and suffix sums instead of the (n, n, n) tensor) are loops over the same per-body
  terms as the batch path: they agree to the round-off of a sum of per-body terms,
  :func:`sum_rtol`, relative to the scale of the terms (masses × lengths² × rates, as
  in tests/dynamics/fast/test_dispatch.py).
* Inputs. For any input, the fast path either declines (None: the public function
  then runs its full gate, which raises the documented error) or returns the full
  path's value; it never returns a value where the full path raises.
"""

from __future__ import annotations

from unittest import mock

import numpy as np
import pytest
from helpers.strategies import ball_robots, robots, states
from helpers.tolerances import rel_err, sum_rtol
from hypothesis import given, settings
from hypothesis import strategies as st

from mtr_dyn.compiled import numba_switch as _env
from mtr_dyn.compiled import single_state
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.errors import StateError
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.kinematics.jacobian import geometric_jacobian
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import QUATERNION_NORM_TOL, quaternion_blocks

needs_numba = pytest.mark.skipif(
    not fastpath.numba_available() or _env.numba_switched_off(),
    reason="numba is not installed (extra 'fast': pip install -e '.[fast]') or "
    "MTR_DYN_NO_NUMBA switches it off",
)


def _scale(robot: Robot, q: np.ndarray, v: np.ndarray) -> tuple[float, float]:
    """``(M L² + Σ tr I, that × |v|²)``: the size of the terms summed in D and in C q̇ /
    C (L: the largest com distance from a column origin, plus 1 m)."""
    kin = forward_kinematics_batch(robot, q[None])
    origins = np.concatenate([kin.p[:, :1], kin.o], axis=1)
    L = 1.0 + float(np.abs(kin.com[:, :, None] - origins[:, None]).max())
    inertia = robot.mass * L**2 + sum(float(np.trace(b.inertia)) for b in robot.bodies)
    return inertia, inertia * (1.0 + float(np.linalg.norm(v)) ** 2)


@needs_numba
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=25)
@given(data=st.data())
def test_single_state_equals_full_path(floating: bool, data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    q, v, _ = data.draw(states(robot), label="state")
    fD, fC = _scale(robot, q, v)
    tol = sum_rtol(len(robot.bodies))
    # A batch of one goes the full path (it is not a plain vector).
    D = single_state.mass_matrix(robot, q)
    assert D is not None
    assert rel_err(D, dyn.mass_matrix(robot, q[None])[0], fD) <= tol
    C = single_state.coriolis_matrix(robot, q, v)
    assert C is not None
    # The reference: the Christoffel tensor route (batches go the compiled entry too).
    C_ref = dyn.coriolis_matrix_tensor(robot, q[None], v[None])[0]
    assert rel_err(C, C_ref, fC) <= tol
    C_batch = dyn.coriolis_matrix(robot, np.stack([q, q]), np.stack([v, v]))
    assert rel_err(C_batch[1], C_ref, fC) <= tol
    # C is the Christoffel C: C q̇ is the bias and Ḋ − 2C is skew (by the ref's Ḋ).
    assert rel_err(C @ v, dyn.coriolis_forces(robot, q[None], v[None])[0], fC) <= tol
    N = dyn.mass_matrix_rate(robot, q[None], v[None])[0] - 2 * C
    assert rel_err(N + N.T, np.zeros_like(N), fC) <= tol
    link = data.draw(st.sampled_from(robot.link_names), label="link")
    point = data.draw(st.sampled_from([None, np.array([0.1, -0.2, 0.3])]), label="point")
    J = single_state.geometric_jacobian(robot, q, link, point)
    assert J is not None
    J_ref = geometric_jacobian(robot, q[None], link, None if point is None else list(point))[0]
    L = 1.0 + float(np.abs(J_ref).max())
    assert rel_err(J, J_ref, L) <= tol


@needs_numba
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_standard_robots(name: str) -> None:
    pytest.importorskip("example_robot_data")
    from mtr_dyn.io.registry import load

    robot = load(name)
    rng = np.random.default_rng(3)
    q = np.zeros(robot.nq)
    q[robot.base_nq :] = rng.uniform(-np.pi, np.pi, robot.n_joints)
    if robot.floating_base:
        quat = rng.normal(size=4)
        q[0:3], q[3:7] = rng.normal(size=3), quat / np.linalg.norm(quat)
    v = rng.normal(size=robot.nv)
    fD, fC = _scale(robot, q, v)
    tol = sum_rtol(len(robot.bodies))
    assert rel_err(dyn.mass_matrix(robot, q), dyn.mass_matrix(robot, q[None])[0], fD) <= tol
    C = dyn.coriolis_matrix(robot, q, v)
    assert rel_err(C, dyn.coriolis_matrix_tensor(robot, q[None], v[None])[0], fC) <= tol
    assert rel_err(dyn.coriolis_matrix(robot, q[None], v[None])[0], C, fC) <= tol
    for link in robot.link_names:
        J = geometric_jacobian(robot, q, link)
        J_ref = geometric_jacobian(robot, q[None], link)[0]
        assert rel_err(J, J_ref, 1.0 + float(np.abs(J_ref).max())) <= tol


# ------------------------------------------------------------ input checks --
# Inputs the full path accepts (integers, float32, lists, strided or read-only arrays)
# are converted and computed by the same formulas; a fast path that takes them must
# agree to the round-off of the robots drawn here (≤ 5 bodies, masses ≤ 1e2 kg),
# well inside the 1e-6 of a float32 input's own rounding, which both paths share.
VALUE_RTOL = sum_rtol(5)


def _bad_inputs(n: int) -> st.SearchStrategy[tuple[str, object]]:
    """Inputs for a length-n vector argument, each with what it is: the plain case,
    wrong shapes, dtypes and layouts, non-finite entries, Python containers."""
    good = st.lists(st.floats(-3, 3), min_size=n, max_size=n).map(np.array)

    def poison(x: np.ndarray, i: int, value: float) -> np.ndarray:
        y = x.copy()
        y[i % n] = value
        return y

    cases = [
        good.map(lambda x: ("plain", x)),
        st.tuples(good, st.integers(0, 10**6), st.sampled_from([np.nan, np.inf, -np.inf])).map(
            lambda t: ("non-finite", poison(*t))
        ),
        st.integers(0, 3).map(lambda k: ("shape", np.zeros(n + k + 1 if k else max(n - 1, 0)))),
        good.map(lambda x: ("2-D", x[None])),
        good.map(lambda x: ("column", x[:, None])),
        good.map(lambda x: ("float32", x.astype(np.float32))),
        good.map(lambda x: ("int", np.round(x).astype(np.int64))),
        good.map(lambda x: ("bool", x > 0)),
        good.map(lambda x: ("complex", x + 1j)),
        good.map(lambda x: ("object", x.astype(object))),
        good.map(lambda x: ("big-endian", x.astype(">f8"))),
        good.map(lambda x: ("strided", np.repeat(x, 2)[::2])),
        good.map(lambda x: ("list", list(x))),
        good.map(lambda x: ("read-only", _read_only(x))),
        st.just(("scalar", np.float64(1.0))),
        st.just(("text", "0.1")),
        st.just(("none", None)),
    ]
    return st.one_of(*cases)


def _read_only(x: np.ndarray) -> np.ndarray:
    x = x.copy()
    x.setflags(write=False)
    return x


def _outcome(fn, *args) -> tuple:  # noqa: ANN001
    """``("value", x)`` or ``("error", type, message)`` of a call."""
    try:
        return ("value", fn(*args))
    except StateError as exc:
        return ("error", type(exc), str(exc))


def _full(fn, *args) -> tuple:  # noqa: ANN001
    """The outcome of the public function with the single-state path switched off
    (every call then runs the full gate, as before this path existed)."""
    with mock.patch.object(single_state, "_ready", lambda robot: None):
        return _outcome(fn, *args)


def _check_fast(fast: np.ndarray | None, full: tuple, public: tuple, what: str) -> None:
    """The fast path declines where the full one raises, and the public function
    raises the same error; where the full path computes, all three agree."""
    if full[0] == "error":
        assert fast is None, f"{what}: fast path returned a value where the full one raises {full}"
        assert public == full, what
        return
    assert public[0] == "value", what
    scale = 1.0 + float(np.abs(full[1]).max())
    for got in (fast, public[1]):
        if got is not None:
            assert rel_err(got, full[1], scale) <= VALUE_RTOL, what


@needs_numba
@settings(max_examples=60)
@given(data=st.data())
def test_fast_gate_refuses_what_the_full_gate_refuses(data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=5), label="robot")
    q0, v0, _ = data.draw(states(robot), label="state")
    kind_q, q = data.draw(_bad_inputs(robot.nq), label="q")
    kind_v, v = data.draw(_bad_inputs(robot.nv), label="qd")
    if kind_q == "plain" and robot.floating_base:  # keep the quaternion unit, or break it
        q = q.copy()
        q[3:7] = q0[3:7] * data.draw(st.sampled_from([1.0, 1.0 + 1e-3]), label="norm")
    link = robot.link_names[-1]
    point = v[:3] if kind_v == "plain" and robot.nv >= 3 else v  # a 3-vector, or a bad one
    checks = {
        "D": (single_state.mass_matrix, dyn.mass_matrix, (q,)),
        "C": (single_state.coriolis_matrix, dyn.coriolis_matrix, (q, v)),
        "J": (
            lambda r, x, p: single_state.geometric_jacobian(r, x, link, p),
            lambda r, x, p: geometric_jacobian(r, x, link, p),
            (q, point),
        ),
    }
    for what, (fast, public, args) in checks.items():
        full, pub = _full(public, robot, *args), _outcome(public, robot, *args)
        _check_fast(fast(robot, *args), full, pub, f"{what}: q {kind_q}, 2nd argument {kind_v}")


@needs_numba
@settings(max_examples=40)
@given(data=st.data())
def test_quaternion_norm_is_checked_as_by_the_full_gate(data: st.DataObject) -> None:
    """Plain float64 q of a floating robot whose quaternion is scaled by 1 ± δ, δ on
    both sides of QUATERNION_NORM_TOL: accepted and normalised, or refused, as the
    full gate does."""
    robot, _ = data.draw(robots(max_bodies=4, floating_base=True), label="robot")
    q, v, _ = data.draw(states(robot), label="state")
    delta = data.draw(st.sampled_from([0.0, 0.5, 0.99, 1.01, 2.0, 1e3]), label="δ / tol")
    sign = data.draw(st.sampled_from([1.0, -1.0]), label="sign")
    q = q.copy()
    q[3:7] *= 1.0 + sign * delta * QUATERNION_NORM_TOL
    link = robot.link_names[-1]
    for fast, public, args in (
        (single_state.mass_matrix, dyn.mass_matrix, (q,)),
        (single_state.coriolis_matrix, dyn.coriolis_matrix, (q, v)),
        (lambda r, x: single_state.geometric_jacobian(r, x, link, None),
         lambda r, x: geometric_jacobian(r, x, link), (q,)),
    ):  # fmt: skip
        full, pub = _full(public, robot, *args), _outcome(public, robot, *args)
        _check_fast(fast(robot, *args), full, pub, f"δ = {delta} tol")
        assert (full[0] == "error") == (delta > 1.0)


@needs_numba
@settings(max_examples=10)
@given(robot=ball_robots(max_bodies=4))
def test_ball_joints_take_the_full_path(robot: Robot) -> None:
    q = np.zeros(robot.nq)
    for start, _ in quaternion_blocks(robot):
        q[start + 3] = 1.0
    assert single_state.mass_matrix(robot, q) is None
    assert dyn.mass_matrix(robot, q).shape == (robot.nv, robot.nv)


def test_no_numba_environment_declines(monkeypatch: pytest.MonkeyPatch) -> None:
    from mtr_dyn.io.registry import load

    robot = load("panda") if _has_erd() else None
    if robot is None:
        pytest.skip("example_robot_data is not installed")
    q = np.zeros(robot.nq)
    monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")
    assert single_state.mass_matrix(robot, q) is None
    monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "0")
    assert (single_state.mass_matrix(robot, q) is None) == (not fastpath.numba_available())


def _has_erd() -> bool:
    try:
        import example_robot_data  # noqa: F401
    except ImportError:
        return False
    return True


@needs_numba
def test_unknown_link_raises_the_full_paths_error() -> None:
    from mtr_dyn.errors import UnknownNameError

    pytest.importorskip("example_robot_data")
    from mtr_dyn.io.registry import load

    robot = load("panda")
    q = np.zeros(robot.nq)
    assert single_state.geometric_jacobian(robot, q, "no_such_link", None) is None
    with pytest.raises(UnknownNameError):
        geometric_jacobian(robot, q, "no_such_link")


@pytest.mark.parametrize("value", ["1", "true", "yes", "0", "", "no", "TRUE"])
def test_environment_switch_is_read_at_each_call(
    monkeypatch: pytest.MonkeyPatch, value: str
) -> None:
    """The cheap read of MTR_DYN_NO_NUMBA (mtr_dyn.compiled.numba_switch) answers as
    os.environ does,
    right after each change."""
    import os

    from mtr_dyn.compiled import numba_switch as _env

    monkeypatch.delenv(_env.NO_NUMBA_ENV, raising=False)
    assert not _env.numba_switched_off()
    monkeypatch.setenv(_env.NO_NUMBA_ENV, value)
    assert _env.numba_switched_off() == (os.environ[_env.NO_NUMBA_ENV] in ("1", "true", "yes"))
    os.environ[_env.NO_NUMBA_ENV] = "1"
    assert _env.numba_switched_off()
    del os.environ[_env.NO_NUMBA_ENV]
    assert not _env.numba_switched_off()
