"""Every map between the mtr_dyn coordinate layout and the engines' layouts, in one place.

The mtr_dyn layout ("ours"):

* ``q = [p_world (3), quat_world_base (qx, qy, qz, qw)]`` if floating, then one angle (rad)
  or displacement (m) per joint of ``joint_names``; continuous joints are plain angles.
* ``v = [v_lin_base = R_world_baseᵀ ṗ_world (3), ω_base (3)]`` if floating, then one rate
  per joint; ``a = dv/dt`` likewise (note ``d/dt v_lin_base ≠ R_world_baseᵀ p̈``).

Pinocchio (``buildModelFromUrdf``, free-flyer root): q ``[p, qx, qy, qz, qw, joints]``,
v ``[v_lin_base, ω_base, joints]``: the same base convention as ours; joints sit at
``idx_q``/``idx_v`` (depth-first, siblings sorted by name) and continuous joints take two
q slots ``(cos θ, sin θ)``.

MuJoCo (URDF import, free joint added on the root body): qpos ``[p, qw, qx, qy, qz,
joints]``, qvel ``[ṗ_world, ω_base, joints]``; joints sit at ``jnt_qposadr`` /
``jnt_dofadr`` (URDF file order); continuous joints are plain angles.

MJCF (``mjcf_engines``): a body with several joints is, in our model, a chain of one-joint
bodies in MJCF order. A ball joint is ours as ``q = (qx, qy, qz, qw)`` of the child relative
to the joint frame, ``v = ω`` in the child frame. MuJoCo stores the same ``ω`` but the
quaternion ``(qw, qx, qy, qz)``; Pinocchio's ``JointModelSpherical`` stores both as we do.
Pinocchio merges the joints of one body into a ``JointModelComposite`` named
``Composite_<first joint>``; its q and v are its parts' in MJCF order, so each of our
joints sits at the composite's ``idx_q``/``idx_v`` plus the sizes of the parts before it.

Drake (``MultibodyPlant``, continuous time; the root body on a ``QuaternionFloatingJoint``
when floating): q ``[qw, qx, qy, qz, p_world, joints]``, v ``[ω_world, ṗ_world, joints]``
(angular first, both in the world frame); joints sit at ``position_start`` /
``velocity_start``; continuous joints are plain angles. ``CalcGravityGeneralizedForces``
is ``−g`` and the spatial Jacobians put the angular rows first (section "Drake" below).

iDynTree (``KinDynComputations``, ``BODY_FIXED_REPRESENTATION``): always free-floating,
``ν = [R_wbᵀ ṗ_b, ω_b, joints]`` of its base link b and ``ν̇ = dν/dt``: ours when b is our
root. The base pose goes in as a 4 x 4 ``world_H_b`` (our quaternion as a rotation
matrix); joints sit at their ``getDOFsOffset`` (found by name). A massless root welded to
one link is an additional frame of that link: the base block then maps through the
constant adjoint ``Ad(b_H_root)``. Frame Jacobians come in the frame's own axes (linear
rows first) and are rotated to world-aligned axes. A fixed base is the joint block.

The Drake and iDynTree maps live in :mod:`~mtr_dyn.engines.conventions.drake` and
:mod:`~mtr_dyn.engines.conventions.idyntree` (re-exported here), so that this file stays
readable; every map is reached as ``conventions.<name>``.

Each function below is pure (arrays in, new arrays out) and states its derivation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Size of the free-flyer block of q (position + quaternion) and of v (linear + angular).
FREE_FLYER_NQ = 7
FREE_FLYER_NV = 6


class ConventionError(ValueError):
    """A layout cannot be mapped (a joint is missing, unsupported or duplicated)."""


# --------------------------------------------------------------------------------------
# Name-based permutations
# --------------------------------------------------------------------------------------
def index_by_name(ours: Sequence[str], theirs: Sequence[str]) -> np.ndarray:
    """Indices ``idx`` with ``theirs[idx[k]] == ours[k]``: a permutation by name.

    Positions are never trusted (Pinocchio orders depth-first with siblings sorted by
    name, MuJoCo in URDF file order); every joint is found by its name.

    Raises:
        ConventionError: if a name of ``ours`` is missing from ``theirs`` or repeated.
    """
    pos = {name: i for i, name in enumerate(theirs)}
    if len(pos) != len(theirs):
        raise ConventionError(f"duplicate joint names in {list(theirs)}")
    missing = [n for n in ours if n not in pos]
    if missing:
        raise ConventionError(f"joints {missing} not found; available: {sorted(pos)}")
    return np.array([pos[n] for n in ours], dtype=int)


#: q and v sizes of a ball joint: a unit quaternion, and the angular velocity (child frame).
BALL_NQ = 4
BALL_NV = 3


def _joint_sizes(n_joints: int, ball: Sequence[bool]) -> tuple[list[int], list[int]]:
    """Per joint ``(nq, nv)``: 4 and 3 for a ball joint, 1 and 1 otherwise.

    ``ball`` may be empty: every joint is then a 1-dof joint (the URDF layouts).
    """
    flags = list(ball) if ball else [False] * n_joints
    if len(flags) != n_joints:
        raise ConventionError(f"{len(flags)} ball flags for {n_joints} joints")
    return ([BALL_NQ if b else 1 for b in flags], [BALL_NV if b else 1 for b in flags])


def _expand(starts: Sequence[int], sizes: Sequence[int]) -> list[int]:
    """``[s, s+1, …, s+n-1]`` for each ``(s, n)``, concatenated."""
    return [s + i for s, n in zip(starts, sizes, strict=True) for i in range(n)]


class _JointSizes:
    """``joint_nq``/``joint_nv`` of a layout with ``joint_names`` and ``ball`` fields."""

    joint_names: tuple[str, ...]
    ball: tuple[bool, ...]

    @property
    def joint_nq(self) -> list[int]:
        """Our q entries per joint (1, or 4 for a ball joint)."""
        return _joint_sizes(len(self.joint_names), self.ball)[0]

    @property
    def joint_nv(self) -> list[int]:
        """Our v entries per joint (1, or 3 for a ball joint)."""
        return _joint_sizes(len(self.joint_names), self.ball)[1]


@dataclass(frozen=True)
class PinocchioLayout(_JointSizes):
    """Where each of our joints sits in Pinocchio's q and v.

    Attributes:
        floating: whether joint 1 is a free flyer.
        idx_q, idx_v: first index in Pinocchio's q and v of each joint of ``joint_names``
            (a joint's own ``idx_q``/``idx_v``, or its part's offset inside a composite).
        continuous: per joint, True when Pinocchio stores it as ``(cos θ, sin θ)``.
        nq, nv: Pinocchio's ``model.nq``, ``model.nv``.
        ball: per joint, True for a spherical joint (q 4 entries (x, y, z, w), v 3 in the
            child frame, the same as ours); empty means no ball joints.
    """

    floating: bool
    joint_names: tuple[str, ...]
    idx_q: tuple[int, ...]
    idx_v: tuple[int, ...]
    continuous: tuple[bool, ...]
    nq: int
    nv: int
    ball: tuple[bool, ...] = ()

    @property
    def v_index(self) -> np.ndarray:
        """``iv`` with ``v_ours[k] == v_pin[iv[k]]`` (so ``M_ours = M_pin[iv][:, iv]``)."""
        base = list(range(FREE_FLYER_NV)) if self.floating else []
        return np.array(base + _expand(self.idx_v, self.joint_nv), dtype=int)


@dataclass(frozen=True)
class MujocoLayout(_JointSizes):
    """Where each of our joints sits in MuJoCo's qpos and qvel.

    Attributes:
        floating: whether a free joint was added on the root body.
        free_qposadr, free_dofadr: addresses of the free joint (-1 if fixed base).
        qposadr, dofadr: ``jnt_qposadr``/``jnt_dofadr`` of each joint of ``joint_names``.
        nq, nv: ``model.nq``, ``model.nv``.
        ball: per joint, True for a ball joint (qpos 4 entries (w, x, y, z), qvel 3 in the
            child frame); empty means no ball joints.
    """

    floating: bool
    joint_names: tuple[str, ...]
    free_qposadr: int
    free_dofadr: int
    qposadr: tuple[int, ...]
    dofadr: tuple[int, ...]
    nq: int
    nv: int
    ball: tuple[bool, ...] = ()

    @property
    def v_index(self) -> np.ndarray:
        """``iv`` with ``v_ours[k] == qvel[iv[k]]`` up to the base rotation (see ``S``)."""
        base = list(range(self.free_dofadr, self.free_dofadr + 6)) if self.floating else []
        return np.array(base + _expand(self.dofadr, self.joint_nv), dtype=int)


# --------------------------------------------------------------------------------------
# Continuous joints: θ <-> (cos θ, sin θ)
# --------------------------------------------------------------------------------------
def cos_sin_from_angle(theta: float) -> np.ndarray:
    """Pinocchio's unbounded revolute joint stores the unit complex number ``e^{iθ}``."""
    return np.array([np.cos(theta), np.sin(theta)])


