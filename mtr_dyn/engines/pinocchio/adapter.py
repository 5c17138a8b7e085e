"""Pinocchio adapter: the URDF built with ``buildModelFromUrdf``, spoken in mtr_dyn layout."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from mtr_dyn.engines import conventions as cv
from mtr_dyn.engines._lazy import require
from mtr_dyn.engines.base import EngineRefused, QuantityUnavailable
from mtr_dyn.engines.derivative_methods import ANALYTICAL

#: Pinocchio joint short names that are one-dof joints of the mtr_dyn layout.
_ONE_DOF_PREFIXES = ("JointModelR", "JointModelP")


@dataclass(frozen=True)
class BodyInertia:
    """Inertia carried by one engine body.

    Attributes:
        joint_name: the joint moving this body ("universe"/"world" for the fixed root).
        link_name: the URDF link (Pinocchio: the joint's child link; fixed links merged in).
        mass: kg.
        com_body: centre of mass in the body (joint/link) frame, m.
        inertia_com_body: 3 x 3 inertia about the com, axes of the body frame, kg m².
    """

    joint_name: str
    link_name: str
    mass: float
    com_body: np.ndarray
    inertia_com_body: np.ndarray


@dataclass(frozen=True)
class PinocchioRobot:
    """A Pinocchio model + data behind the mtr_dyn layout (``data`` is scratch space)."""

    urdf_path: str
    floating_base: bool
    joint_names: tuple[str, ...]
    model: Any
    data: Any = field(repr=False)
    layout: cv.PinocchioLayout = field(repr=False)
    armature: np.ndarray = field(repr=False)
    #: What Pinocchio said while loading (MJCF loader; counted lines).
    engine_messages: tuple[str, ...] = field(default=(), repr=False)
    #: The maps of the layout (``index_by_name``, ``cos_sin_from_angle``); None: those of
    #: :mod:`mtr_dyn.engines.conventions.common` (fault injection hands in mistaken ones).
    conventions: Any = field(default=None, repr=False, compare=False)
    #: Pinocchio differentiates its recursive algorithms in closed form.
    derivative_method: ClassVar[str] = ANALYTICAL

    # -- coordinate helpers ----------------------------------------------------------
    @property
    def nq(self) -> int:
        return (cv.FREE_FLYER_NQ if self.floating_base else 0) + sum(self.layout.joint_nq)

    @property
    def nv(self) -> int:
        return (cv.FREE_FLYER_NV if self.floating_base else 0) + sum(self.layout.joint_nv)

    def _root(self):
        if not self.floating_base:
            return None, None
        placement = self.model.jointPlacements[1]
        return np.array(placement.rotation), np.array(placement.translation)

    def _q(self, q):
        R_root, p_root = self._root()
        cos_sin = (self.conventions or cv).cos_sin_from_angle
        return cv.pin_q_from_ours(q, self.layout, R_root, p_root, cos_sin=cos_sin)

    def _v(self, x):
        return cv.pin_from_ours_vector(x, self.layout)

    def _vec(self, x_pin):
        return cv.ours_from_pin_vector(np.array(x_pin), self.layout)

    def _mat(self, A_pin):
        return cv.ours_from_pin_matrix(np.array(A_pin), self.layout)

    # -- dynamics --------------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia M(q) (CRBA, armature on the diagonal), nv x nv."""
        pin = require("pinocchio")
        return self._mat(pin.crba(self.model, self.data, self._q(q)))

    def bias_forces(self, q, v) -> np.ndarray:
        """``b(q, v) = C(q, v) v + g(q)`` (``nonLinearEffects``), nv."""
        pin = require("pinocchio")
        return self._vec(pin.nonLinearEffects(self.model, self.data, self._q(q), self._v(v)))

    def gravity(self, q) -> np.ndarray:
        """Generalised gravity ``g(q)`` (``computeGeneralizedGravity``), nv."""
        pin = require("pinocchio")
        return self._vec(pin.computeGeneralizedGravity(self.model, self.data, self._q(q)))

    def coriolis(self, q, v) -> np.ndarray:
        """``C(q, v) v`` alone: ``nonLinearEffects`` with the model's gravity set to zero.

        Subtracting ``computeGeneralizedGravity`` instead would cancel digits wherever
        gravity dominates (relative error ~ eps ‖g‖ / ‖C v‖). Gravity is restored.
        """
        pin = require("pinocchio")
        saved = self.model.gravity.copy()
        self.model.gravity = pin.Motion.Zero()
        try:
            return self.bias_forces(q, v)
        finally:
            self.model.gravity = saved

    def coriolis_matrix(self, q, v) -> np.ndarray:
        """Pinocchio's ``computeCoriolisMatrix`` (satisfies Ṁ = C + Cᵀ; not unique), nv x nv."""
        pin = require("pinocchio")
        return self._mat(
            pin.computeCoriolisMatrix(self.model, self.data, self._q(q), self._v(v))
        )

    def inverse_dynamics(self, q, v, a) -> np.ndarray:
        """``τ = M a + b`` by RNEA (armature included), nv."""
        pin = require("pinocchio")
        return self._vec(pin.rnea(self.model, self.data, self._q(q), self._v(v), self._v(a)))

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """``a = M⁻¹ (τ − b)`` by ABA (armature included), nv."""
        pin = require("pinocchio")
        return self._vec(pin.aba(self.model, self.data, self._q(q), self._v(v), self._v(tau)))

    # -- derivatives of the dynamics -------------------------------------------------
    # Measured with pin 4.1.0 (tests/engines/test_engine_derivatives.py): each output is
    # [row i, column k] = ∂f_i/∂x_k, column k along pin.integrate(q, ε e_k) for q, i.e. our
    # tangent space (the free flyer's local (v_lin, ω) is our base v, to first order our
    # integrate), so only the dof permutation ``_mat`` is needed. The Python bindings give
    # full symmetric matrices (∂τ/∂a = crba, ABA's Minv = inv(crba)), armature included.
    # Composite joints (an MJCF body with several joints) are refused: there the three
    # functions disagree with centred differences of rnea/aba/gravity along
    # pin.integrate by O(1) in the composite's columns (pin 4.1.0, measured).
    def _check_derivatives(self) -> None:
        composite = [self.model.names[j] for j in range(1, self.model.njoints)
                     if self.model.joints[j].shortname().startswith("JointModelComposite")]
        if composite:
            raise QuantityUnavailable(
                f"Pinocchio {require('pinocchio').__version__}'s derivatives of the dynamics "
                f"are wrong for composite joints ({', '.join(composite)}: an MJCF body with "
                "several joints): its columns differ from centred differences of its own "
                "rnea by O(1)"
            )

    def gravity_derivatives(self, q) -> np.ndarray:
        """``∂g/∂q`` (``computeGeneralizedGravityDerivatives``), tangent space, nv x nv."""
        pin = require("pinocchio")
        self._check_derivatives()
        return self._mat(
            pin.computeGeneralizedGravityDerivatives(self.model, self.data, self._q(q))
        )

    def inverse_dynamics_derivatives(self, q, v, a) -> tuple[np.ndarray, np.ndarray]:
        """``(∂τ/∂q, ∂τ/∂v)`` of ``τ = M a + b`` (``computeRNEADerivatives``), nv x nv each."""
        pin = require("pinocchio")
        self._check_derivatives()
        dq, dv, _ = pin.computeRNEADerivatives(
            self.model, self.data, self._q(q), self._v(v), self._v(a)
        )
        return self._mat(dq), self._mat(dv)

    def forward_dynamics_derivatives(self, q, v, tau) -> tuple[np.ndarray, ...]:
        """``(∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ = M⁻¹)`` of ABA (``computeABADerivatives``).

        Minv is symmetrised from its upper triangle, which is all the C++ fills (the
        Python bindings measured full already: then this changes nothing)."""
        pin = require("pinocchio")
        self._check_derivatives()
        dq, dv, Minv = pin.computeABADerivatives(
            self.model, self.data, self._q(q), self._v(v), self._v(tau)
        )
        Minv = np.array(Minv)
        Minv = np.triu(Minv) + np.triu(Minv, 1).T
        return self._mat(dq), self._mat(dv), self._mat(Minv)

    def jacobian(self, q, link_name: str) -> np.ndarray:
        """6 x nv Jacobian of the link frame origin, linear rows first, world-aligned axes."""
        return self.jacobians(q, [link_name])[0]

    def _frame_id(self, link_name: str) -> int:
        pin = require("pinocchio")
        if not self.model.existFrame(link_name, pin.FrameType.BODY):
            names = [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]
            raise KeyError(f"no link {link_name!r} in {self.urdf_path}; links: {names}")
        return int(self.model.getFrameId(link_name, pin.FrameType.BODY))

    def jacobians(self, q, link_names) -> list[np.ndarray]:
        """:meth:`jacobian` of several links from one ``computeJointJacobians`` pass."""
        pin = require("pinocchio")
        fids = [self._frame_id(name) for name in link_names]
        pin.computeJointJacobians(self.model, self.data, self._q(q))
        pin.updateFramePlacements(self.model, self.data)
        return [
            cv.ours_from_pin_jacobian(
                np.array(pin.getFrameJacobian(self.model, self.data, f, pin.LOCAL_WORLD_ALIGNED)),
                self.layout,
            )
            for f in fids
        ]

    def kinetic_energy(self, q, v) -> float:
        """``½ vᵀ M v`` (``computeKineticEnergy``), J.

        Measured with pin 4.1.0: ``computeKineticEnergy`` includes the armature, i.e. it
        equals ``½ vᵀ crba(q) v`` (tests/engines/test_conventions.py checks it).
        """
        pin = require("pinocchio")
        return float(pin.computeKineticEnergy(self.model, self.data, self._q(q), self._v(v)))

    def kinetic_energy_armature_gap(self, v) -> float:
        """What ``computeKineticEnergy`` leaves out (pin 4.1.0): ``½ Σ a_i v_i²`` over the
        ``JointModelRevoluteUnaligned`` joints (not inside a composite), whose armature
        ``crba``, ``rnea`` and ``aba`` do include. J.

        Measured in tests/engines/mujoco/test_mjcf.py: ``½ vᵀ crba v − computeKineticEnergy``
        equals this to 1e-10 (MJCF: hinges with non-axis axes, e.g. gymnasium ant, hopper).
        """
        v_pin = self._v(v)
        return 0.5 * float(np.sum(unaligned_revolute_armature(self.model) * v_pin**2))

    def potential_energy(self, q) -> float:
        """``P = −Σ m_i gᵀ c_i`` (``computePotentialEnergy``), J."""
        pin = require("pinocchio")
        return float(pin.computePotentialEnergy(self.model, self.data, self._q(q)))

    def body_inertias(self) -> list[BodyInertia]:
        """Per Pinocchio joint: inertia of the links it carries (fixed links merged), in the
        joint frame. The universe entry holds the links welded to the world."""
        out = []
        for jid, name in enumerate(self.model.names):
            Y = self.model.inertias[jid]
            link = _child_link(self.model, jid)
            out.append(
                BodyInertia(name, link, float(Y.mass), np.array(Y.lever), np.array(Y.inertia))
            )
        return out

    def versions(self) -> dict[str, str]:
        """Versions of the engine and of numpy."""
        return {"pinocchio": require("pinocchio").__version__, "numpy": np.__version__}


def unaligned_revolute_armature(model) -> np.ndarray:
    """Per Pinocchio v entry: the armature of a ``JointModelRevoluteUnaligned`` joint, 0
    elsewhere. Only joints of that type on their own: inside a ``JointModelComposite``
    the same axis keeps its armature in ``computeKineticEnergy`` (measured, humanoid)."""
    out = np.zeros(model.nv)
    arm = np.array(model.armature)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.shortname() == "JointModelRevoluteUnaligned":
            out[j.idx_v] = arm[j.idx_v]
    return out


def _child_link(model, jid: int) -> str:
    """Name of the first BODY frame attached to joint ``jid`` (its URDF child link)."""
    pin = require("pinocchio")
    for f in model.frames:
        if f.parentJoint == jid and f.type == pin.FrameType.BODY:
            return f.name
    return ""


def pinocchio_layout(
    model, joint_names: Sequence[str] | None, floating: bool, conventions: Any = None
) -> cv.PinocchioLayout:
    first = 2 if floating else 1
    one_dof = []
    for jid in range(first, model.njoints):
        j = model.joints[jid]
        if j.nv != 1 or not j.shortname().startswith(_ONE_DOF_PREFIXES):
            raise EngineRefused(
                "pinocchio", "", f"joint {model.names[jid]!r} of type {j.shortname()} "
                "is not a 1-dof revolute/continuous/prismatic joint"
            )
        one_dof.append(jid)
    names = [model.names[j] for j in one_dof]
    if joint_names is None:
        joint_names = names
    if sorted(joint_names) != sorted(names):
        raise cv.ConventionError(
            f"joint_names {list(joint_names)} must be a permutation of Pinocchio's {names}"
        )
    idx = (conventions or cv).index_by_name(joint_names, names)
    joints = [model.joints[one_dof[i]] for i in idx]
    return cv.PinocchioLayout(
        floating=floating,
        joint_names=tuple(joint_names),
        idx_q=tuple(j.idx_q for j in joints),
        idx_v=tuple(j.idx_v for j in joints),
        continuous=tuple(j.nq == 2 for j in joints),
        nq=model.nq,
        nv=model.nv,
    )


def load_pinocchio(
    urdf_path: str | Path,
    *,
    floating_base: bool,
    srdf_path: str | Path | None = None,
    joint_names: Sequence[str] | None = None,
    conventions: Any = None,
) -> PinocchioRobot:
    """Build a Pinocchio model straight from a URDF (no loader in between).

    Args:
        urdf_path: URDF file; meshes are not needed.
        floating_base: add a ``JointModelFreeFlyer`` root.
        srdf_path: SRDF whose ``<rotor_params>`` give armature ``I_rotor n²``.
        joint_names: our order of the 1-dof joints; default Pinocchio's own order.
            Mimic joints are loaded as independent dofs.
        conventions: the maps of the layout (``index_by_name``, ``cos_sin_from_angle``);
            None: :mod:`mtr_dyn.engines.conventions.common`'s.

    Returns:
        A :class:`PinocchioRobot`.
    """
    pin = require("pinocchio")
    path = str(urdf_path)
    try:
        if floating_base:
            model = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer(), mimic=False)
        else:
            model = pin.buildModelFromUrdf(path, mimic=False)
    except (RuntimeError, ValueError) as exc:
        raise EngineRefused("pinocchio", path, str(exc)) from exc
    try:
        layout = pinocchio_layout(model, joint_names, floating_base, conventions)
    except EngineRefused as exc:
        raise EngineRefused("pinocchio", path, exc.engine_message) from exc
    armature = np.zeros(len(layout.joint_names))
    if srdf_path is not None:
        armature = cv.armature_from_srdf(srdf_path, layout.joint_names)
        arm_pin = np.zeros(model.nv)
        arm_pin[list(layout.idx_v)] = armature
        model.armature = arm_pin
    armature.setflags(write=False)
    return PinocchioRobot(
        urdf_path=path,
        floating_base=floating_base,
        joint_names=layout.joint_names,
        model=model,
        data=model.createData(),
        layout=layout,
        armature=armature,
        conventions=conventions,
    )
