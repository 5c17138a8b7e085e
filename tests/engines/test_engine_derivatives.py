"""The engine adapters' derivatives of the dynamics: each against centred differences of
the same adapter's own gravity / inverse_dynamics / forward_dynamics (q along our
integrate, i.e. the tangent space), each against Pinocchio, and the measured layouts of
the engines' raw outputs (what the adapters' maps rely on).

Robots: panda (9 dof, fixed, mimic finger as a dof), ur5 (fixed), solo12 (floating) and
talos (floating, 38 dof, SRDF armature); an MJCF free root with ball joints for MuJoCo.
Measured with pin 4.1.0, mujoco 4.0.1, drake 1.51.1.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from helpers.adapter_calls import rel
from helpers.engine_derivatives import (
    EXACT_RTOL,
    ROBOTS,
    adapter_derivatives,
    robots_and_adapters,
    sampled_states,
)
from helpers.engine_states import random_state
from helpers.paths import TESTS

from mtr_dyn.engines import QuantityUnavailable
from mtr_dyn.engines import derivative_methods as dm

pytestmark = pytest.mark.engines

#: Our centred differences of an adapter's own functions, with MuJoCo's step: the same
#: error bound as MuJoCo's own (derived in derivative_methods).
OWN_FD_RTOL = dm.MUJOCO_FD_RTOL
#: A map applied wrong (a transposed output, a dropped chain-rule term) must disagree
#: by at least this.
WRONG_MIN = 1e-3
ENGINES = ("pinocchio", "mujoco", "drake")
DATA = TESTS / "data" / "derivatives"


def _fd(f, x0, step_fn, h: float = dm.MUJOCO_FD_STEP) -> np.ndarray:
    """Centred differences of ``f`` along ``step_fn(x0, ±h e_k)``, column k."""
    nv = len(step_fn(x0, None))
    cols = []
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = h
        cols.append((np.asarray(f(step_fn(x0, e))) - np.asarray(f(step_fn(x0, -e)))) / (2 * h))
    return np.array(cols).T


def _along_q(ours):
    from mtr_dyn.model.configuration import integrate

    def step(q, dv):
        return np.zeros(ours.nv) if dv is None else integrate(ours, q, dv)

    return step


def _along_x(x, dx):
    return x if dx is None else x + dx


def _own_fd(e, ours, q, v, a, tau) -> dict[str, np.ndarray]:
    """The derivatives by centred differences of the adapter's own functions."""
    sq = _along_q(ours)
    return {
        "dg_dq": _fd(e.gravity, q, sq),
        "dtau_dq": _fd(lambda x: e.inverse_dynamics(x, v, a), q, sq),
        "dtau_dv": _fd(lambda x: e.inverse_dynamics(q, x, a), v, _along_x),
        "dqdd_dq": _fd(lambda x: e.forward_dynamics(x, v, tau), q, sq),
        "dqdd_dv": _fd(lambda x: e.forward_dynamics(q, x, tau), v, _along_x),
        "dqdd_dtau": _fd(lambda x: e.forward_dynamics(q, v, x), tau, _along_x),
    }


# --------------------------------------------------------------------------------------
# Every adapter against its own functions, and against Pinocchio
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("name", ROBOTS)
def test_derivatives_match_own_centred_differences(name, engine):
    r = robots_and_adapters(name)
    e = r[engine]
    q, v, a, tau = sampled_states(name, 1)
    got = adapter_derivatives(e, q[0], v[0], a[0], tau[0])
    ref = _own_fd(e, r["ours"], q[0], v[0], a[0], tau[0])
    for key in ref:
        assert np.linalg.norm(ref[key]) > 0, key
        assert rel(got[key], ref[key]) <= OWN_FD_RTOL, (key, rel(got[key], ref[key]))


