"""The check's derivative quantities (issue 14): absent quantities, the per-pair
finite-difference tolerance, and the fault "∂D term of ∂τ/∂q dropped".

The engines here are fakes around the real Pinocchio adapter (its nine quantities
are the real ones), whose derivative methods are ours, exact, computed before any
fault is put in place: so a pair compares ours (possibly faulty) with the right
values, whatever the engines' own derivatives do.
"""

from __future__ import annotations

import dataclasses
import sys
import types
from typing import Any

import numpy as np
import pytest

from mtr_dyn import validation as cc
from mtr_dyn.dynamics import derivatives
from mtr_dyn.dynamics import euler_lagrange as dynamics
from mtr_dyn.engines import QuantityUnavailable
from mtr_dyn.validation import check
from mtr_dyn.validation.faults import injection as faults
from mtr_dyn.validation.implementations import DEFAULT
from mtr_dyn.validation.results import DERIVATIVE_QUANTITIES, QUANTITIES

pytestmark = pytest.mark.engines

SAMPLES = 4
#: A fake finite-difference engine's error, relative: a tenth of the FD tolerance.
FD_ERROR_FRACTION = 0.1
#: The fake FD tolerance where the engines' derivative_methods module is absent.
FAKE_FD_RTOL = 1e-6
FAKE_FD_STEP = 1e-5

# Ours (a fault wraps the check's evaluate_ours, not mtr_dyn.dynamics.derivatives).
_GRAV = derivatives.gravity_derivatives


def _exact(robot: Any):
    def inv(q, v, a):
        return derivatives.inverse_dynamics_derivatives(robot, q, v, a)

    def fwd(q, v, tau):
        return derivatives.forward_dynamics_derivatives(robot, q, v, tau)

    return (lambda q: _GRAV(robot, q)), inv, fwd


class Proxy:
    """The real adapter, without derivative methods (an engine before issue 14)."""

    def __init__(self, real: Any, robot: Any, mode: str, method: str, scale: float = 0.0):
        self._real, self._mode, self._scale = real, mode, scale
        self.derivative_method = method
        self._g, self._inv, self._fwd = _exact(robot)

    def __getattr__(self, name: str) -> Any:
        # Not forwarded: private names, and the adapters' own derivatives.
        if name.startswith("_") or name in DERIVATIVE_QUANTITIES:
            raise AttributeError(name)
        return getattr(self._real, name)


class FakeEngine(Proxy):
    """The real adapter, with derivative methods as asked.

    ``mode``: "unavailable" (they raise QuantityUnavailable), "exact" (ours),
    "perturbed" (ours times 1 + ``scale``).
    """

    def _out(self, x: Any) -> Any:
        if self._mode == "unavailable":
            raise QuantityUnavailable("this fake has no derivatives of the dynamics")
        if isinstance(x, tuple):
            return tuple(np.asarray(b) * (1 + self._scale) for b in x)
        return np.asarray(x) * (1 + self._scale)

    def gravity_derivatives(self, q):
        return self._out(None) if self._mode == "unavailable" else self._out(self._g(q))

    def inverse_dynamics_derivatives(self, q, v, a):
        return self._out(None) if self._mode == "unavailable" else self._out(self._inv(q, v, a))

    def forward_dynamics_derivatives(self, q, v, tau):
        return self._out(None) if self._mode == "unavailable" else self._out(self._fwd(q, v, tau))


def fake(real: Any, robot: Any, mode: str, method: str, scale: float = 0.0) -> Proxy:
    """A :class:`Proxy` for mode "none", else a :class:`FakeEngine`."""
    return (Proxy if mode == "none" else FakeEngine)(real, robot, mode, method, scale)


@pytest.fixture()
def methods(monkeypatch) -> types.ModuleType:
    """The engines' derivative_methods module, or a fake of it where it is absent."""
    from mtr_dyn import engines

    try:
        from mtr_dyn.engines import derivative_methods as mod
    except ImportError:
        mod = types.ModuleType("mtr_dyn.engines.derivative_methods")
        mod.ANALYTICAL, mod.FINITE_DIFFERENCES = "analytical", "finite differences"
        mod.MUJOCO_FD_RTOL, mod.MUJOCO_FD_STEP = FAKE_FD_RTOL, FAKE_FD_STEP
        monkeypatch.setitem(sys.modules, mod.__name__, mod)
        monkeypatch.setattr(engines, "derivative_methods", mod, raising=False)
    return mod


def _wrapped(loader, make):
    def load(req):
        real = loader(req)
        return None if real is None else make(real, req.robot)

    return load


def _run(monkeypatch, robot_name: str, make, fault=None) -> cc.RobotResult:
    """check_robot on ``robot_name`` with Pinocchio only, wrapped by ``make(real, robot)``
    (the reference loaders of the Implementations handed to the check)."""
    base = DEFAULT if fault is None else fault.implementations()
    loaders = {
        kind: {name: _wrapped(loader, make) for name, loader in table.items()}
        for kind, table in base.reference_loaders.items()
    }
    impl = dataclasses.replace(base, reference_loaders=loaders, recipe=None)
    (src,) = cc.standard_sources([robot_name])
    return cc.check_robot(src, SAMPLES, 0, engines=("pinocchio",), implementations=impl)


