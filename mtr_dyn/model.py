"""The robot model: a frozen kinematic tree of rigid bodies joined by 1-dof joints.

Layout (used by every formula of the package):

* Body 0 is the root. It is fixed to the world, or free-floating when
  ``floating_base`` is set. Movable joint ``j`` (0-based, topological order) moves
  body ``j + 1`` relative to its parent body ``joints[j].parent`` (< j + 1).
* Fixed URDF joints are merged away: the child link's inertia is moved into the
  parent body (rotation ``R I Rᵀ`` and the parallel-axis theorem), and the link is
  kept as a :class:`Frame` on that body.
* ``q`` (nq,) = ``[p_world_base (m), quat_world_base (x, y, z, w)]`` when floating,
  then one coordinate per joint in ``joint_names`` order (rad or m). Continuous
  joints are plain angles (Pinocchio stores them as (cos, sin); the engine
  adapters map them).
* ``v`` (nv,) = ``[Rᵀ ṗ (m/s, base frame), ω (rad/s, base frame)]`` when floating,
  then one rate per joint. These are quasi-velocities: not the time derivative of q.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
JointKind = Literal["revolute", "continuous", "prismatic"]
MOVABLE_KINDS: tuple[str, ...] = ("revolute", "continuous", "prismatic")

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


def _frozen_array(a: object, shape: tuple[int, ...] | None = None) -> Array:
    out = np.array(a, dtype=float)
    if shape is not None and out.shape != shape:
        raise ValueError(f"expected shape {shape}, got {out.shape}")
    out.setflags(write=False)
    return out


def transform(R: Array, p: Array) -> Array:
    """Homogeneous transform (4, 4) from rotation (3, 3) and translation (3,)."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


@dataclass(frozen=True, slots=True)
class Finding:
    """Something noticed about a model that is not fatal (e.g. a massless link)."""

    kind: str
    body: str | None
    detail: str


@dataclass(frozen=True, slots=True)
class Mimic:
    """A URDF ``<mimic>`` tag: ``q = multiplier * q[joint] + offset`` (recorded only).

    mtr_dyn keeps a mimic joint as an independent coordinate, as Pinocchio does
    when it builds a model with ``mimic=False``.
    """

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, slots=True)
class Body:
    """A rigid body: mass (kg), centre of mass (m) and inertia about it (kg m²), body frame."""

    name: str
    mass: float
    com: Array
    inertia: Array
    links: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "com", _frozen_array(self.com, (3,)))
        object.__setattr__(self, "inertia", _frozen_array(self.inertia, (3, 3)))


@dataclass(frozen=True, slots=True)
class Joint:
    """A 1-dof joint moving body ``child`` relative to body ``parent``.

    ``placement`` (4, 4) is the joint frame in the parent body frame at q = 0; the
    child body frame is the joint frame after the motion (URDF convention). ``axis``
    is a unit vector in the joint frame.
    """

    name: str
    kind: JointKind
    parent: int
    child: int
    placement: Array
    axis: Array
    lower: float = -np.inf
    upper: float = np.inf
    velocity: float = np.inf
    effort: float = np.inf
    damping: float = 0.0
    friction: float = 0.0
    mimic: Mimic | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "placement", _frozen_array(self.placement, (4, 4)))
        object.__setattr__(self, "axis", _frozen_array(self.axis, (3,)))

    @property
    def is_revolute(self) -> bool:
        """True for revolute and continuous joints (they rotate about ``axis``)."""
        return self.kind != "prismatic"


@dataclass(frozen=True, slots=True)
class Frame:
    """A named frame (a URDF link, merged or not) fixed on body ``body``."""

    name: str
    body: int
    placement: Array

    def __post_init__(self) -> None:
        object.__setattr__(self, "placement", _frozen_array(self.placement, (4, 4)))


