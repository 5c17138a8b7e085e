"""Reference configurations: the neutral q and random q within the joint limits.

The counterparts of Pinocchio's ``pinocchio.neutral(model)`` and
``pinocchio.randomConfiguration(model)``, in this package's layout of q (see
:mod:`mtr_dyn.model.robot`): ``[p (m), quat (x, y, z, w)]`` for a floating base, then one
coordinate per 1-dof joint (continuous joints are plain angles) and a unit
quaternion ``(x, y, z, w)`` per ball joint.

Where a limit is infinite (continuous joints, joints without ``<limit>``, the
base position) Pinocchio's ``randomConfiguration`` refuses to draw; here the
range is replaced by a documented one instead: ``±UNBOUNDED_ANGLE_RANGE`` rad for
a rotation, ``±UNBOUNDED_LENGTH_RANGE`` m for a translation (a half-bounded joint
gets a range of the same width from its finite limit).
"""

from __future__ import annotations

import math
import operator

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.errors import ModelError, StateError
from mtr_dyn.model.robot import Robot
from mtr_dyn.model.rotations import matrix_from_quaternion, quaternion_exp, quaternion_multiply
from mtr_dyn.model.state import configuration, matching, result

Array = NDArray[np.float64]

# Range of an unbounded rotation: one full turn, centred on 0 (rad).
UNBOUNDED_ANGLE_RANGE = math.pi
# Range of an unbounded translation (prismatic joint, base position), m: the reach
# of the robots this package is for (arms and legged robots of ~1 m).
UNBOUNDED_LENGTH_RANGE = 1.0


def _batch_shape(robot: Robot, size: object) -> tuple[int, ...]:
    if size is None:
        return (robot.nq,)
    if isinstance(size, bool):
        raise StateError(f"size must be None or an integer >= 0, got {size!r}")
    try:
        n = operator.index(size)  # ints and numpy integers, not 2.5 or "3"
    except TypeError:
        raise StateError(f"size must be None or an integer >= 0, got {size!r}") from None
    if n < 0:
        raise StateError(f"size must be None or an integer >= 0, got {n}")
    return (n, robot.nq)


def neutral(robot: Robot, size: int | None = None) -> Array:
    """The neutral configuration (nq,), or (size, nq) copies of it.

    Zero for every 1-dof joint, the identity quaternion ``(x, y, z, w) = (0, 0, 0, 1)``
    for every ball joint, the base at the world origin with the identity
    quaternion: Pinocchio's ``neutral``. As there,
    a joint whose limits exclude 0 is still 0 (the neutral q is a reference, not
    a reachable pose); use :func:`random_configuration` for q within the limits.
    """
    q = np.zeros(_batch_shape(robot, size))
    if robot.floating_base:
        q[..., 6] = 1.0
    for j, joint in enumerate(robot.joints):
        if joint.is_ball:
            q[..., robot.q_index(j) + 3] = 1.0
    return q


def joint_ranges(robot: Robot) -> tuple[Array, Array]:
    """``(lower, upper)`` (n_joints,) of the joints, infinite sides replaced (module doc).

    A ball joint (no limits; its q is a quaternion) gets ``±UNBOUNDED_ANGLE_RANGE``
    as a continuous joint does; :func:`random_configuration` does not use it.

    Raises:
        ModelError: a joint with ``lower > upper``, which no configuration satisfies.
    """
    lower = np.empty(robot.n_joints)
    upper = np.empty(robot.n_joints)
    for j, joint in enumerate(robot.joints):
        half = UNBOUNDED_ANGLE_RANGE if joint.is_revolute else UNBOUNDED_LENGTH_RANGE
        lo, hi = joint.lower, joint.upper
        if lo > hi:
            raise ModelError(
                f"lower limit {lo!r} > upper limit {hi!r}: no configuration is within them",
                file=robot.source or None,
                element=f"<joint name={joint.name!r}>/limit",
            )
        if not math.isfinite(lo) and not math.isfinite(hi):
            lo, hi = -half, half
        elif not math.isfinite(lo):
            lo = hi - 2.0 * half
        elif not math.isfinite(hi):
            hi = lo + 2.0 * half
        lower[j], upper[j] = lo, hi
    return lower, upper


