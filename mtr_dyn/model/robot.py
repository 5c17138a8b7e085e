"""The robot model: a frozen kinematic tree of rigid bodies joined by 1-dof and ball joints.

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
  adapters map them). A ball joint takes 4 entries of q: the unit quaternion
  ``(x, y, z, w)`` of the child frame in the joint frame (Pinocchio's
  ``JointModelSpherical``), so ``T_parent_child = placement · [R(quat), 0]``.
* ``v`` (nv,) = ``[Rᵀ ṗ (m/s, base frame), ω (rad/s, base frame)]`` when floating,
  then one rate per 1-dof joint, three per ball joint: the angular velocity of the
  child relative to the parent, in the child frame (Pinocchio's and MuJoCo's ball
  velocity). Base and ball rates are quasi-velocities: not the time derivative of q.
  :meth:`Robot.q_index` and :meth:`Robot.v_index` give where each joint starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import ModelError

Array = NDArray[np.float64]
JointKind = Literal["revolute", "continuous", "prismatic", "ball"]
MOVABLE_KINDS: tuple[str, ...] = ("revolute", "continuous", "prismatic", "ball")
#: The zero axis a ball joint stores: it has no axis, and a zero vector makes any
#: 1-dof formula applied to it by mistake give zero instead of a plausible value.
BALL_AXIS = (0.0, 0.0, 0.0)

DEFAULT_GRAVITY = (0.0, 0.0, -9.81)


def _frozen_array(
    a: object, shape: tuple[int, ...] | None = None, what: str = "array", file: str | None = None
) -> Array:
    """A read-only float copy of ``a``; a ModelError naming ``what`` if it is not numeric
    or not of ``shape``."""
    try:
        out = np.array(a, dtype=float)
    except (TypeError, ValueError):
        raise ModelError(
            f"{what}={a!r} is not numeric", file=file, element=what, value=a
        ) from None
    if shape is not None and out.shape != shape:
        raise ModelError(
            f"{what} has shape {out.shape}, expected {shape}", file=file, element=what, value=a
        )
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
        what = f"body {self.name!r}"
        object.__setattr__(self, "com", _frozen_array(self.com, (3,), f"{what} com"))
        object.__setattr__(
            self, "inertia", _frozen_array(self.inertia, (3, 3), f"{what} inertia")
        )


@dataclass(frozen=True, slots=True)
class Joint:
    """A joint moving body ``child`` relative to body ``parent``: 1-dof, or a ball.

    ``placement`` (4, 4) is the joint frame in the parent body frame at q = 0; the
    child body frame is the joint frame after the motion (URDF convention). ``axis``
    is a unit vector in the joint frame. A ``"ball"`` joint (spherical, 3 dof, q a
    unit quaternion, v the angular velocity in the child frame) has no axis: it is
    stored as :data:`BALL_AXIS` (zeros) whatever is passed, and its limits must be
    infinite (a ModelError otherwise: no cone limits).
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
        what = f"joint {self.name!r}"
        object.__setattr__(
            self, "placement", _frozen_array(self.placement, (4, 4), f"{what} placement")
        )
        if self.kind not in MOVABLE_KINDS:
            raise ModelError(
                f"{what} has kind {self.kind!r}; expected one of {', '.join(MOVABLE_KINDS)}",
                element=what,
                value=self.kind,
            )
        axis = BALL_AXIS if self.kind == "ball" else self.axis
        object.__setattr__(self, "axis", _frozen_array(axis, (3,), f"{what} axis"))
        if self.kind == "ball" and (np.isfinite(self.lower) or np.isfinite(self.upper)):
            raise ModelError(
                f"{what} is a ball joint with limits [{self.lower!r}, {self.upper!r}]; "
                "ball joints take no limits (keep them infinite)",
                element=what,
                value=(self.lower, self.upper),
            )

    @property
    def is_revolute(self) -> bool:
        """True for revolute and continuous joints (they rotate about ``axis``) and ball
        joints (they rotate, about three axes)."""
        return self.kind != "prismatic"

    @property
    def is_ball(self) -> bool:
        """True for a ball (spherical) joint."""
        return self.kind == "ball"

    @property
    def nq(self) -> int:
        """Entries of q: 4 for a ball joint (quaternion x, y, z, w), else 1."""
        return 4 if self.kind == "ball" else 1

    @property
    def nv(self) -> int:
        """Entries of v: 3 for a ball joint (ω in the child frame), else 1."""
        return 3 if self.kind == "ball" else 1


