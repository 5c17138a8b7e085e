"""The one compiled layout per robot: its cache, and the constants of forward kinematics.

Every per-robot constant of the fast paths is a part of one :class:`Layout` object,
built once per :class:`~mtr_dyn.model.robot.Robot` and cached in one place,
:func:`layout`: the constants of
:func:`mtr_dyn.kinematics.forward.forward_kinematics_batch` (:attr:`Layout.kinematics`,
this module), the parts that :mod:`mtr_dyn.compiled.packing` attaches (the kernels'
packed model with its supports, the index tree, the composite-body constants, the
single-state entry) and the numpy plan that :mod:`mtr_dyn.dynamics.fast.numpy_plan`
attaches. A part is built on first use, so no path pays for what it does not use (a
robot with ball joints never packs the kernels' arrays, a numpy run never plans the
kernels, a kinematics call builds only its constants).

Why the cache lives on a floor of its own (:mod:`mtr_dyn.compiled`, below kinematics),
and not in ``dynamics/fast/layout`` as ``architecture.md`` sketches it: forward
kinematics needs its own constants, and the Jacobian at B = 1 the packed model, and
kinematics sits below ``dynamics/``, which it may not import; a cache in ``dynamics/``
would leave kinematics with a second cache. The other floors add their parts with
:meth:`Layout.part` (a registration at import: this module imports nothing above
``model/``, and each part's builder lives with the floor that knows what it means, e.g.
the numpy plan in :mod:`mtr_dyn.dynamics.fast.numpy_plan`).

The cache. A Robot holds numpy arrays, so it is not hashable (no WeakKeyDictionary):
:data:`LAYOUTS` is keyed by ``id`` and each layout keeps a weak reference to its robot,
checked on every hit; a finalizer drops the entry when the robot is collected.

Threads (:mod:`mtr_dyn.compiled.threads` runs the kernels on several threads of one
batch, and their first call can be the one that builds a part): the cache is filled
under one lock and every part is built under its layout's re-entrant lock (a part may
read other parts), with a second look after taking it, so that a part is built once and
every thread sees the same object. A hit takes no lock: once built, a part is an entry
of the layout's ``__dict__``, read like any attribute.
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]


class _Part:
    """A lazily built part of a :class:`Layout` (a non-data descriptor, like
    ``functools.cached_property``): built under the layout's lock on first access,
    then stored in the instance, where later reads find it without this descriptor."""

    def __init__(self, build: Callable[[Layout], Any], name: str) -> None:
        self.build = build
        self.name = name
        self.__doc__ = build.__doc__

    def __get__(self, lay: Layout | None, owner: type | None = None) -> Any:
        if lay is None:
            return self
        with lay.lock:
            d = lay.__dict__
            if self.name not in d:  # another thread may have built it while we waited
                d[self.name] = self.build(lay)
            return d[self.name]


class Layout:
    """The model of one robot packed for every path that needs per-robot constants.

    ``layout(robot).<part>``: built on first use (see the module docstring). Parts:
    :attr:`kinematics` here; ``packed``, ``tree``, ``composites`` and ``single`` from
    :mod:`mtr_dyn.compiled.packing`; ``plan`` from :mod:`mtr_dyn.dynamics.fast.numpy_plan`.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot_ref = weakref.ref(robot)
        self.lock = threading.RLock()

    @property
    def robot(self) -> Robot:
        """The robot (alive: a part is only built while its robot is in use)."""
        robot = self.robot_ref()
        assert robot is not None, "a layout outlived its robot"
        return robot

    @classmethod
    def part(cls, name: str, build: Callable[[Layout], Any]) -> None:
        """Register ``build(layout)`` as the lazily built part ``name`` (a floor above
        kinematics adds its parts this way)."""
        if name in cls.__dict__:
            raise ValueError(f"Layout already has a part {name!r}")
        setattr(cls, name, _Part(build, name))


#: The one per-robot cache of the package: ``id(robot) -> Layout``. Public so that the
#: single-state entries can inline the hit (a Python call is a visible share of B = 1).
LAYOUTS: dict[int, Layout] = {}
_LOCK = threading.Lock()