@pytest.mark.parametrize("engine", ("mujoco", "drake"))
@pytest.mark.parametrize("name", ROBOTS)
def test_engine_derivatives_agree_with_pinocchio(name, engine):
    r = robots_and_adapters(name)
    tol = dm.MUJOCO_FD_RTOL if engine == "mujoco" else EXACT_RTOL
    q, v, a, tau = sampled_states(name)
    for i in range(len(q)):
        got = adapter_derivatives(r[engine], q[i], v[i], a[i], tau[i])
        ref = adapter_derivatives(r["pinocchio"], q[i], v[i], a[i], tau[i])
        for key in ref:
            assert rel(got[key], ref[key]) <= tol, (key, i, rel(got[key], ref[key]))


def test_talos_armature_reaches_every_engine():
    """talos has SRDF armature: ∂q̈/∂τ = M⁻¹ must carry it in each engine (Drake's AutoDiff
    plant keeps the actuators' rotor inertia), else the previous test would not see it."""
    r = robots_and_adapters("talos")
    assert np.max(r["pinocchio"].armature) > 0
    q, v, _, tau = sampled_states("talos", 1)
    M = r["pinocchio"].mass_matrix(q[0])
    for engine in ENGINES:
        Minv = r[engine].forward_dynamics_derivatives(q[0], v[0], tau[0])[2]
        assert rel(Minv @ M, np.eye(len(M))) <= EXACT_RTOL, engine


def test_derivative_methods():
    from mtr_dyn.engines.idyntree.adapter import IDynTreeRobot

    r = robots_and_adapters("ur5")
    assert r["pinocchio"].derivative_method == dm.ANALYTICAL
    assert r["mujoco"].derivative_method == dm.FINITE_DIFFERENCES
    assert r["drake"].derivative_method == dm.AUTOMATIC_DIFFERENTIATION
    assert IDynTreeRobot.derivative_method == dm.NONE
    assert set(dm.METHODS) == {dm.ANALYTICAL, dm.FINITE_DIFFERENCES,
                               dm.AUTOMATIC_DIFFERENTIATION, dm.NONE}


# --------------------------------------------------------------------------------------
# Pinocchio: the measured layout of its outputs
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ("panda", "talos"))
def test_pinocchio_raw_layout(name):
    """Raw outputs, Pinocchio's own coordinates: [row i, column k] = ∂f_i/∂x_k with x_k
    along ``pin.integrate`` (the free flyer's local tangent); ∂τ/∂a and ABA's Minv full
    and symmetric, armature included (crba has it)."""
    import pinocchio as pin

    p = robots_and_adapters(name)["pinocchio"]
    m, d = p.model, p.data
    states = sampled_states(name, 1)
    q, v, a, tau = (states[0][0], *(p._v(x[0]) for x in states[1:]))
    qp = p._q(q)
    dq, dv, da = (np.array(x) for x in pin.computeRNEADerivatives(m, d, qp, v, a))
    M = np.array(pin.crba(m, d, qp))
    M = np.triu(M) + np.triu(M, 1).T
    assert rel(da, M) <= EXACT_RTOL and np.array_equal(da, da.T)

    def step(x, dx):
        return np.zeros(m.nv) if dx is None else pin.integrate(m, x, dx)

    fd = _fd(lambda x: pin.rnea(m, d, x, v, a), qp, step)
    assert rel(dq, fd) <= OWN_FD_RTOL
    assert rel(dq.T, fd) >= WRONG_MIN  # the layout is not a matter of convention here
    fd_v = _fd(lambda x: pin.rnea(m, d, qp, x, a), v, _along_x)
    assert rel(dv, fd_v) <= OWN_FD_RTOL and rel(dv.T, fd_v) >= WRONG_MIN
    ddq, _, Minv = (np.array(x) for x in pin.computeABADerivatives(m, d, qp, v, tau))
    assert np.array_equal(Minv, Minv.T), "Minv is no longer returned full: symmetrise"
    assert rel(Minv @ M, np.eye(m.nv)) <= EXACT_RTOL
    G = np.array(pin.computeGeneralizedGravityDerivatives(m, d, qp))
    assert rel(G, _fd(lambda x: pin.computeGeneralizedGravity(m, d, x), qp, step)) <= OWN_FD_RTOL
    assert rel(ddq, -Minv @ np.array(pin.computeRNEADerivatives(
        m, d, qp, v, pin.aba(m, d, qp, v, tau))[0])) <= EXACT_RTOL