def _by_quantity(res: cc.RobotResult) -> dict[str, cc.Comparison]:
    return {c.quantity: c for c in res.comparisons if c.pair == "mtr_dyn~pinocchio"}


def test_derivative_quantities_follow_forward_dynamics():
    i = QUANTITIES.index("forward_dynamics")
    assert QUANTITIES[i + 1 : i + 4] == DERIVATIVE_QUANTITIES
    assert set(DERIVATIVE_QUANTITIES) <= set(cc.TOLERANCES)


@pytest.mark.parametrize("mode", ["none", "unavailable"])
def test_absent_derivatives_are_not_compared_with_the_reason(monkeypatch, methods, mode):
    res = _run(monkeypatch, "panda", lambda real, robot: fake(
        real, robot, mode, methods.ANALYTICAL))
    assert res.status == "agree", (res.error, res.findings)
    compared = _by_quantity(res)
    assert not set(DERIVATIVE_QUANTITIES) & set(compared)
    assert set(QUANTITIES) - set(DERIVATIVE_QUANTITIES) <= set(compared)
    skipped = {n["quantity"]: n["reason"] for n in res.not_compared}
    assert set(skipped) == set(DERIVATIVE_QUANTITIES)
    said = "has no gravity_derivatives method" if mode == "none" else "this fake has no"
    assert said in skipped["gravity_derivatives"]
    assert set(res.quantities_unavailable["pinocchio"]) == set(DERIVATIVE_QUANTITIES)


def test_exact_derivatives_are_compared_within_the_default_tolerance(monkeypatch, methods):
    res = _run(monkeypatch, "solo12", lambda real, robot: fake(
        real, robot, "exact", methods.ANALYTICAL))
    compared = _by_quantity(res)
    for q in DERIVATIVE_QUANTITIES:
        assert compared[q].passed and compared[q].max_rel <= 1e-13, compared[q]
        assert compared[q].tolerance == cc.TOLERANCES[q]
    assert res.finite_difference_pairs == []
    assert res.derivative_methods == {"mtr_dyn": "analytical", "pinocchio": "analytical"}


@pytest.mark.parametrize("method", ["analytical", "finite differences"])
def test_finite_difference_pairs_get_the_fd_tolerance(monkeypatch, methods, method):
    """An error of a tenth of MUJOCO_FD_RTOL passes for a finite-difference engine, and
    the same error fails for an exact one; the dynamics keep 1e-10 either way."""
    rtol = float(methods.MUJOCO_FD_RTOL)
    fd = method == methods.FINITE_DIFFERENCES
    res = _run(monkeypatch, "panda", lambda real, robot: fake(
        real, robot, "perturbed", method, FD_ERROR_FRACTION * rtol))
    compared = _by_quantity(res)
    for q in DERIVATIVE_QUANTITIES:
        c = compared[q]
        assert c.max_rel == pytest.approx(FD_ERROR_FRACTION * rtol, rel=0.2)
        assert c.passed is fd, c
        assert c.tolerance >= (rtol if fd else 0) and (fd or c.tolerance < rtol)
    assert compared["mass_matrix"].tolerance == cc.TOLERANCES["mass_matrix"]
    assert res.finite_difference_pairs == (["mtr_dyn~pinocchio"] if fd else [])


def test_dD_term_dropped_is_caught(monkeypatch, methods):
    """The new fault: ours' ∂τ/∂q without ∂D/∂q·q̈, against exact derivatives."""
    fault = next(f for f in faults.FAULTS if f.name == "dD_term_dropped")
    res = _run(monkeypatch, "panda", lambda real, robot: fake(
        real, robot, "exact", methods.ANALYTICAL), fault)
    compared = _by_quantity(res)
    for q in fault.quantities:
        assert not compared[q].passed and compared[q].max_rel > 1e-4, compared[q]
    # Only the derivatives the fault corrupts fail; gravity's and the dynamics don't.
    assert {c.quantity for c in res.comparisons if not c.passed} == set(fault.quantities)


def test_dD_term_dropped_removes_exactly_that_term():
    """The faulty ∂τ/∂q is the library's minus ∂D/∂q·q̈, and ∂q̈/∂q = −D⁻¹ of it."""
    from mtr_dyn.validation.faults.mistakes import dD_term_dropped

    (src,) = cc.standard_sources(["panda"])
    robot = cc.load_source_model(src)
    q, v, a = cc.sample_states(robot, 3, 1)
    tau = dynamics.inverse_dynamics(robot, q, v, a)
    out = cc.evaluate_ours(robot, q, v, a, tau)
    right = {k: x.copy() for k, x in out.items()}
    dD_term_dropped(robot, q, v, a, tau, out)
    n = robot.nv
    dD_qdd = derivatives.inverse_dynamics_derivative_terms(robot, q, v, a)[0]
    dtau = out["inverse_dynamics_derivatives"]
    np.testing.assert_allclose(dtau[..., :n], right["inverse_dynamics_derivatives"][..., :n]
                               - dD_qdd, rtol=0, atol=1e-12 * np.abs(dD_qdd).max())
    np.testing.assert_array_equal(dtau[..., n:], right["inverse_dynamics_derivatives"][..., n:])
    D = right["mass_matrix"]
    np.testing.assert_allclose(D @ out["forward_dynamics_derivatives"][..., :n],
                               -dtau[..., :n], atol=1e-9 * np.abs(dtau).max())
    np.testing.assert_array_equal(out["forward_dynamics_derivatives"][..., n:],
                                  right["forward_dynamics_derivatives"][..., n:])
    assert np.abs(dD_qdd).max() > 1e-3  # the term is there to be dropped