@dataclass(frozen=True, slots=True)
class Frame:
    """A named frame (a URDF link, merged or not) fixed on body ``body``."""

    name: str
    body: int
    placement: Array

    def __post_init__(self) -> None:
        object.__setattr__(
            self,
            "placement",
            _frozen_array(self.placement, (4, 4), f"frame {self.name!r} placement"),
        )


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
        file = self.source or self.name
        nb = len(self.bodies)
        if len(self.joints) != nb - 1:
            raise ModelError(
                f"{nb} bodies need {nb - 1} joints, got {len(self.joints)}", file=file
            )
        for j, joint in enumerate(self.joints):
            if joint.child != j + 1 or not 0 <= joint.parent <= j:
                raise ModelError(
                    f"joint {joint.name!r} (parent {joint.parent}, child {joint.child}) breaks "
                    f"the topological layout: joint {j} must move body {j + 1} from a body "
                    f"< {j + 1}",
                    file=file,
                    element=f"joint {joint.name!r}",
                )
        gravity = _frozen_array(self.gravity, (3,), "gravity", file)
        if not np.all(np.isfinite(gravity)):
            raise ModelError(
                f"gravity={self.gravity!r} is not finite (expected 3 finite numbers, m/s²)",
                file=file,
                element="gravity",
                value=self.gravity,
            )
        object.__setattr__(self, "gravity", gravity)
        q_start = np.cumsum([self.base_nq] + [joint.nq for joint in self.joints])
        v_start = np.cumsum([self.base_nv] + [joint.nv for joint in self.joints])
        object.__setattr__(self, "_q_start", tuple(int(i) for i in q_start))
        object.__setattr__(self, "_v_start", tuple(int(i) for i in v_start))
        object.__setattr__(self, "_has_ball", any(joint.is_ball for joint in self.joints))
        dof_joint = tuple(j for j, joint in enumerate(self.joints) for _ in range(joint.nv))
        object.__setattr__(self, "_dof_joint", dof_joint)
        arm = np.zeros(self.nv) if self.armature is None else self.armature
        armature = _frozen_array(arm, (self.nv,), "armature", file)
        if not np.all(np.isfinite(armature)):
            raise ModelError(
                f"armature={arm!r} is not finite", file=file, element="armature", value=arm
            )
        object.__setattr__(self, "armature", armature)
        # The parent body of each body (-1 for the root): supports are built from it on
        # demand, since storing every support costs O(n²) on a long chain.
        parents = np.array([-1] + [joint.parent for joint in self.joints], dtype=np.intp)
        parents.setflags(write=False)
        object.__setattr__(self, "_parents", parents)
        if not self.frames:
            frames = tuple(Frame(b.name, i, np.eye(4)) for i, b in enumerate(self.bodies))
            object.__setattr__(self, "frames", frames)
        object.__setattr__(self, "_frame_index", {f.name: i for i, f in enumerate(self.frames)})

    # --- sizes and names -------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of movable joints, ball joints included (the floating base not counted)."""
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
        """Size of q: the base block plus ``Joint.nq`` of every joint."""
        return self._q_start[-1]  # type: ignore[attr-defined, no-any-return]

    @property
    def nv(self) -> int:
        """Size of v (and of tau): the base block plus ``Joint.nv`` of every joint."""
        return self._v_start[-1]  # type: ignore[attr-defined, no-any-return]

    @property
    def has_ball(self) -> bool:
        """True when some joint is a ball joint (q is then longer than v by 1 per ball)."""
        return self._has_ball  # type: ignore[attr-defined, no-any-return]

    def q_index(self, j: int) -> int:
        """First index of joint ``j`` (0-based in ``joints``) in q, the base block included."""
        return self._q_start[self._joint_number(j)]  # type: ignore[attr-defined, no-any-return]

    def v_index(self, j: int) -> int:
        """First index of joint ``j`` (0-based in ``joints``) in v, the base block included."""
        return self._v_start[self._joint_number(j)]  # type: ignore[attr-defined, no-any-return]

    def _joint_number(self, j: int) -> int:
        if isinstance(j, bool) or not isinstance(j, int | np.integer) or not (
            0 <= j < self.n_joints
        ):
            raise IndexError(f"robot {self.name!r} has no joint {j!r} ({self.n_joints} joints)")
        return int(j)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the movable joints, in the order of q and v after the base block."""
        return tuple(j.name for j in self.joints)

    @property
    def dof_names(self) -> tuple[str, ...]:
        """One name per entry of v: base dofs as ``root_vx`` ... ``root_wz``, then joints
        (a ball joint ``b`` as ``b_wx``, ``b_wy``, ``b_wz``)."""
        base = ("root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz")
        names: list[str] = list(base) if self.floating_base else []
        for joint in self.joints:
            if joint.is_ball:
                names += [f"{joint.name}_wx", f"{joint.name}_wy", f"{joint.name}_wz"]
            else:
                names.append(joint.name)
        return tuple(names)

    @property
    def link_names(self) -> tuple[str, ...]:
        """Every named frame (all URDF links, merged ones included)."""
        return tuple(f.name for f in self.frames)

    def support(self, body: int) -> tuple[int, ...]:
        """Indices of the joints between the root and ``body`` (increasing).

        Walks the parent array up from ``body``: O(depth), nothing stored per body.
        """
        parents: Array = self._parents  # type: ignore[attr-defined]
        if not -len(parents) <= body < len(parents):
            raise IndexError(f"robot {self.name!r} has no body {body} ({len(parents)} bodies)")
        b = int(body) % len(parents)
        path: list[int] = []
        while b > 0:
            path.append(b - 1)  # joint b - 1 moves body b
            b = int(parents[b])
        path.reverse()
        return tuple(path)

    def support_dofs(self, body: int) -> tuple[int, ...]:
        """v indices of the joints between the root and ``body`` (increasing, base block
        excluded): :meth:`support` with each joint's ``nv`` entries (3 for a ball)."""
        support = self.support(body)
        if not self.has_ball:
            return tuple(self.base_nv + j for j in support)
        starts = self._v_start  # type: ignore[attr-defined]
        return tuple(i for j in support for i in range(starts[j], starts[j + 1]))

    def dof_joint(self) -> tuple[int, ...]:
        """The joint index of every entry of v after the base block (nv − base_nv,)."""
        return self._dof_joint  # type: ignore[attr-defined, no-any-return]

    def __repr__(self) -> str:
        return (
            f"Robot(name={self.name!r}, nq={self.nq}, nv={self.nv}, bodies={len(self.bodies)}, "
            f"floating_base={self.floating_base}, source={self.source!r})"
        )

    def frame(self, name: str) -> Frame:
        """The frame called ``name``.

        Raises:
            UnknownNameError: (also a KeyError) naming the robot, the name, the
                closest link names and the valid ones.
        """
        index = self._frame_index.get(name) if isinstance(name, str) else None  # type: ignore[attr-defined]
        if index is None:
            from mtr_dyn.errors import UnknownNameError  # errors.py stays free of model imports

            raise UnknownNameError.lookup(self.name, "link", name, self.link_names)
        return self.frames[index]  # type: ignore[no-any-return]

    def joint_index(self, name: str) -> int:
        """Index of joint ``name`` among ``joints`` (:meth:`v_index` gives its place in v).

        Raises:
            UnknownNameError: (also a KeyError) as :meth:`frame`, for joints.
        """
        for j, joint in enumerate(self.joints):
            if joint.name == name:
                return j
        from mtr_dyn.errors import UnknownNameError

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