@functools.cache
def _mjcf(stem: str, directory: str = "mjcf_engines"):
    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf
    from mtr_dyn.engines.pinocchio.mjcf import load_pinocchio_mjcf

    path = TESTS / "data" / directory / f"{stem}.xml"
    m = load_mujoco_mjcf(path)
    return m, load_pinocchio_mjcf(path, joint_names=m.joint_names)


def test_pinocchio_composite_joints_are_refused():
    """A body with several MJCF joints is one Pinocchio composite joint: its derivatives
    are wrong there (next test), so the adapter raises with the reason."""
    m, p = _mjcf("chain")
    q, v, a, tau = random_state(m.layout, m.nq, m.nv, 0)
    for call in (lambda: p.gravity_derivatives(q),
                 lambda: p.inverse_dynamics_derivatives(q, v, a),
                 lambda: p.forward_dynamics_derivatives(q, v, tau)):
        with pytest.raises(QuantityUnavailable, match="composite"):
            call()


@pytest.mark.parametrize("stem", ("chain", "ball", "free"))
def test_pinocchio_composite_derivatives_still_wrong(stem):
    """Measured, pin 4.1.0: ``computeRNEADerivatives`` and
    ``computeGeneralizedGravityDerivatives`` differ from centred differences of Pinocchio's
    own rnea along pin.integrate by O(1) in a composite joint's columns, and only there.
    If a new Pinocchio fixes it this fails: lift the refusal."""
    import pinocchio as pin

    _, p = _mjcf(stem)
    m, d = p.model, p.data
    rng = np.random.default_rng(0)
    qp = pin.randomConfiguration(m, -np.ones(m.nq), np.ones(m.nq))
    v, a = rng.normal(size=m.nv), rng.normal(size=m.nv)

    def step(x, dx):
        return np.zeros(m.nv) if dx is None else pin.integrate(m, x, dx)

    err = np.abs(np.array(pin.computeRNEADerivatives(m, d, qp, v, a)[0])
                 - _fd(lambda x: pin.rnea(m, d, x, v, a), qp, step)).max(axis=0)
    composite = np.zeros(m.nv, dtype=bool)
    for j in m.joints:
        if j.shortname().startswith("JointModelComposite"):
            composite[j.idx_v:j.idx_v + j.nv] = True
    assert err[composite].max() > 0.1
    assert err[~composite].max() < 1e-6


# --------------------------------------------------------------------------------------
# MuJoCo: what its outputs are, and the maps that make them ours
# --------------------------------------------------------------------------------------
def test_mujoco_inverse_fd_is_transposed_and_one_sided():
    """``mjd_inverseFD``: ``DfDv[k, i] = ∂f_i/∂qvel_k`` (transposed), by a forward difference;
    the mean of the +h and −h calls equals a centred difference."""
    import mujoco

    m = robots_and_adapters("ur5")["mujoco"]
    q, v, a, _ = sampled_states("ur5", 1)
    m._forward(q[0], v[0])
    m.data.qacc[:] = a[0]
    qpos, qvel, qacc = m.data.qpos.copy(), m.data.qvel.copy(), m.data.qacc.copy()
    h = 1e-4  # large enough that forward and centred differ visibly

    def f(x):
        m.data.qpos[:], m.data.qvel[:], m.data.qacc[:] = qpos, x, qacc
        mujoco.mj_inverse(m.model, m.data)
        return m.data.qfrc_inverse.copy()

    centred = _fd(f, qvel, _along_x, h)
    out = {}
    for s in (h, -h):
        m.data.qpos[:], m.data.qvel[:], m.data.qacc[:] = qpos, qvel, qacc
        DfDv = np.zeros((m.nv, m.nv))
        mujoco.mjd_inverseFD(m.model, m.data, s, 0, None, DfDv, None, None, None, None, None)
        out[s] = DfDv
    assert rel(out[h].T, centred) >= 1e-9  # one-sided: an O(h) error
    assert rel(0.5 * (out[h] + out[-h]).T, centred) <= 1e-12
    assert rel(0.5 * (out[h] + out[-h]), centred) >= WRONG_MIN


