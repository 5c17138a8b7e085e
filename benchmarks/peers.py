"""The callables timed by ``bench.py``: ours through the public API, and the peers.

Each case is ``label -> (fn, states)``: ``fn()`` computes ``states`` states, so that
the time per state is the time of ``fn`` over ``states``.

* ours: the public functions (``mtr_dyn.mass_matrix``, ...) on the whole batch (one
  state as a vector at B = 1); ``threads=N`` passed when the function's signature has
  it (:func:`accepts_threads`), else that column stays empty.
* ``pin loop``: a Python loop over ``pinocchio.<algorithm>`` on inputs converted to
  Pinocchio's layout beforehand, at most ``loop_states`` states (a loop's cost per
  state does not depend on B).
* ``rneaInParallel`` / ``abaInParallel`` on 1 and N threads: ``pin.ModelPool(model, N)``,
  inputs as (nq, B) and (nv, B) Fortran-ordered arrays (Eigen's column-major layout, so
  no copy at the call), the result written into a preallocated (nv, B) array. C q̇ + g
  is ``rneaInParallel`` with q̈ = 0 (Pinocchio has no batched ``nonLinearEffects`` nor
  ``crba``; ``dir(pinocchio)`` in pin 4.1.0 lists only these two and
  ``computeCollisionsInParallel``).
* ``MuJoCo loop``: D by ``mj_kinematics, mj_comPos, mj_crb, mj_fullM``; C q̇ + g by
  ``mj_kinematics, mj_comPos, mj_comVel, mj_rne(flg_acc=0)``.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np
from bench_table import ours_label

import mtr_dyn

Case = tuple[Callable[[], object], int]


def accepts_threads(fn: Callable) -> bool:
    """Whether ``fn`` takes a ``threads=`` keyword (the batched kernels' thread count)."""
    try:
        return "threads" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


@dataclass
class Inputs:
    """One batch in our layout and in Pinocchio's (lists of rows, and column matrices)."""

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    qp: np.ndarray  # (B, nq_pin)
    vp: np.ndarray
    ap: np.ndarray
    taup: np.ndarray

    def head(self, n: int) -> Inputs:
        """The first n states."""
        return Inputs(*(x[:n] for x in (self.q, self.v, self.a, self.tau, self.qp, self.vp,
                                         self.ap, self.taup)))  # fmt: skip

    def single(self) -> tuple[np.ndarray, ...]:
        """Our arguments: vectors at B = 1, batches otherwise."""
        if len(self.q) == 1:
            return self.q[0], self.v[0], self.a[0], self.tau[0]
        return self.q, self.v, self.a, self.tau


def pin_inputs(pr, q, v, a, tau) -> Inputs:
    """Convert a batch into Pinocchio's layout (before any timing)."""
    qp = np.array([pr._q(x) for x in q])
    vp, ap, taup = (np.array([pr._v(x) for x in y]) for y in (v, a, tau))
    return Inputs(q, v, a, tau, qp, vp, ap, taup)


def ours_cases(fn: Callable, args: tuple, B: int, threads: int) -> dict[str, Case]:
    """Ours on 1 thread, and on ``threads`` if the function accepts ``threads=``."""
    out: dict[str, Case] = {ours_label(1): (partial(fn, *args), B)}
    if threads > 1 and B > 1 and accepts_threads(fn):
        out[ours_label(threads)] = (partial(fn, *args, threads=threads), B)
    return out


def pin_loop(pin_fn: Callable, model, data, arrays: tuple[np.ndarray, ...], n: int) -> Case:
    """A Python loop of ``pin_fn(model, data, *row_i)`` over the first n states."""
    rows = [tuple(x[i] for x in arrays) for i in range(n)]

    def run() -> None:
        for r in rows:
            pin_fn(model, data, *r)

    return run, n


def in_parallel(pin, name: str, model, ins: Inputs, threads: int, zero_acc: bool) -> Case:
    """``pin.<name>(threads, pool, q, v, x, out)`` on the whole batch."""
    fn = getattr(pin, name)
    pool = pin.ModelPool(model, threads)
    Q = np.asfortranarray(ins.qp.T)
    V = np.asfortranarray(ins.vp.T)
    X = np.asfortranarray((np.zeros_like(ins.ap) if zero_acc else
                           ins.ap if name == "rneaInParallel" else ins.taup).T)  # fmt: skip
    out = np.zeros((model.nv, len(ins.q)), order="F")
    return (lambda: fn(threads, pool, Q, V, X, out)), len(ins.q)


def mujoco_cases(mr, ins: Inputs, n: int) -> dict[str, Case]:
    """MuJoCo loops for D and C q̇ + g over the first n states (empty without MuJoCo)."""
    try:
        import mujoco

        from mtr_dyn.engines import conventions as cv
    except ImportError:
        return {}
    mm, md = mr.model, mr.data
    qpos = [cv.mj_qpos_from_ours(x, mr.layout) for x in ins.q[:n]]
    qvel = [
        cv.mj_qvel_from_ours(y, cv.mj_velocity_map(x, mr.layout))
        for x, y in zip(ins.q[:n], ins.v[:n], strict=True)
    ]
    M = np.empty((mm.nv, mm.nv))
    b = np.empty(mm.nv)

    def mass() -> None:
        for x in qpos:
            md.qpos[:] = x
            mujoco.mj_kinematics(mm, md)
            mujoco.mj_comPos(mm, md)
            mujoco.mj_crb(mm, md)
            mujoco.mj_fullM(mm, md, M)

    def bias() -> None:
        for x, y in zip(qpos, qvel, strict=True):
            md.qpos[:] = x
            md.qvel[:] = y
            mujoco.mj_kinematics(mm, md)
            mujoco.mj_comPos(mm, md)
            mujoco.mj_comVel(mm, md)
            mujoco.mj_rne(mm, md, 0, b)

    return {"D": (mass, n), "C q̇ + g": (bias, n)}


@dataclass(frozen=True)
class Quantity:
    """One line family of the table: ours, the Pinocchio call, the native algorithm."""

    key: str  # for --skip
    name: str
    ours: Callable[..., Any]
    ours_args: Callable[[Any, tuple], tuple]  # (robot, (q, v, a, tau)) -> args
    pin_name: str  # pinocchio function looped from Python
    pin_args: Callable[[Inputs], tuple]  # -> arrays whose rows are the arguments
    native: tuple[str, ...]  # pin_native algorithms (the first is the "native" column)
    parallel: str | None = None  # rneaInParallel / abaInParallel
    zero_acc: bool = False
    #: Only at B = 1 and 100 (the issue's targets for them are at B = 1; at 10,000 they
    #: would dominate the run's time).
    small_batches_only: bool = False


def quantities() -> list[Quantity]:
    """The quantities of the table, in order."""
    return [
        Quantity("D", "D", mtr_dyn.mass_matrix, lambda r, s: (r, s[0]), "crba",
                 lambda i: (i.qp,), ("crba", "crba_world")),
        Quantity("b", "C q̇ + g", mtr_dyn.bias_forces, lambda r, s: (r, s[0], s[1]),
                 "nonLinearEffects", lambda i: (i.qp, i.vp), ("nonLinearEffects",),
                 "rneaInParallel", zero_acc=True),
        Quantity("tau", "τ", mtr_dyn.inverse_dynamics, lambda r, s: (r, *s[:3]), "rnea",
                 lambda i: (i.qp, i.vp, i.ap), ("rnea",), "rneaInParallel"),
        Quantity("qdd", "q̈", mtr_dyn.forward_dynamics, lambda r, s: (r, s[0], s[1], s[3]), "aba",
                 lambda i: (i.qp, i.vp, i.taup), ("aba",), "abaInParallel"),
        Quantity("J", "J, all links", mtr_dyn.link_jacobians, lambda r, s: (r, s[0]),
                 "computeJointJacobians", lambda i: (i.qp,), ("computeJointJacobians",)),
        Quantity("dtau", "∂τ/∂q, ∂τ/∂q̇", mtr_dyn.inverse_dynamics_derivatives,
                 lambda r, s: (r, *s[:3]), "computeRNEADerivatives",
                 lambda i: (i.qp, i.vp, i.ap), ("computeRNEADerivatives",)),
        Quantity("ne", "newton_euler", mtr_dyn.newton_euler, lambda r, s: (r, *s[:3]), "rnea",
                 lambda i: (i.qp, i.vp, i.ap), ("rnea",), "rneaInParallel",
                 small_batches_only=True),
        Quantity("C", "C(q, q̇)", mtr_dyn.coriolis_matrix, lambda r, s: (r, s[0], s[1]),
                 "computeCoriolisMatrix", lambda i: (i.qp, i.vp), ("computeCoriolisMatrix",),
                 small_batches_only=True),
    ] + _evaluate()  # fmt: skip


def _evaluate() -> list[Quantity]:
    """``mtr_dyn.evaluate(robot, q, v, a)`` (issue 15: every term from one kinematics
    pass) against ``computeAllTerms``, once it exists."""
    if not hasattr(mtr_dyn, "evaluate"):
        return []
    return [Quantity("all", "evaluate", mtr_dyn.evaluate, lambda r, s: (r, *s[:3]),
                     "computeAllTerms", lambda i: (i.qp, i.vp), ())]  # fmt: skip


def frame_jacobian_cases(pin, ours, pr, ins: Inputs, n: int) -> tuple[str, dict[str, Case]]:
    """J of the last link: ours ``geometric_jacobian`` against Pinocchio's
    ``computeFrameJacobian`` (LOCAL_WORLD_ALIGNED: world axes at the link origin, as ours)."""
    link = ours.bodies[-1].name
    fid = pr._frame_id(link)
    rows = list(ins.qp[:n])
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def loop() -> None:
        for x in rows:
            pin.computeFrameJacobian(pr.model, pr.data, x, fid, ref)

    q = ins.q[0] if len(ins.q) == 1 else ins.q
    return link, {
        ours_label(1): (partial(mtr_dyn.geometric_jacobian, ours, q, link), len(ins.q)),
        "pin loop": (loop, n),
    }
