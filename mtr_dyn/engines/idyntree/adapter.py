"""iDynTree adapter: the URDF read by iDynTree's own parser, spoken in mtr_dyn layout.

Frame representation: ``BODY_FIXED_REPRESENTATION``. Its base twist is ``[R_wbᵀ ṗ_b,
ω_b]`` (linear first, base axes) and its base acceleration the time derivative of that
twist: exactly our ``v`` and ``a`` of the root. M, the bias, gravity and inverse
dynamics then need no base-velocity transform and no velocity-product term (MIXED's
base twist ``[ṗ_b, ω_world]`` would need MuJoCo's ``S`` and ``Ṡ v``; measured: body-fixed
M, bias and τ equal Pinocchio's to ~1e-15). The price is one rotation of each frame
Jacobian, whose rows come in the frame's own axes (``conventions.ours_from_idyntree_
jacobian``).

iDynTree is always free-floating. A fixed base is our root link held at the world
origin at rest (``setFloatingBase``, identity transform, zero base twist and base
acceleration) and the joint block of each free-floating quantity (rows/columns 6:).
iDynTree's URDF parser turns a massless link welded to one other link into an
*additional frame* of that link (ur5's ``world``, a1's ``base``, panda's
``panda_hand_tcp``): if that is our root, iDynTree's base is the link carrying it and
the constant adjoint ``Ad(b_H_root)`` maps the base block (``IDynTreeLayout.Ad_root``).

Added by the adapter (iDynTree's KinDynComputations has no rotor inertia): the SRDF
armature on M's diagonal, ``arm · a`` in τ, in the forward-dynamics solve and in the
kinetic energy. Meshes are never opened (iDynTree stores mesh file names only).
"""

from __future__ import annotations

import xml.etree.ElementTree as StdET
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.base import EngineRefused, QuantityUnavailable
from mtr_dyn.engines.derivative_methods import NONE
from mtr_dyn.engines.messages import captured_engine_messages
from mtr_dyn.engines.pinocchio.adapter import BodyInertia

_ENGINE = "idyntree"
#: Why the derivative methods raise. Checked in idyntree 15.1: KinDynComputations offers
#: the mass matrix, the Coriolis matrix and Ṁ = C + Cᵀ (getCoriolisAndMassMatrices), i.e.
#: ∂M/∂q along v only, but no derivative of τ, q̈ or g with respect to q or v.
NO_DERIVATIVES = (
    "iDynTree has no derivatives of the dynamics (KinDynComputations gives M, C and "
    "the time derivative of M, not ∂τ/∂q, ∂τ/∂v, ∂q̈/∂q or ∂g/∂q)"
)
_NV0 = cv.FREE_FLYER_NV