def angle_from_cos_sin(cos_sin: np.ndarray) -> float:
    """Inverse of :func:`cos_sin_from_angle`: ``θ = atan2(sin, cos)`` in (-π, π]."""
    return float(np.arctan2(cos_sin[1], cos_sin[0]))


# --------------------------------------------------------------------------------------
# Free-flyer quaternion: (x, y, z, w) <-> (w, x, y, z)
# --------------------------------------------------------------------------------------
def quat_wxyz_from_xyzw(quat_xyzw: np.ndarray) -> np.ndarray:
    """Ours and Pinocchio store ``(qx, qy, qz, qw)``; MuJoCo stores ``(qw, qx, qy, qz)``."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=float)
    return np.array([w, x, y, z])


def quat_xyzw_from_wxyz(quat_wxyz: np.ndarray) -> np.ndarray:
    """Inverse of :func:`quat_wxyz_from_xyzw`."""
    w, x, y, z = np.asarray(quat_wxyz, dtype=float)
    return np.array([x, y, z, w])


def matrix_from_quat_xyzw(quat_xyzw: np.ndarray) -> np.ndarray:
    """``R_world_base`` from a unit quaternion ``(qx, qy, qz, qw)`` (Hamilton convention)."""
    x, y, z, w = np.asarray(quat_xyzw, dtype=float) / np.linalg.norm(quat_xyzw)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_xyzw_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(qx, qy, qz, qw)`` with ``qw >= 0`` of a rotation matrix."""
    R = np.asarray(R, dtype=float)
    # Shepperd's method: pick the largest of (trace, R00, R11, R22) for stability.
    tr = np.trace(R)
    k = int(np.argmax([tr, R[0, 0], R[1, 1], R[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
    q = np.array(q)
    return q if q[3] >= 0 else -q


# --------------------------------------------------------------------------------------
# Configuration maps
# --------------------------------------------------------------------------------------
def pin_root_pose_from_ours(
    p_world: np.ndarray, R_world_base: np.ndarray, R_root: np.ndarray, p_root: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Free-flyer pose in Pinocchio's q when the root joint has a placement ``(R_root, p_root)``.

    Pinocchio places the base at ``T_root · T_joint(q)`` (the body sits at the joint frame),
    so ``R_world_base = R_root R_q`` and ``p_world = p_root + R_root p_q``: invert for
    ``(p_q, R_q)``. Built by ``buildModelFromUrdf`` directly the placement is the identity;
    some loaders rotate it. Base-frame velocities are unaffected (joint frame = base frame).
    """
    R_q = R_root.T @ R_world_base
    p_q = R_root.T @ (np.asarray(p_world) - p_root)
    return p_q, R_q


def pin_q_from_ours(
    q: np.ndarray, lay: PinocchioLayout, R_root: np.ndarray | None = None,
    p_root: np.ndarray | None = None, *, cos_sin: Callable[[float], np.ndarray] | None = None,
) -> np.ndarray:
    """Our q -> Pinocchio q: base pose (through the root placement), joints by ``idx_q``,
    continuous joints as ``(cos θ, sin θ)`` (``cos_sin``; None: :func:`cos_sin_from_angle`)."""
    q = np.asarray(q, dtype=float)
    q_pin = np.zeros(lay.nq)
    n0 = 0
    if lay.floating:
        n0 = FREE_FLYER_NQ
        quat = q[3:7] / np.linalg.norm(q[3:7])
        if R_root is None:
            q_pin[:3], q_pin[3:7] = q[:3], quat
        else:
            p_q, R_q = pin_root_pose_from_ours(q[:3], matrix_from_quat_xyzw(quat), R_root,
                                               p_root)
            q_pin[:3], q_pin[3:7] = p_q, quat_xyzw_from_matrix(R_q)
    k = n0
    for iq, cont, n in zip(lay.idx_q, lay.continuous, lay.joint_nq, strict=True):
        if cont:
            q_pin[iq:iq + 2] = (cos_sin or cos_sin_from_angle)(q[k])
        elif n == BALL_NQ:
            # Pinocchio's spherical joint stores (x, y, z, w), as we do: normalise only.
            q_pin[iq:iq + 4] = q[k:k + 4] / np.linalg.norm(q[k:k + 4])
        else:
            q_pin[iq] = q[k]
        k += n
    return q_pin


def mj_qpos_from_ours(q: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """Our q -> MuJoCo qpos: quaternions (free and ball) reordered to ``(w, x, y, z)``,
    joints by qposadr."""
    q = np.asarray(q, dtype=float)
    qpos = np.zeros(lay.nq)
    k = 0
    if lay.floating:
        k, a = FREE_FLYER_NQ, lay.free_qposadr
        qpos[a:a + 3] = q[:3]
        qpos[a + 3:a + 7] = quat_wxyz_from_xyzw(q[3:7] / np.linalg.norm(q[3:7]))
    for a, n in zip(lay.qposadr, lay.joint_nq, strict=True):
        if n == BALL_NQ:
            qpos[a:a + 4] = quat_wxyz_from_xyzw(q[k:k + 4] / np.linalg.norm(q[k:k + 4]))
        else:
            qpos[a] = q[k]
        k += n
    return qpos


def ours_q_from_mj_qpos(qpos: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """Inverse of :func:`mj_qpos_from_ours`."""
    qpos = np.asarray(qpos, dtype=float)
    parts = []
    if lay.floating:
        a = lay.free_qposadr
        parts = [qpos[a:a + 3], quat_xyzw_from_wxyz(qpos[a + 3:a + 7])]
    for a, n in zip(lay.qposadr, lay.joint_nq, strict=True):
        parts.append(quat_xyzw_from_wxyz(qpos[a:a + 4]) if n == BALL_NQ else qpos[a:a + 1])
    return np.concatenate(parts) if parts else np.zeros(0)


# --------------------------------------------------------------------------------------
# Velocity, force, matrix maps
# --------------------------------------------------------------------------------------
def mj_velocity_map(q: np.ndarray, lay: MujocoLayout) -> np.ndarray:
    """``S`` with ``v_ours = S qvel``: ``S = blkdiag(R_world_baseᵀ, I₃, P)`` in our rows.

    MuJoCo's free joint stores ``ṗ_world``; we store ``v_lin_base = Rᵀ ṗ_world``; the
    angular part is in the base frame on both sides; ``P`` permutes the other dofs by name
    (a ball joint's three rates are in the child frame on both sides: an identity block).
    S is orthogonal (rotation and permutation blocks), so ``S⁻¹ = Sᵀ``. Power is invariant
    (``τ_mjᵀ qvel = τ_oursᵀ v_ours``), hence ``τ_mj = Sᵀ τ_ours``, ``M_mj = Sᵀ M_ours S``,
    ``J_mj = J_ours S``.
    """
    nv = lay.nv
    S = np.zeros((nv, nv))
    rows = np.arange(nv)
    iv = lay.v_index
    n0 = 0
    if lay.floating:
        n0, d = FREE_FLYER_NV, lay.free_dofadr
        R = matrix_from_quat_xyzw(np.asarray(q, dtype=float)[3:7])
        S[0:3, d:d + 3] = R.T
        S[3:6, d + 3:d + 6] = np.eye(3)
    S[rows[n0:], iv[n0:]] = 1.0
    return S


def velocity_product_term(v: np.ndarray, floating: bool) -> np.ndarray:
    """``a0 = Ṡ qvel`` in our coordinates: ``a_ours = S a_mj + a0``.

    ``v_lin = Rᵀ ṗ`` so ``d/dt v_lin = Ṙᵀ ṗ + Rᵀ p̈``; with ``Ṙ = R [ω]×`` (ω in the base
    frame) ``Ṙᵀ ṗ = −[ω]× Rᵀ ṗ = −ω × v_lin = v_lin × ω``. Every other entry of S is
    constant, so ``a0 = [v_lin × ω, 0, …, 0]`` (zero for a fixed base).
    """
    v = np.asarray(v, dtype=float)
    a0 = np.zeros_like(v)
    if floating:
        a0[0:3] = np.cross(v[0:3], v[3:6])
    return a0


def mj_qvel_from_ours(v: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``qvel = S⁻¹ v_ours = Sᵀ v_ours`` (S orthogonal)."""
    return S.T @ np.asarray(v, dtype=float)


def mj_qacc_from_ours(a: np.ndarray, S: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """``qacc = Sᵀ (a_ours − a0)``, from ``a_ours = S qacc + Ṡ qvel``."""
    return S.T @ (np.asarray(a, dtype=float) - a0)


def ours_acc_from_mj(qacc: np.ndarray, S: np.ndarray, a0: np.ndarray) -> np.ndarray:
    """``a_ours = S qacc + a0``."""
    return S @ qacc + a0


def mj_force_from_ours(tau: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``τ_mj = Sᵀ τ_ours`` (same power in both coordinates)."""
    return S.T @ np.asarray(tau, dtype=float)


def ours_force_from_mj(tau_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``τ_ours = S⁻ᵀ τ_mj = S τ_mj``."""
    return S @ tau_mj


def ours_matrix_from_mj(M_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``M_ours = S⁻ᵀ M_mj S⁻¹ = S M_mj Sᵀ`` (kinetic energy is invariant)."""
    return S @ M_mj @ S.T


def ours_jacobian_from_mj(J_mj: np.ndarray, S: np.ndarray) -> np.ndarray:
    """``J_ours = J_mj S⁻¹ = J_mj Sᵀ`` (same twist from ``J_mj qvel = J_ours v_ours``)."""
    return J_mj @ S.T


def ours_bias_from_mj(
    b_mj: np.ndarray, S: np.ndarray, M_ours: np.ndarray, a0: np.ndarray
) -> np.ndarray:
    """Bias forces in our coordinates from MuJoCo's ``qfrc_bias``.

    ``τ_mj = M_mj qacc + b_mj`` and ``τ_ours = M_ours a_ours + b_ours`` with ``τ_mj = Sᵀ
    τ_ours``, ``a_ours = S qacc + a0`` give ``b_mj = Sᵀ (b_ours + M_ours a0)``, i.e.
    ``b_mj = Sᵀ rnea_ours(q, v, a0)``; so ``b_ours = S b_mj − M_ours a0``.
    """
    return S @ b_mj - M_ours @ a0


def ours_from_pin_vector(x_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """A v-sized Pinocchio vector (velocity, acceleration, force) in our order."""
    return np.asarray(x_pin)[lay.v_index]


def pin_from_ours_vector(x: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """Inverse of :func:`ours_from_pin_vector` (the base block is shared, see module doc)."""
    out = np.zeros(lay.nv)
    out[lay.v_index] = x
    return out


def ours_from_pin_matrix(A_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """An nv x nv Pinocchio matrix (M, C) in our order: ``A[iv][:, iv]``."""
    iv = lay.v_index
    return np.asarray(A_pin)[np.ix_(iv, iv)]


def ours_from_pin_jacobian(J_pin: np.ndarray, lay: PinocchioLayout) -> np.ndarray:
    """A 6 x nv Pinocchio Jacobian with columns in our order."""
    # eigenpy hands a 6 x 1 matrix back as a vector: restore the column axis.
    return np.asarray(J_pin).reshape(6, -1)[:, lay.v_index]


# --------------------------------------------------------------------------------------
# Armature
# --------------------------------------------------------------------------------------
def armature_from_rotor(rotor_inertia: float, gear_ratio: float) -> float:
    """Reflected rotor inertia ``I_rotor n²`` added to the joint's diagonal entry of M.

    A rotor spinning at ``n q̇`` stores ``½ I_rotor n² q̇²``; both engines add the
    armature to ``M[i, i]`` (Pinocchio ``model.armature``, MuJoCo ``dof_armature``).
    """
    return float(rotor_inertia) * float(gear_ratio) ** 2


def armature_from_srdf(srdf_path: str | Path, joint_names: Sequence[str]) -> np.ndarray:
    """Armature per joint (in ``joint_names`` order) from an SRDF's ``<rotor_params>``.

    ``mass`` is the rotor inertia (Pinocchio's ``loadRotorParameters`` reads it so);
    joints without rotor parameters get 0. The one SRDF parser of the project is
    :func:`mtr_dyn.io.registry.srdf_armature`; this gives its result as an array.
    """
    from mtr_dyn.io.registry import srdf_armature

    arm = srdf_armature(srdf_path, list(joint_names))
    return np.array([arm[n] for n in joint_names], dtype=float)


# --------------------------------------------------------------------------------------
# Drake and iDynTree: in modules of their own, reached from here
# --------------------------------------------------------------------------------------
_SECTIONS = ("mtr_dyn.engines.conventions.drake", "mtr_dyn.engines.conventions.idyntree")


def __getattr__(name: str):
    """``conventions.<name>`` for the Drake and iDynTree maps (PEP 562): imported on first
    use, since those modules import the shared helpers above from this one."""
    import importlib

    for section in _SECTIONS:
        module = importlib.import_module(section)
        if name in module.__all__:
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