def test_derivatives_over_the_nv_guard_are_not_evaluated(monkeypatch, methods):
    monkeypatch.setattr(check, "DERIVATIVES_MAX_NV", 5)
    res = _run(monkeypatch, "panda", lambda real, robot: fake(
        real, robot, "exact", methods.ANALYTICAL))
    assert res.status == "agree"
    skipped = {n["quantity"]: n["reason"] for n in res.not_compared}
    assert set(skipped) == set(DERIVATIVE_QUANTITIES)
    assert "nv = 9 is over 5" in skipped["inverse_dynamics_derivatives"]


def test_summary_line_names_engines_without_derivatives_and_ranks_by_tolerance():
    """An engine without derivatives is named once (not every skipped pair), and the
    worst pair is the one furthest against its own tolerance: an FD pair's 1e-9 under
    1e-5 is not worse than an exact pair's 1e-12 under 1e-10."""
    from mtr_dyn.cli.console import summary_line

    def comp(q, pair, rel, tol):
        return {"quantity": q, "pair": pair, "max_rel": rel, "tolerance": tol,
                "passed": rel <= tol}

    row = {
        "name": "arm", "status": "agree", "error": None, "votes": [],
        "engines_loaded": ["mtr_dyn", "mujoco", "idyntree"], "engines_absent": {},
        "comparisons": [comp("mass_matrix", "mtr_dyn~mujoco", 1e-12, 1e-10),
                        comp("gravity_derivatives", "mtr_dyn~mujoco", 1e-9, 1e-5)],
        "quantities_unavailable": {"idyntree": dict.fromkeys(DERIVATIVE_QUANTITIES, "none")},
        "not_compared": [{"quantity": q, "pair": p, "reason": "none"}
                         for q in DERIVATIVE_QUANTITIES
                         for p in ("mtr_dyn~idyntree", "mujoco~idyntree")],
    }
    line = summary_line(row)
    assert "worst 1.0e-12 (mtr_dyn~mujoco)" in line
    assert "no derivatives: idyntree" in line and "not compared" not in line


def test_fd_forward_derivatives_tolerance_grows_with_cond_over_the_step(methods):
    """MuJoCo's q̈ carries cond(D)·eps, which its finite difference divides by the step:
    per sample, max(MUJOCO_FD_RTOL, cond(D)·eps/MUJOCO_FD_STEP); other derivatives and
    exact pairs are unaffected by that term."""
    from mtr_dyn.validation.compare import EPS, pair_tolerance

    rtol, step = float(methods.MUJOCO_FD_RTOL), float(methods.MUJOCO_FD_STEP)
    conds = np.array([10.0, 1e9])
    cond_tol = np.array([1e-10, 10 * 1e9 * EPS])
    got = pair_tolerance("forward_dynamics_derivatives", True, cond_tol, 2, conds)
    np.testing.assert_allclose(got, [rtol, max(rtol, 1e9 * EPS / step)])
    assert got[1] > rtol  # the sample with cond 1e9 is widened beyond the plain FD bound
    g = pair_tolerance("gravity_derivatives", True, cond_tol, 2, conds)
    np.testing.assert_allclose(g, [rtol, rtol])
    np.testing.assert_array_equal(
        pair_tolerance("forward_dynamics_derivatives", False, cond_tol, 2, conds), cond_tol)
    assert pair_tolerance("gravity_derivatives", False, cond_tol, 2, conds) is None


def test_fd_pair_too_coarse_for_the_conditioning_is_not_compared(monkeypatch, methods):
    """Where cond(D)·eps/MUJOCO_FD_STEP exceeds FD_MAX_RTOL, the finite-difference pair's
    forward-dynamics derivatives are not compared (with the reason), never 'agree within
    a tolerance of 1'; the exact pairs still are."""
    # panda's cond(D)·eps is ~1e-13: a step of 1e-12 makes the bound ~0.1, over 1e-3.
    monkeypatch.setattr(methods, "MUJOCO_FD_STEP", 1e-12)
    res = _run(monkeypatch, "panda", lambda real, robot: fake(
        real, robot, "exact", methods.FINITE_DIFFERENCES))
    skipped = {n["quantity"]: n["reason"] for n in res.not_compared}
    assert set(skipped) == {"forward_dynamics_derivatives"}
    assert "too coarse" in skipped["forward_dynamics_derivatives"]
    assert "gravity_derivatives" in _by_quantity(res)