@pytest.mark.parametrize(("engine", "tangents"), (("mujoco", "mj_velocity_map_tangents"),
                                                 ("drake", "drake_velocity_map_tangents")))
def test_free_joint_chain_rule_is_needed(engine, tangents):
    """On a floating base, dropping the q-dependent map terms (dS) is caught."""
    from mtr_dyn.engines.conventions import derivatives as cd

    r = robots_and_adapters("solo12")
    tol = dm.MUJOCO_FD_RTOL if engine == "mujoco" else EXACT_RTOL
    q, v, a, tau = (x[0] for x in sampled_states("solo12", 1))
    ref = adapter_derivatives(r["pinocchio"], q, v, a, tau)
    good = adapter_derivatives(r[engine], q, v, a, tau)
    mp = pytest.MonkeyPatch()
    try:
        mp.setattr(cd, tangents, lambda q, lay: np.zeros((lay.nv,) * 3))
        dropped = adapter_derivatives(r[engine], q, v, a, tau)
    finally:
        mp.undo()
    for key in ("dg_dq", "dtau_dq", "dqdd_dq"):
        assert rel(good[key], ref[key]) <= tol, key
        assert rel(dropped[key], ref[key]) >= WRONG_MIN, key


def test_mujoco_forward_derivatives_ignore_implicit_damping():
    """A model with joint damping still gives the rigid-body derivatives: the adapter's
    models disable the damper (``mjDSBL_DAMPER``; measured: MuJoCo's Euler step then has
    no implicit damping either) and the transition call sets ``mjDSBL_EULERDAMP`` too.
    With the damper on, the derivatives move by O(1): the test can see damping."""
    import mujoco

    from mtr_dyn.engines.mujoco.adapter import load_mujoco

    r = robots_and_adapters("panda")
    m = r["mujoco"]
    damped = load_mujoco(m.urdf_path, floating_base=False, joint_names=m.joint_names)
    damped.model.dof_damping[:] = 50.0
    q, v, _, tau = sampled_states("panda", 1)
    ref = r["pinocchio"].forward_dynamics_derivatives(q[0], v[0], tau[0])
    got = damped.forward_dynamics_derivatives(q[0], v[0], tau[0])
    for g, p in zip(got, ref, strict=True):
        assert rel(g, p) <= dm.MUJOCO_FD_RTOL
    damped.model.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_DAMPER)
    got = damped.forward_dynamics_derivatives(q[0], v[0], tau[0])
    assert rel(got[1], ref[1]) >= WRONG_MIN


@pytest.mark.parametrize("seed", (0, 1))
def test_mujoco_ball_joints_and_free_root_agree_with_pinocchio(seed):
    """An MJCF free root with two ball joints (one joint per body: no composite), MuJoCo
    against Pinocchio's spherical joints."""
    m, p = _mjcf("free_ball", "derivatives")
    assert m.floating_base and sum(m.layout.ball) == 2
    q, v, a, tau = random_state(m.layout, m.nq, m.nv, seed)
    got = adapter_derivatives(m, q, v, a, tau)
    ref = adapter_derivatives(p, q, v, a, tau)
    for key in ref:
        assert rel(got[key], ref[key]) <= dm.MUJOCO_FD_RTOL, (key, rel(got[key], ref[key]))


# --------------------------------------------------------------------------------------
# Drake and iDynTree
# --------------------------------------------------------------------------------------
def test_drake_autodiff_plant_is_built_once():
    from mtr_dyn.engines.drake.adapter import load_drake

    d0 = robots_and_adapters("ur5")["drake"]
    d = load_drake(d0.urdf_path, floating_base=False, joint_names=d0.joint_names)
    assert d.autodiff_cache == {}
    q, _, _, _ = sampled_states("ur5", 1)
    d.gravity_derivatives(q[0])
    plant = d.autodiff_cache["plant"]
    d.gravity_derivatives(q[0])
    assert d.autodiff_cache["plant"] is plant