def random_configuration(
    robot: Robot, rng: np.random.Generator, size: int | None = None
) -> Array:
    """A random q (nq,), or (size, nq): uniform within the joint limits.

    * joints: uniform in ``[lower, upper]`` (infinite limits: see the module doc);
    * floating base: position uniform in ``±UNBOUNDED_LENGTH_RANGE`` m per axis,
      quaternion uniform on SO(3) (Shoemake's method: unit norm by construction);
    * ball joints: a quaternion uniform on SO(3), as the base's.

    The same generator state gives the same q (pass ``np.random.default_rng(seed)``).

    Raises:
        StateError: ``rng`` is not a ``numpy.random.Generator``, or a bad ``size``.
        ModelError: a joint with ``lower > upper``.
    """
    if not isinstance(rng, np.random.Generator):
        raise StateError(
            f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), "
            f"got {type(rng).__name__}"
        )
    shape = _batch_shape(robot, size)
    B = 1 if size is None else shape[0]
    q = np.empty((B, robot.nq))
    if robot.floating_base:
        r = UNBOUNDED_LENGTH_RANGE
        q[:, 0:3] = rng.uniform(-r, r, (B, 3))
        q[:, 3:7] = _uniform_quaternions(rng, B)
    lower, upper = joint_ranges(robot)
    if not robot.has_ball:
        q[:, robot.base_nq :] = rng.uniform(lower, upper, (B, robot.n_joints))
        return q.reshape(shape)
    # Same draws as above for the 1-dof joints (one (B, n1) uniform), then the balls.
    one = [j for j, joint in enumerate(robot.joints) if not joint.is_ball]
    cols = [robot.q_index(j) for j in one]
    q[:, cols] = rng.uniform(lower[one], upper[one], (B, len(one)))
    for j, joint in enumerate(robot.joints):
        if joint.is_ball:
            s = robot.q_index(j)
            q[:, s : s + 4] = _uniform_quaternions(rng, B)
    return q.reshape(shape)


def _uniform_quaternions(rng: np.random.Generator, B: int) -> Array:
    """(B, 4) quaternions ``(x, y, z, w)`` uniform on SO(3) (Shoemake), unit by construction."""
    u1, u2, u3 = rng.uniform(0.0, 1.0, (3, B))
    a, b = np.sqrt(1.0 - u1), np.sqrt(u1)
    return np.stack(
        [
            a * np.sin(2.0 * math.pi * u2),
            a * np.cos(2.0 * math.pi * u2),
            b * np.sin(2.0 * math.pi * u3),
            b * np.cos(2.0 * math.pi * u3),
        ],
        axis=1,
    )


def integrate(robot: Robot, q: object, dv: object) -> Array:
    """The configuration reached from q by the velocity increment ``dv`` (nv,) in unit time.

    1-dof joints: ``q + dv``. Ball joints and the base rotation: ``quat ⊗ exp(dv_ω)``
    (the increment is in the child, resp. base, frame: right multiplication, as
    ``v`` is). Base position: ``p + R dv_lin`` (first order in the rotation: the
    direction of ``v_lin`` at q, which is what a derivative along ``v`` needs).
    q (nq,) or (B, nq), dv (nv,) or (B, nv); returns the shape of q.
    """
    qb, single = configuration(robot, q)
    db = matching(robot, dv, qb.shape[0], "dv")
    out = qb.copy()
    if robot.floating_base:
        R = matrix_from_quaternion(qb[:, 3:7])
        out[:, 0:3] += np.einsum("bij,bj->bi", R, db[:, 0:3])
        out[:, 3:7] = quaternion_multiply(qb[:, 3:7], quaternion_exp(db[:, 3:6]))
    for j, joint in enumerate(robot.joints):
        s, t = robot.q_index(j), robot.v_index(j)
        if joint.is_ball:
            step = quaternion_exp(db[:, t : t + 3])
            out[:, s : s + 4] = quaternion_multiply(qb[:, s : s + 4], step)
        else:
            out[:, s] += db[:, t]
    return result(out, single, "integrate", robot, q=qb, dv=db)