def layout(robot: Robot) -> Layout:
    """The :class:`Layout` of ``robot``, created on first use, dropped with the robot."""
    lay = LAYOUTS.get(id(robot))
    if lay is not None and lay.robot_ref() is robot:
        return lay
    with _LOCK:
        key = id(robot)
        lay = LAYOUTS.get(key)
        if lay is None or lay.robot_ref() is not robot:
            lay = Layout(robot)
            LAYOUTS[key] = lay
            weakref.finalize(robot, _drop, key, lay)
    return lay


def _drop(key: int, lay: Layout) -> None:
    """The finalizer: remove the dead robot's layout (not a newer one at the same id)."""
    if LAYOUTS.get(key) is lay:
        del LAYOUTS[key]


# ------------------------------------------------- the kinematics part ---
@dataclass(frozen=True)
class KinematicConstants:
    """Per-robot constants of :func:`mtr_dyn.kinematics.forward.forward_kinematics_batch`.

    The transform of joint j's child in its parent body frame is
    ``A_j(q) = C0 + sin(q) C1 + (1 − cos q) C2 + q C3`` with, for a revolute joint,
    ``C0 = P``, ``C1 = P K̂``, ``C2 = P K̂²`` (Rodrigues, ``K̂`` the 4 x 4 lift of
    ``[axis]×``), ``C3 = 0``; for a prismatic joint ``C0 = P``, ``C1 = C2 = 0`` and
    ``C3 = P [[0, axis], [0, 0]]`` (P: the placement of the joint frame).
    """

    C: Array  # (4, nj, 4, 4): C0, C1, C2, C3
    parents: tuple[int, ...]
    axes: Array  # (nj, 3) joint axes in the joint (= child) frame
    prismatic: Array  # (nj,) 1.0 for prismatic joints
    coms: Array  # (nb, 3) body-frame centres of mass
    qcol: Array  # (nj,) q index of each joint (a ball joint: its first, value unused)
    ball: Array  # (n_ball,) joint indices of the ball joints
    ball_q: Array  # (n_ball, 4) their q indices
    one_dof: Array  # (nj − n_ball,) joint indices of the 1-dof joints
    one_col: Array  # (nj − n_ball,) their columns among the nd joint dofs
    ball_col: Array  # (n_ball,) first column of each ball among the nd joint dofs


def _kinematics(lay: Layout) -> KinematicConstants:
    """:class:`KinematicConstants` of the layout's robot."""
    robot = lay.robot
    nj = robot.n_joints
    C = np.zeros((4, nj, 4, 4))
    for j, joint in enumerate(robot.joints):
        P = joint.placement
        a = joint.axis
        C[0, j] = P
        if joint.is_revolute:
            K = np.zeros((4, 4))
            K[:3, :3] = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
            C[1, j] = P @ K
            C[2, j] = P @ K @ K
        else:
            E = np.zeros((4, 4))
            E[:3, 3] = a
            C[3, j] = P @ E
    ball = np.array([j for j, joint in enumerate(robot.joints) if joint.is_ball], dtype=int)
    one = np.array([j for j, joint in enumerate(robot.joints) if not joint.is_ball], dtype=int)
    off = robot.base_nv
    return KinematicConstants(
        C=C,
        parents=tuple(j.parent for j in robot.joints),
        axes=np.array([j.axis for j in robot.joints]).reshape(nj, 3),
        prismatic=np.array([0.0 if j.is_revolute else 1.0 for j in robot.joints]),
        coms=np.stack([b.com for b in robot.bodies]),
        qcol=np.array([robot.q_index(j) for j in range(nj)], dtype=int),
        ball=ball,
        ball_q=np.array([robot.q_index(j) + np.arange(4) for j in ball], dtype=int).reshape(-1, 4),
        one_dof=one,
        one_col=np.array([robot.v_index(j) - off for j in one], dtype=int),
        ball_col=np.array([robot.v_index(j) - off for j in ball], dtype=int),
    )


Layout.part("kinematics", _kinematics)
