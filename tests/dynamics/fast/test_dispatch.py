"""The compiled (numba) and numpy fast paths give the same D, g, C q̇, C q̇ + g and τ.

Both paths evaluate the same per-body terms of the lecture's sums (com Jacobian
columns over each body's support, ``D = Σ J_bᵀ M_b J_b``, the bias from the exact
column rates); only the order of the additions differs. So they agree to the
round-off of a sum of per-body terms, :func:`tests._tolerances.sum_rtol`, relative
to the scale of the summed terms (not to the result, which may cancel).

The numba half is skipped, with the reason, when numba is not installed; the
dispatch tests (environment variable, ``numba=`` argument) run either way.
"""

from __future__ import annotations

import gc

import numpy as np
import pytest
from helpers.strategies import robots, states
from helpers.tolerances import rel_err, sum_rtol
from hypothesis import given, settings
from hypothesis import strategies as st

from mtr_dyn.compiled import numba_switch as _env
from mtr_dyn.compiled import packing as layout
from mtr_dyn.dynamics import euler_lagrange as dyn
from mtr_dyn.dynamics.fast import dispatch as fastpath
from mtr_dyn.dynamics.fast import grouping as _grouping
from mtr_dyn.dynamics.fast import numpy_plan
from mtr_dyn.kinematics.forward import forward_kinematics_batch
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.state import configuration

needs_numba = pytest.mark.skipif(
    not fastpath.numba_available(),
    reason="numba is not installed (extra 'fast': pip install -e '.[fast]')",
)

# States per drawn batch: more than one, so the kernels' per-state loop (and the
# reuse of its work arrays from one state to the next) is exercised.
BATCH = 3


