"""Live (the numpy path): the plan, bodies in groups, their column masks, and one chunk's columns.

See :mod:`mtr_dyn.dynamics.fast.dispatch` for the method (its module docstring): a group keeps the
union of its bodies' supports as columns, so its stacked com Jacobian ``U`` is dense
but for the zeros of the support pattern, and ``Σ_b J_bᵀ M_b J_b = Uᵀ M U`` is one
batched product. This module builds the per-robot plan (kept by the robot's layout,
:mod:`mtr_dyn.compiled.packing`),
the world-frame column axes and origins of a chunk, the stacked Jacobians of a group,
and the scatter of a group's block into the (nv, nv) or (nv,) result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mtr_dyn.compiled.layout import Layout, layout
from mtr_dyn.compiled.packing import WORK_BYTES_MAX
from mtr_dyn.dynamics.fast.grouping import make_groups, support_rows
from mtr_dyn.kinematics.forward import Kinematics, forward_kinematics_batch
from mtr_dyn.model.robot import Robot

Array = NDArray[np.float64]




@dataclass(frozen=True)
class _Group:
    bodies: Array  # (nG,) body indices
    cols: Array  # (nC,) v indices, increasing
    full: bool  # the group's columns are all of v: its block is added without a scatter
    flat: Array | None  # flat indices into (nv, nv) for the scatter (None: full, or too large)
    lin_s: Array  # (nG, 1, nC) 1.0 where the column is in the body's support and revolute
    pri_s: Array  # (nG, 1, nC) 1.0 where the column is in the body's support and prismatic


@dataclass(frozen=True)
class Plan:
    nv: int
    nb: int
    groups: tuple[_Group, ...]
    col_body: Array  # (nv,) body that carries axis k (base columns: body 0)
    masses: Array  # (nb,)
    inertia: Array  # (nb, 3, 3) body frame, about the com
    armature: Array  # (nv,)
    max_states: int  # states per numpy pass that keep the work arrays within WORK_BYTES_MAX


#: Largest scatter index kept per group (nC² int64 entries, 512 kB); a larger group
#: (only on long branches) scatters by (row, column) indexing instead.
_FLAT_MAX = 1 << 16


def _flat(cols: Array, nv: int) -> Array | None:
    if cols.size == nv or cols.size**2 > _FLAT_MAX:
        return None
    return (cols[:, None] * nv + cols[None, :]).ravel()


def build_plan(robot: Robot) -> Plan:
    """The per-robot constants of the numpy path (built once per robot and kept by its
    layout: :func:`plan`)."""
    nv = robot.nv
    off = robot.base_nv
    joints = [robot.joints[j] for j in robot.dof_joint()]  # the joint of each column
    revolute = np.array(
        ([False] * 3 + [True] * 3 if robot.floating_base else [])
        + [j.is_revolute for j in joints]
    )
    # A ball's axes turn with its child, a 1-dof axis is fixed in the parent (module doc).
    col_body = np.array(
        [0] * off + [j.child if j.is_ball else j.parent for j in joints], dtype=int
    )
    groups = []
    for bodies, cols in make_groups(robot):
        support = support_rows(robot, bodies, cols)[:, None, :]
        c = cols
        rev = revolute[c].astype(float)[None, None, :]
        groups.append(
            _Group(
                bodies=np.array(bodies, dtype=int),
                cols=c,
                full=len(cols) == nv,
                flat=_flat(c, nv),
                lin_s=support * rev,
                pri_s=support * (1.0 - rev),
            )
        )
    # Per state: ~8 arrays of a group's (nG, 6, nC) size (U, V, d, Jd, ...) plus the
    # (nv, nv) result and the (nb, 3, 3) world inertias.
    work = max([g.lin_s.size for g in groups] + [0]) * 6 * 8 * 8 + (nv * nv + 9 * nv) * 8
    p = Plan(
        nv=nv,
        nb=len(robot.bodies),
        groups=tuple(groups),
        col_body=col_body,
        masses=np.array([b.mass for b in robot.bodies]),
        inertia=np.stack([b.inertia for b in robot.bodies]),
        armature=np.asarray(robot.armature, dtype=float),
        max_states=max(1, WORK_BYTES_MAX // work),
    )
    return p


@dataclass(frozen=True)
class Frame:
    """World-frame quantities of one chunk shared by all kernels."""

    kin: Kinematics
    zT: Array  # (B, 3, nv) column axes, components first
    oT: Array  # (B, 3, nv) column origins
    Iw: Array  # (B, nb, 3, 3) R I Rᵀ about the com


def frame(robot: Robot, pl: Plan, q: Array) -> Frame:
    kin = forward_kinematics_batch(robot, q)
    B = q.shape[0]
    zT = np.empty((B, 3, pl.nv))
    oT = np.empty((B, 3, pl.nv))
    off = robot.base_nv
    if robot.floating_base:
        R0 = kin.R[:, 0]
        zT[:, :, 0:3] = R0  # column a of R0 is R e_a
        zT[:, :, 3:6] = R0
        oT[:, :, 0:6] = kin.p[:, 0, :, None]
    zT[:, :, off:] = np.swapaxes(kin.z, 1, 2)
    oT[:, :, off:] = np.swapaxes(kin.o, 1, 2)
    Iw = kin.R @ pl.inertia @ np.swapaxes(kin.R, 2, 3)
    return Frame(kin, zT, oT, Iw)


def cross3(a: Array, b: Array, out: Array) -> Array:
    """``a × b`` along axis -2 (components), written into ``out``; explicit components."""
    a0, a1, a2 = a[..., 0, :], a[..., 1, :], a[..., 2, :]
    b0, b1, b2 = b[..., 0, :], b[..., 1, :], b[..., 2, :]
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0, :])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1, :])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2, :])
    return out


def jacobians(fr: Frame, g: _Group) -> tuple[Array, Array, Array]:
    """Stacked com Jacobians of a group: ``U`` (B, nG, 6, nC), ``d = c_b − o_k``, ``z``.

    ``U[:, b, 0:3, k] = J_v`` and ``U[:, b, 3:6, k] = J_ω`` (world frame), zero
    outside the support.
    """
    B = fr.zT.shape[0]
    nG, nC = g.bodies.size, g.cols.size
    z = fr.zT[:, None, :, g.cols]  # (B, 1, 3, nC)
    d = fr.kin.com[:, g.bodies, :, None] - fr.oT[:, None, :, g.cols]  # (B, nG, 3, nC)
    U = np.empty((B, nG, 6, nC))
    Jv = cross3(z, d, U[:, :, 0:3])
    Jv *= g.lin_s
    Jv += z * g.pri_s
    np.multiply(z, g.lin_s, out=U[:, :, 3:6])
    return U, d, z


def scatter(out: Array, g: _Group, block: Array) -> None:
    B, nC = out.shape[0], g.cols.size
    if g.full:
        out += block.reshape(out.shape)
    elif g.flat is not None:
        flat = out.reshape(B, -1)
        flat[:, g.flat] += block.reshape(B, -1)
    else:
        out[:, g.cols[:, None], g.cols[None, :]] += block.reshape(B, nC, nC)


def passes(pl: Plan, q: Array) -> list[slice]:
    """Slices of at most ``pl.max_states`` states covering the chunk."""
    return [slice(i, i + pl.max_states) for i in range(0, q.shape[0], pl.max_states)]


def scatter_vec(out: Array, g: _Group, x: Array) -> None:
    if g.full:
        out += x
    else:
        out[:, g.cols] += x


def _build_plan(lay: Layout) -> Plan:
    """The numpy path's plan of the layout's robot (:func:`build_plan`)."""
    return build_plan(lay.robot)


# The plan is a part of the robot's one layout, registered by the floor that knows it.
Layout.part("plan", _build_plan)


def plan(robot: Robot) -> Plan:
    """``layout(robot).plan``: the numpy path's groups, built once per robot."""
    return layout(robot).plan