@dataclass(frozen=True)
class IDynTreeRobot:
    """A ``KinDynComputations`` behind the mtr_dyn layout (``kd`` holds the state).

    Attributes:
        base_link: iDynTree's floating-base link (our root, or the link carrying it).
        link_names: the URDF links, in file order (one :meth:`body_inertias` entry each).
        engine_messages: what iDynTree printed while loading (its reporter, fds 1/2).
    """

    urdf_path: str
    floating_base: bool
    joint_names: tuple[str, ...]
    model: Any = field(repr=False)
    kd: Any = field(repr=False)
    layout: cv.IDynTreeLayout = field(repr=False)
    armature: np.ndarray = field(repr=False)
    gravity_vector: np.ndarray = field(repr=False)
    base_link: str = ""
    link_names: tuple[str, ...] = ()
    engine_messages: tuple[str, ...] = field(default=(), repr=False)
    #: ``root_H_b``: iDynTree's base link in our root's frame (identity if the same).
    _base_in_root: np.ndarray = field(default_factory=lambda: np.eye(4), repr=False)
    #: (link index, mass, com in link frame) of the links that move with a fixed base.
    _moving: tuple[tuple[int, float, np.ndarray], ...] = field(default=(), repr=False)
    _buf: dict[str, Any] = field(default_factory=dict, repr=False)
    #: iDynTree has no derivatives of the dynamics (see NO_DERIVATIVES).
    derivative_method: ClassVar[str] = NONE

    @property
    def nq(self) -> int:
        return (cv.FREE_FLYER_NQ if self.floating_base else 0) + len(self.joint_names)

    @property
    def nv(self) -> int:
        return self.layout.nv

    # -- state -----------------------------------------------------------------------
    def _set(self, q, v=None, gravity: bool = True) -> None:
        """``setRobotState`` from our (q, v); gravity zero when ``gravity`` is False.

        iDynTree's own types are built here: the numpy overload of ``setRobotState``
        costs ~23 µs of SWIG dispatch per call, these conversions ~5 µs (measured).
        """
        idt = require("idyntree.bindings")
        q = np.asarray(q, dtype=float)
        lay, buf = self.layout, self._buf
        n0 = cv.FREE_FLYER_NQ if self.floating_base else 0
        s = np.zeros(lay.ndofs)
        s[buf["dof"]] = q[n0:]
        if n0:
            H = cv.idyntree_world_base_transform(q[:n0], self._base_in_root)
        else:
            H = buf["H_fixed"]
        if v is None:
            twist, s_dot = buf["zero_twist"], buf["zero_dofs"]
        else:
            nu = cv.idyntree_from_ours_vector(v, lay)
            twist = idt.Twist.FromPython(nu[:_NV0])
            s_dot = idt.VectorDynSize.FromPython(nu[_NV0:])
        g = buf["gravity"] if gravity else buf["no_gravity"]
        self.kd.setRobotState(
            idt.Transform(idt.Matrix4x4(H)), idt.VectorDynSize.FromPython(s), twist, s_dot, g
        )

    def _joint_arm(self, x) -> np.ndarray:
        """``diag(armature) x`` in our layout (zero on the base)."""
        k = self.nv - len(self.armature)
        out = np.zeros(self.nv)
        out[k:] = self.armature * np.asarray(x, dtype=float)[k:]
        return out

    def _bias(self) -> np.ndarray:
        b = self._buf["tau"]
        self.kd.generalizedBiasForces(b)
        return np.concatenate([b.baseWrench().toNumPy(), b.jointTorques().toNumPy()])

    # -- dynamics --------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """M(q): ``getFreeFloatingMassMatrix`` (body-fixed), joint block for a fixed base,
        SRDF armature added on the diagonal by the adapter; nv x nv."""
        self._set(q)
        M = self._buf["M"]
        self.kd.getFreeFloatingMassMatrix(M)
        out = cv.ours_from_idyntree_matrix(M.toNumPy(), self.layout)
        k = self.nv - len(self.armature)
        out[k:, k:] += np.diag(self.armature)
        return out

    def bias_forces(self, q, v) -> np.ndarray:
        """``b = C v + g``: ``generalizedBiasForces`` (gravity from ``setRobotState``), nv."""
        self._set(q, v)
        return cv.ours_force_from_idyntree(self._bias(), self.layout)

    def gravity(self, q) -> np.ndarray:
        """``g(q)``: ``generalizedGravityForces`` (the lecture's sign, τ = D q̈ + C q̇ + g)."""
        self._set(q)
        g = self._buf["tau"]
        self.kd.generalizedGravityForces(g)
        tau = np.concatenate([g.baseWrench().toNumPy(), g.jointTorques().toNumPy()])
        return cv.ours_force_from_idyntree(tau, self.layout)

    def coriolis(self, q, v) -> np.ndarray:
        """``C v`` alone: ``generalizedBiasForces`` with a zero gravity vector in
        ``setRobotState`` (not ``b − g``, which would cancel digits), nv."""
        self._set(q, v, gravity=False)
        return cv.ours_force_from_idyntree(self._bias(), self.layout)

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """``τ = M a + b``: ``inverseDynamics`` with the base acceleration (zero for a fixed
        base), no external wrenches, gravity included; plus ``arm · a`` (adapter), nv."""
        idt = require("idyntree.bindings")
        self._set(q, v)
        nu_dot = cv.idyntree_from_ours_vector(a, self.layout)
        out = self._buf["tau"]
        ext = idt.LinkWrenches(self.model)
        ext.zero()
        self.kd.inverseDynamics(nu_dot[:_NV0], nu_dot[_NV0:], ext, out)
        tau = np.concatenate([out.baseWrench().toNumPy(), out.jointTorques().toNumPy()])
        return cv.ours_force_from_idyntree(tau, self.layout) + self._joint_arm(a)

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """``a = M⁻¹ (τ − b)``.

        Floating base without armature: iDynTree's ``ArticulatedBodyAlgorithm`` (no
        gravity argument: a uniform field is added as the base acceleration ``R_wbᵀ g``,
        exact for a free system; the base force as an external wrench on the base link).
        Fixed base (ABA has no fixed base) or armature (ABA has no rotor inertia): solved
        by Cholesky with this adapter's own M and bias; NaN where M is not positive
        definite (a massless moving body: no acceleration is defined; ABA then gives
        non-finite values too, measured on romeo's fingers).
        """
        if self.floating_base and not np.any(self.armature):
            return self._aba(q, v, tau)
        M = self.mass_matrix(q)
        rhs = np.asarray(tau, dtype=float) - self.bias_forces(q, v)
        try:
            L = np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            return np.full(self.nv, np.nan)
        return np.linalg.solve(L.T, np.linalg.solve(L, rhs))

    def _aba(self, q, v, tau) -> np.ndarray:
        idt = require("idyntree.bindings")
        lay, n0 = self.layout, cv.FREE_FLYER_NQ
        q = np.asarray(q, dtype=float)
        H = cv.idyntree_world_base_transform(q[:n0], self._base_in_root)
        s = np.zeros(lay.ndofs)
        s[self._buf["dof"]] = q[n0:]
        nu = cv.idyntree_from_ours_vector(v, lay)
        f = cv.idyntree_force_from_ours(tau, lay)
        pos, vel, acc = idt.FreeFloatingPos(self.model), idt.FreeFloatingVel(self.model), (
            idt.FreeFloatingAcc(self.model))
        pos.worldBasePos = idt.Transform(idt.Matrix4x4(H))
        pos.jointPos = idt.JointPosDoubleArray.FromPython(s)
        vel.baseVel = idt.Twist.FromPython(nu[:_NV0])
        vel.jointVel = idt.JointDOFsDoubleArray.FromPython(nu[_NV0:])
        ext = idt.LinkWrenches(self.model)
        ext.zero()
        ext[self._buf["base_index"]] = idt.Wrench.FromPython(f[:_NV0])
        torques = idt.JointDOFsDoubleArray.FromPython(f[_NV0:])
        buffers = idt.ArticulatedBodyAlgorithmInternalBuffers(self.model)
        ok = idt.ArticulatedBodyAlgorithm(
            self.model, self._buf["traversal"], pos, vel, ext, torques, buffers, acc
        )
        if not ok:
            raise RuntimeError("iDynTree ArticulatedBodyAlgorithm returned false")
        nu_dot = np.concatenate([acc.baseAcc.toNumPy(), acc.jointAcc.toNumPy()])
        # Gravity: the same motion seen from a frame falling with g (every point gets +g).
        nu_dot[:3] += H[:3, :3].T @ self.gravity_vector
        return cv.ours_from_idyntree_vector(nu_dot, lay)

    # -- kinematics ------------------------------------------------------------------
    def gravity_derivatives(self, q) -> np.ndarray:
        """Raises :class:`QuantityUnavailable`: see :data:`NO_DERIVATIVES`."""
        raise QuantityUnavailable(NO_DERIVATIVES)

    def inverse_dynamics_derivatives(self, q, v, a) -> tuple[np.ndarray, np.ndarray]:
        """Raises :class:`QuantityUnavailable`: see :data:`NO_DERIVATIVES`."""
        raise QuantityUnavailable(NO_DERIVATIVES)

    def forward_dynamics_derivatives(self, q, v, tau) -> tuple[np.ndarray, ...]:
        """Raises :class:`QuantityUnavailable`: see :data:`NO_DERIVATIVES`."""
        raise QuantityUnavailable(NO_DERIVATIVES)

    def _frame_index(self, link_name: str) -> int:
        if not self.model.isFrameNameUsed(link_name):
            raise KeyError(
                f"no link {link_name!r} in {self.urdf_path}; links: {list(self.link_names)}"
            )
        return int(self.model.getFrameIndex(link_name))

    def jacobian(self, q, link_name: str) -> np.ndarray:
        """6 x nv Jacobian of the link frame origin, linear rows first, world-aligned axes
        (``getFrameFreeFloatingJacobian``, body-fixed, rotated by ``R_world_link``)."""
        return self.jacobians(q, [link_name])[0]

    def jacobians(self, q, link_names) -> list[np.ndarray]:
        """:meth:`jacobian` of several links from one ``setRobotState``."""
        frames = [self._frame_index(name) for name in link_names]
        self._set(q)
        J = self._buf["J"]
        out = []
        for f in frames:
            self.kd.getFrameFreeFloatingJacobian(f, J)
            R = self.kd.getWorldTransform(f).getRotation().toNumPy()
            out.append(cv.ours_from_idyntree_jacobian(J.toNumPy(), R, self.layout))
        return out

    def kinetic_energy(self, q, v) -> float:
        """``½ vᵀ M v`` with this adapter's M (iDynTree's, armature added), J."""
        v = np.asarray(v, dtype=float)
        return 0.5 * float(v @ self.mass_matrix(q) @ v)

    def potential_energy(self, q) -> float:
        """``P = −Σ m_i gᵀ c_i`` over the links that move, J.

        Floating base: ``−m gᵀ c`` from ``getCenterOfMassPosition`` and the total mass.
        Fixed base: the links welded to the base are left out (a constant, as Pinocchio
        does), the others summed from ``getWorldTransform`` and their com.
        """
        self._set(q)
        g = self.gravity_vector
        if self.floating_base:
            com = self.kd.getCenterOfMassPosition().toNumPy()
            return -float(self.model.getTotalMass() * (g @ com))
        P = 0.0
        for link, mass, com in self._moving:
            H = self.kd.getWorldTransform(link).asHomogeneousTransform().toNumPy()
            P -= mass * float(g @ (H[:3, :3] @ com + H[:3, 3]))
        return P

    def body_inertias(self) -> list[BodyInertia]:
        """Per URDF link, as iDynTree parsed it (``Link.getInertia``: mass, com, rotational
        inertia about the com, in the link frame). A link iDynTree made an additional
        frame carries nothing: mass 0. ``joint_name`` is the link's parent joint in
        iDynTree's traversal from the base ("" for the base and for frames)."""
        tr = self._buf["traversal"]
        out = []
        for name in self.link_names:
            if not self.model.isLinkNameUsed(name):
                out.append(BodyInertia("", name, 0.0, np.zeros(3), np.zeros((3, 3))))
                continue
            idx = self.model.getLinkIndex(name)
            joint = tr.getParentJointFromLinkIndex(idx)
            jname = "" if joint is None else self.model.getJointName(joint.getIndex())
            Y = self.model.getLink(idx).getInertia()
            out.append(
                BodyInertia(
                    jname,
                    name,
                    float(Y.getMass()),
                    Y.getCenterOfMass().toNumPy(),
                    Y.getRotationalInertiaWrtCenterOfMass().toNumPy(),
                )
            )
        return out

    def versions(self) -> dict[str, str]:
        """Versions of the engine and of numpy."""
        from importlib.metadata import version

        return {"idyntree": version("idyntree"), "numpy": np.__version__}


# ------------------------------------------------------------------ loading --
def _urdf_links(path: str) -> tuple[list[str], str]:
    """(URDF link names in file order, the root link) from the file iDynTree accepted."""
    try:
        root = StdET.parse(path).getroot()
    except (StdET.ParseError, OSError) as exc:
        raise EngineRefused(_ENGINE, path, f"cannot read the URDF's links: {exc}") from exc
    links = [e.get("name", "") for e in root.findall("link")]
    children = {c.get("link") for c in root.findall("joint/child")}
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise EngineRefused(_ENGINE, path, f"expected one root link, found {roots}")
    return links, roots[0]


def _one_dof_joints(model, path: str) -> list[tuple[str, int]]:
    """(name, DOF offset) of iDynTree's movable joints; anything but 1-dof revolute or
    prismatic is refused (our URDF layout has no other)."""
    out = []
    for j in range(model.getNrOfJoints()):
        joint = model.getJoint(j)
        n = joint.getNrOfDOFs()
        if n == 0:
            continue
        if n != 1 or not (joint.isRevoluteJoint() or joint.isPrismaticJoint()):
            raise EngineRefused(
                _ENGINE, path, f"joint {model.getJointName(j)!r} has {n} dofs and is not a "
                "1-dof revolute/continuous/prismatic joint"
            )
        out.append((model.getJointName(j), int(joint.getDOFsOffset())))
    return out


def _layout(model, joint_names, floating: bool, Ad_root: np.ndarray | None, path: str,
            conventions: Any = None):
    joints = _one_dof_joints(model, path)
    names = [n for n, _ in joints]
    if joint_names is None:
        joint_names = names
    if sorted(joint_names) != sorted(names):
        raise cv.ConventionError(
            f"joint_names {list(joint_names)} must be a permutation of iDynTree's {names}"
        )
    idx = (conventions or cv).index_by_name(joint_names, names)
    return cv.IDynTreeLayout(
        floating=floating,
        joint_names=tuple(joint_names),
        dof=tuple(joints[i][1] for i in idx),
        ndofs=int(model.getNrOfDOFs()),
        Ad_root=Ad_root,
    )


def _moving_links(model, traversal) -> tuple[tuple[int, float, np.ndarray], ...]:
    """Links not welded to the base (some joint on their path moves), with mass and com."""
    welded = {traversal.getBaseLink().getIndex(): True}
    out = []
    for k in range(1, traversal.getNrOfVisitedLinks()):
        link = traversal.getLink(k).getIndex()
        parent = traversal.getParentLink(k).getIndex()
        welded[link] = welded[parent] and traversal.getParentJoint(k).getNrOfDOFs() == 0
        if not welded[link]:
            Y = model.getLink(link).getInertia()
            out.append((link, float(Y.getMass()), Y.getCenterOfMass().toNumPy()))
    return tuple(out)


def load_idyntree(
    urdf_path: str | Path,
    *,
    floating_base: bool,
    srdf_path: str | Path | None = None,
    joint_names: Sequence[str] | None = None,
    gravity: Sequence[float] | None = None,
    conventions: Any = None,
) -> IDynTreeRobot:
    """Read a URDF with iDynTree's ``ModelLoader`` into a ``KinDynComputations``.

    Args:
        urdf_path: URDF file; meshes are not needed.
        floating_base: our root link is free (else held at the world origin).
        srdf_path: SRDF whose ``<rotor_params>`` give the armature (added by the adapter).
        joint_names: our order of the 1-dof joints (default iDynTree's DOF order);
            matched by name. Mimic joints are independent dofs (iDynTree ignores mimic).
        gravity: world gravity (m/s²), default ``mtr_dyn.model.robot.DEFAULT_GRAVITY``.
        conventions: the maps of the layout (an object with ``index_by_name``); None:
            :mod:`mtr_dyn.engines.conventions.common`'s (fault injection hands in others).

    Raises:
        EngineRefused: iDynTree did not load the file; the message is what it printed.
    """
    from mtr_dyn.model.robot import DEFAULT_GRAVITY

    idt = require("idyntree.bindings")
    path = str(urdf_path)
    with captured_engine_messages() as said:
        loader = idt.ModelLoader()
        ok = loader.loadModelFromFile(path)
        model = loader.model().copy() if ok else None
        kd = idt.KinDynComputations()
        ok = ok and kd.loadRobotModel(model)
    messages = tuple(said.output)
    if not ok:
        raise EngineRefused(
            _ENGINE, path, " ".join(messages) or "ModelLoader.loadModelFromFile returned false"
        )
    links, root = _urdf_links(path)
    H = np.eye(4)
    base = root
    if not model.isLinkNameUsed(root):
        if not model.isFrameNameUsed(root):
            raise EngineRefused(_ENGINE, path, f"root link {root!r} is not in iDynTree's model")
        frame = model.getFrameIndex(root)
        base = model.getLinkName(model.getFrameLink(frame))
        H = model.getFrameTransform(frame).asHomogeneousTransform().toNumPy()
    kd.setFloatingBase(base)
    kd.setFrameVelocityRepresentation(idt.BODY_FIXED_REPRESENTATION)
    Ad = None if base == root else cv.twist_adjoint(H[:3, :3], H[:3, 3])
    layout = _layout(model, joint_names, floating_base, Ad, path, conventions)
    armature = np.zeros(len(layout.joint_names))
    if srdf_path is not None:
        armature = cv.armature_from_srdf(srdf_path, layout.joint_names)
    armature.setflags(write=False)
    traversal = idt.Traversal()
    model.computeFullTreeTraversal(traversal, model.getLinkIndex(base))
    n = _NV0 + layout.ndofs
    buf = {
        "M": idt.MatrixDynSize(n, n),
        "J": idt.MatrixDynSize(_NV0, n),
        "tau": idt.FreeFloatingGeneralizedTorques(model),
        "traversal": traversal,
        "base_index": model.getLinkIndex(base),
        "dof": np.array(layout.dof, dtype=int),
        "H_fixed": cv.idyntree_world_base_transform(None, cv.inverse_transform(H)),
        "zero_twist": idt.Twist.FromPython(np.zeros(_NV0)),
        "zero_dofs": idt.VectorDynSize.FromPython(np.zeros(layout.ndofs)),
        "no_gravity": idt.Vector3.FromPython(np.zeros(3)),
    }
    g = np.array(DEFAULT_GRAVITY if gravity is None else gravity, dtype=float)
    g.setflags(write=False)
    buf["gravity"] = idt.Vector3.FromPython(g)
    return IDynTreeRobot(
        urdf_path=path,
        floating_base=floating_base,
        joint_names=layout.joint_names,
        model=model,
        kd=kd,
        layout=layout,
        armature=armature,
        gravity_vector=g,
        base_link=base,
        link_names=tuple(links),
        engine_messages=messages,
        _base_in_root=cv.inverse_transform(H),
        _moving=_moving_links(model, traversal),
        _buf=buf,
    )