def _scales(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """Scales of the summed terms: ``(D floor, bias floor)``.

    ``M L² + Σ tr I`` for D, with L the largest com distance from a column origin
    (plus 1 m); the bias adds ``× (‖v‖² + ‖a‖)`` and ``M |g| L``.
    """
    kin = forward_kinematics_batch(robot, q)
    origins = np.concatenate([kin.p[:, :1], kin.o], axis=1)  # base origin and joint origins
    L = 1.0 + float(np.abs(kin.com[:, :, None] - origins[:, None]).max())
    M = robot.mass
    inertia = M * L**2 + sum(float(np.trace(b.inertia)) for b in robot.bodies)
    rates = float(np.linalg.norm(v, axis=-1).max() ** 2 + np.linalg.norm(a, axis=-1).max())
    return inertia, inertia * rates + M * float(np.linalg.norm(robot.gravity)) * L


def _batch(robot: Robot, draws: list) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return tuple(np.stack([getattr(s, f) for s in draws]) for f in ("q", "v", "a"))


def _compare(robot: Robot, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> dict[str, float]:
    """Relative errors numba vs numpy of every chunk function on the batch."""
    fD, fb = _scales(robot, q, v, a)
    errs = {}
    pairs = {
        "D": (lambda nb: fastpath.mass_matrix_chunk(robot, q, numba=nb), fD),
        "g": (lambda nb: fastpath.gravity_chunk(robot, q, numba=nb), fb),
        "C qd": (lambda nb: fastpath.bias_chunk(robot, q, v, gravity=False, numba=nb), fb),
        "C qd + g": (lambda nb: fastpath.bias_chunk(robot, q, v, numba=nb), fb),
        "tau": (lambda nb: fastpath.bias_chunk(robot, q, v, a, numba=nb), fb),
    }
    for name, (fn, floor) in pairs.items():
        fast, ref = fn(True), fn(False)
        assert fast.shape == ref.shape, name
        errs[name] = max(rel_err(fast[i], ref[i], floor) for i in range(q.shape[0]))
    return errs


@needs_numba
@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=25)
@given(data=st.data())
def test_random_trees_agree(floating: bool, data: st.DataObject) -> None:
    robot, _ = data.draw(robots(max_bodies=8, floating_base=floating), label="robot")
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, a = _batch(robot, draws)
    q, _ = configuration(robot, q)  # the chunk functions take validated states
    tol = sum_rtol(len(robot.bodies))
    for name, err in _compare(robot, q, v, a).items():
        assert err <= tol, f"{name}: numba vs numpy rel err {err:.3g} > {tol:.3g}"


@needs_numba
@pytest.mark.engines
@pytest.mark.parametrize("name", ["panda", "talos"])
def test_standard_robots_agree(name: str) -> None:
    import mtr_dyn
    from mtr_dyn.io.registry import robot_record
    from mtr_dyn.io.srdf import srdf_armature

    rec = robot_record(name)
    probe = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer)
    arm = srdf_armature(rec.srdf_path, probe.joint_names) if rec.has_rotor_parameters else None
    robot = mtr_dyn.load_urdf(rec.urdf_path, rec.free_flyer, armature=arm)
    rng = np.random.default_rng(6)
    B = 16
    q = np.zeros((B, robot.nq))
    q[:, robot.base_nq :] = rng.uniform(-np.pi, np.pi, (B, robot.n_joints))
    if robot.floating_base:
        q[:, 0:3] = rng.normal(size=(B, 3))
        quat = rng.normal(size=(B, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    v, a = rng.normal(size=(B, robot.nv)), rng.normal(size=(B, robot.nv))
    tol = sum_rtol(len(robot.bodies))
    for quantity, err in _compare(robot, q, v, a).items():
        assert err <= tol, f"{name} {quantity}: numba vs numpy rel err {err:.3g} > {tol:.3g}"


@needs_numba
def test_public_functions_follow_the_environment_switch(monkeypatch: pytest.MonkeyPatch) -> None:
    """``MTR_DYN_NO_NUMBA=1`` sends the public functions down the numpy path."""
    monkeypatch.delenv(fastpath.NO_NUMBA_ENV, raising=False)  # whatever the shell set
    robot, q, v, a = _two_link()
    calls: list[str] = []
    real = fastpath._nb_mass_matrix
    monkeypatch.setattr(
        fastpath, "_nb_mass_matrix", lambda *args: calls.append("numba") or real(*args)
    )
    qb = np.stack([q, q])  # a batch: a single state takes mtr_dyn.compiled.single_state's
    # entry
    D_fast = dyn.mass_matrix(robot, qb)
    assert calls == ["numba"]
    monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")
    D_numpy = dyn.mass_matrix(robot, qb)
    assert calls == ["numba"]  # not called again
    assert rel_err(D_fast, D_numpy, 1.0) <= sum_rtol(len(robot.bodies))
    for fn in (dyn.bias_forces, dyn.coriolis_forces):
        monkeypatch.delenv(fastpath.NO_NUMBA_ENV)
        fast = fn(robot, q, v)
        monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")
        assert rel_err(fast, fn(robot, q, v), 10.0) <= sum_rtol(len(robot.bodies))


def test_numpy_path_forced_by_argument(monkeypatch: pytest.MonkeyPatch) -> None:
    """``numba=False`` never touches the kernels (runs with or without numba)."""
    robot, q, v, a = _two_link()

    def boom(*args: object) -> None:
        raise AssertionError("kernels called although numba=False")

    monkeypatch.setattr(fastpath, "_nb_mass_matrix", boom)
    monkeypatch.setattr(fastpath, "_nb_bias", boom)
    qb = q[None]
    fastpath.mass_matrix_chunk(robot, qb, numba=False)
    fastpath.gravity_chunk(robot, qb, numba=False)
    fastpath.bias_chunk(robot, qb, v[None], a[None], numba=False)


def test_numba_true_without_numba_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(_env, "_KERNELS", [False])  # as if the import had failed
    robot, q, _, _ = _two_link()
    assert not fastpath.numba_available()
    with pytest.raises(ImportError, match="fast"):
        fastpath.mass_matrix_chunk(robot, q[None], numba=True)
    D = dyn.mass_matrix(robot, q)  # falls back to numpy silently
    assert D.shape == (robot.nv, robot.nv)


def test_packed_model_dropped_with_the_robot() -> None:
    robot, _, _, _ = _two_link()
    key = id(robot)
    pk = layout.packed(robot)
    assert layout.LAYOUTS[key].robot_ref() is robot
    assert layout.packed(robot) is pk  # cached
    assert layout.layout(robot).packed is pk  # one layout per robot holds it
    del robot
    gc.collect()
    assert key not in layout.LAYOUTS


def _two_link() -> tuple[Robot, np.ndarray, np.ndarray, np.ndarray]:
    """A fixed planar two-link arm (one revolute, one prismatic joint) and a state."""
    from mtr_dyn.io.urdf import robot_from_urdf_text

    inertial = (
        '<inertial><origin xyz="0.1 0.02 0"/><mass value="{m}"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>'
    )
    text = f"""<robot name="two">
      <link name="l0">{inertial.format(m=1.0)}</link>
      <link name="l1">{inertial.format(m=2.0)}</link>
      <link name="l2">{inertial.format(m=0.5)}</link>
      <joint name="j1" type="continuous"><parent link="l0"/><child link="l1"/>
        <origin xyz="0 0 0.1" rpy="0.3 0 0"/><axis xyz="0 0 1"/></joint>
      <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.4 0 0" rpy="0 0.2 0"/><axis xyz="1 0 0"/>
        <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
    </robot>"""
    robot = robot_from_urdf_text(text)
    return robot, np.array([0.7, 0.2]), np.array([1.5, -0.4]), np.array([0.3, 2.0])


def test_chunk_size_follows_the_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """Cache-sized chunks for numpy; large chunks for the kernels (B = 10,000 in one)."""
    monkeypatch.setenv(fastpath.NO_NUMBA_ENV, "1")
    assert fastpath.chunk_size() == fastpath.NUMPY_CHUNK
    monkeypatch.delenv(fastpath.NO_NUMBA_ENV)
    expected = fastpath.KERNEL_CHUNK if fastpath.numba_available() else fastpath.NUMPY_CHUNK
    assert expected == fastpath.chunk_size()


# ----------------------------------------------------- the numpy path's plan --
# The numpy path batches bodies into groups (fastpath.plan); the kernels and the
# per-body sum of dynamics.mass_matrix_from_columns use no groups, so either is an
# independent reference for the grouped D.

#: Links of the large binary tree (about 11 levels deep): its plan took 141 s when
#: the grouping compared every pair of groups at every merge (O(n³)).
LARGE_TREE = 2000


def _tree(parents: list[int], rng: np.random.Generator, floating: bool = False) -> Robot:
    """A random tree: body c + 1 hangs from ``parents[c]`` (revolute or prismatic joints)."""
    from mtr_dyn.model.robot import Body, Joint
    from mtr_dyn.model.rotations import matrix_from_rpy

    def body(i: int) -> Body:
        s = rng.uniform(1e-3, 0.05, 3)  # second moments: a valid inertia by construction
        m = float(rng.uniform(0.1, 10.0))
        inertia = m * np.diag([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
        return Body(f"b{i}", m, rng.uniform(-0.3, 0.3, 3), inertia)

    bodies, joints = [body(0)], []
    for c, par in enumerate(parents, start=1):
        P = np.eye(4)
        P[:3, :3] = matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))
        P[:3, 3] = rng.uniform(-0.5, 0.5, 3)
        axis = rng.normal(size=3)
        kind = "prismatic" if rng.random() < 0.2 else "revolute"
        joints.append(Joint(f"j{c}", kind, par, c, P, axis / np.linalg.norm(axis)))
        bodies.append(body(c))
    return Robot("tree", tuple(bodies), tuple(joints), floating_base=floating)


def _binary_tree(n: int, rng: np.random.Generator) -> Robot:
    return _tree([(c - 1) // 2 for c in range(1, n + 1)], rng)


def _random_q(robot: Robot, rng: np.random.Generator, B: int = 1) -> np.ndarray:
    q = np.zeros((B, robot.nq))
    q[:, robot.base_nq :] = rng.uniform(-np.pi, np.pi, (B, robot.n_joints))
    if robot.floating_base:
        quat = rng.normal(size=(B, 4))
        q[:, 3:7] = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return configuration(robot, q)[0]


def _per_body_D(robot: Robot, q: np.ndarray) -> np.ndarray:
    kin = forward_kinematics_batch(robot, q)
    return dyn.mass_matrix_from_columns(robot, dyn.body_columns(robot, kin), q.shape[0])


def _check_plan(robot: Robot) -> None:
    """Every body with a support is in exactly one group, whose columns hold its support."""
    pl = numpy_plan.plan(robot)
    seen: list[int] = []
    for g in pl.groups:
        cols = [int(c) for c in g.cols]
        assert cols == sorted(set(cols))
        union: set[int] = set()
        for gi, b in enumerate(g.bodies):
            sup = set(_grouping._support_array(robot, int(b)).tolist())
            union |= sup
            mask = g.lin_s[gi, 0] + g.pri_s[gi, 0]
            assert {c for c, x in zip(cols, mask, strict=True) if x == 1.0} == sup
            assert set(np.unique(mask)) <= {0.0, 1.0}
        assert union == set(cols)  # no column that no body of the group needs
        seen += [int(b) for b in g.bodies]
    moving = [b for b in range(len(robot.bodies)) if _grouping._support_array(robot, b).size]
    assert sorted(seen) == moving


@pytest.mark.parametrize("floating", [False, True], ids=["fixed", "floating"])
@settings(max_examples=40)
@given(data=st.data())
def test_grouped_D_equals_the_per_body_sum(floating: bool, data: st.DataObject) -> None:
    """The numpy path's groups give the D of the plain sum over bodies (random trees)."""
    robot, _ = data.draw(robots(max_bodies=16, floating_base=floating), label="robot")
    _check_plan(robot)
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, a = _batch(robot, draws)
    q, _ = configuration(robot, q)
    floor, _ = _scales(robot, q, v, a)
    D = fastpath.mass_matrix_chunk(robot, q, numba=False)
    ref = _per_body_D(robot, q)
    tol = sum_rtol(len(robot.bodies))
    for i in range(BATCH):
        assert rel_err(D[i], ref[i], floor) <= tol


@pytest.mark.timeout(60)
def test_large_binary_tree_plan_and_D() -> None:
    """A 2,000-link binary tree: the plan is valid and both paths give the per-body D.

    A hang guard only (no timed assertion): the old all-pairs grouping took 141 s here.
    """
    rng = np.random.default_rng(10)
    robot = _binary_tree(LARGE_TREE, rng)
    q = _random_q(robot, rng)
    ref = _per_body_D(robot, q)
    floor, _ = _scales(robot, q, np.zeros((1, robot.nv)), np.zeros((1, robot.nv)))
    tol = sum_rtol(len(robot.bodies))
    assert rel_err(fastpath.mass_matrix_chunk(robot, q, numba=False)[0], ref[0], floor) <= tol
    if fastpath.numba_available():
        assert rel_err(fastpath.mass_matrix_chunk(robot, q, numba=True)[0], ref[0], floor) <= tol
    _check_plan(robot)


def test_grouping_work_grows_like_n_log_n() -> None:
    """Gains evaluated by the merge: O(G) for G branches, so ~4x from 500 to 2,000 links.

    The old grouping evaluated every pair of groups before each merge (O(G³)): 64x.
    """
    counts = {}
    for n in (500, LARGE_TREE):
        runs, ncols, shared = _grouping._runs(_binary_tree(n, np.random.default_rng(n)))
        G = len(runs)
        _, counts[n] = _grouping._merge_runs([len(r) for r in runs], ncols, shared)
        # One evaluation per neighbour pair at the start, two after each of < G merges.
        assert counts[n] <= 3 * G
    growth = (LARGE_TREE * np.log(LARGE_TREE)) / (500 * np.log(500))
    assert counts[LARGE_TREE] / counts[500] <= growth


@pytest.mark.timeout(60)
def test_long_chain_plan_stays_the_size_of_its_supports() -> None:
    """A 2,000-link chain: the plan is cut into bounded groups and stays O(support pattern).

    A chain's supports are inherently 1 + 2 + … + n columns. One n × n group would make
    the numpy path hold 6 n² numbers per state per work array (192 MB here); the plan
    instead cuts the branch into groups of at most ``_GROUP_ENTRIES_MAX`` bodies ×
    columns, whose masks total at most twice the support pattern, and the numpy path
    evaluates a chunk in passes of ``max_states`` states.
    """
    n = LARGE_TREE
    rng = np.random.default_rng(3)
    robot = _tree(list(range(n)), rng)
    pl = numpy_plan.plan(robot)
    _check_plan(robot)
    entries = [g.lin_s.size for g in pl.groups]
    assert max(entries) <= _grouping._GROUP_ENTRIES_MAX
    assert sum(entries) <= 2 * (n * (n + 1) // 2)
    assert 1 <= pl.max_states < fastpath.NUMPY_CHUNK  # so a chunk is split into passes
    pk = layout.packed(robot)
    assert pk.sup.shape == (n + 1, n)
    assert [int(x) for x in pk.sup[n]] == list(range(n))  # the leaf's support: every joint
    assert int(pk.nsup.sum()) == n * (n + 1) // 2


@settings(max_examples=10)
@given(data=st.data())
def test_numpy_passes_and_index_scatter_change_nothing(data: st.DataObject) -> None:
    """Large models' plans (passes of few states, scatter without a flat index) give the same.

    Forced on small random trees by shrinking the budgets: the same URDF loaded twice
    gives two models, one planned with the defaults and one with one state per pass
    and no flat scatter index.
    """
    from mtr_dyn.io.urdf import robot_from_urdf_text

    robot, urdf = data.draw(robots(max_bodies=10), label="robot")
    draws = [data.draw(states(robot), label=f"state{i}") for i in range(BATCH)]
    q, v, a = _batch(robot, draws)
    q, _ = configuration(robot, q)
    small = robot_from_urdf_text(urdf, robot.floating_base)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(numpy_plan, "WORK_BYTES_MAX", 1)
        mp.setattr(numpy_plan, "_FLAT_MAX", 0)
        assert numpy_plan.plan(small).max_states == 1
        assert all(g.flat is None for g in numpy_plan.plan(small).groups)
    fD, fb = _scales(robot, q, v, a)
    tol = sum_rtol(len(robot.bodies))
    pairs = [
        (lambda r: fastpath.mass_matrix_chunk(r, q, numba=False), fD),
        (lambda r: fastpath.gravity_chunk(r, q, numba=False), fb),
        (lambda r: fastpath.bias_chunk(r, q, v, numba=False), fb),
        (lambda r: fastpath.bias_chunk(r, q, v, a, gravity=False, numba=False), fb),
    ]
    for fn, floor in pairs:
        ref, got = fn(robot), fn(small)
        assert got.shape == ref.shape
        assert max(rel_err(got[i], ref[i], floor) for i in range(BATCH)) <= tol