@dataclass(frozen=True)
class Robot:
    """An immutable robot model; all formulas are pure functions ``f(robot, q, ...)``."""

    name: str
    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...]
    floating_base: bool = False
    frames: tuple[Frame, ...] = ()
    gravity: Array = field(default_factory=lambda: _frozen_array(DEFAULT_GRAVITY))
    armature: Array | None = None
    findings: tuple[Finding, ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        nb = len(self.bodies)
        if len(self.joints) != nb - 1:
            raise ValueError(f"{nb} bodies need {nb - 1} joints, got {len(self.joints)}")
        for j, joint in enumerate(self.joints):
            if joint.child != j + 1 or not 0 <= joint.parent <= j:
                raise ValueError(f"joint {joint.name!r} breaks the topological layout")
        object.__setattr__(self, "gravity", _frozen_array(self.gravity, (3,)))
        arm = np.zeros(self.nv) if self.armature is None else self.armature
        object.__setattr__(self, "armature", _frozen_array(arm, (self.nv,)))
        # Supports: the joints on the path root -> body, in increasing order.
        supports: list[tuple[int, ...]] = [()]
        for joint in self.joints:
            supports.append(supports[joint.parent] + (joint.child - 1,))
        object.__setattr__(self, "_supports", tuple(supports))
        if not self.frames:
            frames = tuple(Frame(b.name, i, np.eye(4)) for i, b in enumerate(self.bodies))
            object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "_frame_index", {f.name: i for i, f in enumerate(self.frames)})

    # --- sizes and names -------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of movable 1-dof joints (the floating base not counted)."""
        return len(self.joints)

    @property
    def base_nq(self) -> int:
        """Configuration size of the root: 7 (position, quaternion) if floating, else 0."""
        return 7 if self.floating_base else 0

    @property
    def base_nv(self) -> int:
        """Velocity size of the root: 6 if floating, else 0."""
        return 6 if self.floating_base else 0

    @property
    def nq(self) -> int:
        """Size of q."""
        return self.base_nq + self.n_joints

    @property
    def nv(self) -> int:
        """Size of v (and of tau)."""
        return self.base_nv + self.n_joints

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the movable joints, in the order of q and v after the base block."""
        return tuple(j.name for j in self.joints)

    @property
    def dof_names(self) -> tuple[str, ...]:
        """One name per entry of v: base dofs as ``root_vx`` ... ``root_wz``, then joints."""
        base = ("root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz")
        return (base if self.floating_base else ()) + self.joint_names

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every named frame (all URDF links, merged ones included)."""
        return tuple(f.name for f in self.frames)

    def support(self, body: int) -> tuple[int, ...]:
        """Indices of the joints between the root and ``body`` (increasing)."""
        return self._supports[body]  # type: ignore[attr-defined,no-any-return]

    def frame(self, name: str) -> Frame:
        """The frame called ``name``.

        Raises:
            UnknownNameError: (also a KeyError) naming the robot, the name, the
                closest link names and the valid ones.
        """
        index = self._frame_index.get(name) if isinstance(name, str) else None  # type: ignore[attr-defined]
        if index is None:
            from .errors import UnknownNameError  # errors.py stays free of model imports

            raise UnknownNameError.lookup(self.name, "link", name, self.link_names)
        return self.frames[index]  # type: ignore[no-any-return]

    def joint_index(self, name: str) -> int:
        """Index of joint ``name`` among ``joints`` (add ``base_nv`` for its v index).

        Raises:
            UnknownNameError: (also a KeyError) as :meth:`frame`, for joints.
        """
        for j, joint in enumerate(self.joints):
            if joint.name == name:
                return j
        from .errors import UnknownNameError

        raise UnknownNameError.lookup(self.name, "joint", name, self.joint_names)

    @property
    def mass(self) -> float:
        """Total mass (kg)."""
        return float(sum(b.mass for b in self.bodies))

    def replace(self, **changes: object) -> Robot:
        """A copy with some fields changed (the model itself stays frozen)."""
        fields = {
            "name": self.name,
            "bodies": self.bodies,
            "joints": self.joints,
            "floating_base": self.floating_base,
            "frames": self.frames,
            "gravity": self.gravity,
            "armature": self.armature,
            "findings": self.findings,
            "source": self.source,
        }
        fields.update(changes)
        return Robot(**fields)  # type: ignore[arg-type]