def test_drake_autodiff_context_takes_the_raw_inertias():
    """allegro link_3.0: Drake's parser replaces its inertia; ``raw_inertias`` writes the
    URDF's into the double context, and the AutoDiff context copies it (parameters):
    ∂q̈/∂τ = M⁻¹ then matches Pinocchio's, with Drake's own inertia it does not."""
    from mtr_dyn.engines.drake.adapter import load_drake
    from mtr_dyn.engines.pinocchio.adapter import load_pinocchio
    from mtr_dyn.validation.sources import standard_sources

    src = standard_sources(["allegro_left_hand"])[0]
    pin = load_pinocchio(src.urdf_path, floating_base=False)
    raw = load_drake(src.urdf_path, floating_base=False, joint_names=pin.joint_names,
                     raw_inertias=True)
    own = load_drake(src.urdf_path, floating_base=False, joint_names=pin.joint_names)
    q = np.linspace(-0.2, 0.3, pin.nq)
    v, tau = np.linspace(0.3, -0.4, pin.nv), np.linspace(-1.0, 1.0, pin.nv)
    ref = pin.forward_dynamics_derivatives(q, v, tau)
    assert rel(raw.forward_dynamics_derivatives(q, v, tau)[2], ref[2]) <= EXACT_RTOL
    assert rel(raw.gravity_derivatives(q), pin.gravity_derivatives(q)) <= EXACT_RTOL
    assert rel(own.forward_dynamics_derivatives(q, v, tau)[2], ref[2]) >= WRONG_MIN


def test_idyntree_has_no_derivatives():
    from mtr_dyn.engines.idyntree.adapter import NO_DERIVATIVES, load_idyntree

    ours = robots_and_adapters("ur5")["ours"]
    e = load_idyntree(robots_and_adapters("ur5")["pinocchio"].urdf_path, floating_base=False,
                      joint_names=ours.joint_names)
    q, v, a, tau = (x[0] for x in sampled_states("ur5", 1))
    for call in (lambda: e.gravity_derivatives(q),
                 lambda: e.inverse_dynamics_derivatives(q, v, a),
                 lambda: e.forward_dynamics_derivatives(q, v, tau)):
        with pytest.raises(QuantityUnavailable, match="iDynTree has no derivatives"):
            call()
    assert "iDynTree has no derivatives of the dynamics" in NO_DERIVATIVES


@pytest.mark.parametrize("integrator", ("mjINT_RK4", "mjINT_IMPLICITFAST"))
def test_mujoco_any_integrator_and_noslip(integrator):
    """``mjd_inverseFD`` refuses RK4 and noslip iterations: the adapter runs both FD calls
    with Euler and no noslip, gets the same derivatives, and restores the options."""
    import mujoco

    from mtr_dyn.engines.mujoco.mjcf import load_mujoco_mjcf

    ref_m, p = _mjcf("free_ball", "derivatives")
    m = load_mujoco_mjcf(DATA / "free_ball.xml")
    m.model.opt.integrator = getattr(mujoco.mjtIntegrator, integrator)
    m.model.opt.noslip_iterations = 3
    saved = (m.model.opt.integrator, m.model.opt.timestep, m.model.opt.disableflags)
    q, v, a, tau = random_state(m.layout, m.nq, m.nv, 0)
    got = adapter_derivatives(m, q, v, a, tau)
    ref = adapter_derivatives(p, q, v, a, tau)
    for key in ref:
        assert rel(got[key], ref[key]) <= dm.MUJOCO_FD_RTOL, key
    assert (m.model.opt.integrator, m.model.opt.timestep, m.model.opt.disableflags) == saved
    assert m.model.opt.noslip_iterations == 3
