"""A two-link arm in URDF, worked by hand: both joints turn about y, each link reaches
along x, gravity −9.81 z. With q = 0 the arm lies along x; turning about y by q takes x
to (cos q, 0, −sin q), so the heights are ``−lc1 sin q1`` and ``−l1 sin q1 − lc2 sin
(q1 + q2)`` and the textbook planar-arm forms hold with ``I_i`` the links' Iyy."""

from __future__ import annotations

import numpy as np

L1, LC1, LC2 = 0.7, 0.3, 0.25
M1, M2 = 2.0, 1.5
I1, I2 = 0.04, 0.03  # Iyy about each link's com
G = 9.81
JOINTS = ("shoulder", "elbow")

URDF = f"""<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"><inertial><origin xyz="0 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="upper"><inertial><origin xyz="{LC1} 0 0"/><mass value="{M1}"/>
    <inertia ixx="0.002" iyy="{I1}" izz="0.041" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="fore"><inertial><origin xyz="{LC2} 0 0"/><mass value="{M2}"/>
    <inertia ixx="0.001" iyy="{I2}" izz="0.0305" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
</robot>
"""


def write(tmp_path) -> str:  # noqa: ANN001
    path = tmp_path / "two_link.urdf"
    path.write_text(URDF)
    return str(path)


def mass_matrix(q) -> np.ndarray:  # noqa: ANN001
    c2 = np.cos(q[1])
    m22 = M2 * LC2**2 + I2
    m12 = m22 + M2 * L1 * LC2 * c2
    m11 = M1 * LC1**2 + I1 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * c2) + I2
    return np.array([[m11, m12], [m12, m22]])


def potential_energy(q) -> float:  # noqa: ANN001
    return -G * (M1 * LC1 * np.sin(q[0]) + M2 * (L1 * np.sin(q[0]) + LC2 * np.sin(q[0] + q[1])))


def gravity(q) -> np.ndarray:  # noqa: ANN001
    """∂V/∂q."""
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    return -G * np.array([(M1 * LC1 + M2 * L1) * c1 + M2 * LC2 * c12, M2 * LC2 * c12])


def coriolis(q, v) -> np.ndarray:  # noqa: ANN001
    """C(q, v) v of the planar arm: h = −m2 l1 lc2 sin q2."""
    h = -M2 * L1 * LC2 * np.sin(q[1])
    return np.array([h * (2 * v[0] * v[1] + v[1] ** 2), -h * v[0] ** 2])


def central(f, x0, step, nv: int, h: float = 1e-6) -> np.ndarray:  # noqa: ANN001
    """Columns ``(f(step(x0, +h e_k)) − f(step(x0, −h e_k))) / 2h``, k < nv: a derivative
    along a tangent increment (``step`` = our integrate, or ``x0 + d`` for v and τ)."""
    cols = []
    for k in range(nv):
        e = np.zeros(nv)
        e[k] = h
        cols.append((f(step(x0, e)) - f(step(x0, -e))) / (2 * h))
    return np.column_stack(cols)


def floating_case(loader, tmp_path, floating: bool):  # noqa: ANN001, ANN201
    """(ours, the adapter ``loader`` gives, q, v, a, τ) of the arm, fixed or floating."""
    from mtr_dyn.io.urdf import robot_from_urdf_text
    from mtr_dyn.validation.sampling import sample_states

    ours = robot_from_urdf_text(URDF, floating)
    e = loader(write(tmp_path), floating_base=floating, joint_names=ours.joint_names)
    q, v, a = sample_states(ours, 1, 3)
    tau = np.random.default_rng(3).normal(size=v.shape[1])
    return ours, e, q[0], v[0], a[0], tau


def rel(x, ref) -> float:  # noqa: ANN001
    return float(np.linalg.norm(np.asarray(x) - ref) / max(np.linalg.norm(ref), 1e-12))


def _steps(ours):  # noqa: ANN001, ANN202
    """Steps along q (our integrate, the tangent space) and along a vector space."""
    from mtr_dyn.model.configuration import integrate

    return (lambda q0, d: integrate(ours, q0, d)), (lambda x0, d: x0 + d)


def derivative_errors(derivatives, case) -> dict[str, float]:  # noqa: ANN001
    """An engine module's derivatives (``derivatives``: e.g. ``engines.drake.derivatives``)
    against central differences of its adapter's own quantities along our integrate:
    the relative errors of ∂g/∂q, ∂τ/∂(q, q̇) and ∂q̈/∂(q, q̇) by name. ∂q̈/∂τ is held to
    M⁻¹ here (``q̈ = M⁻¹ (τ − b)``: exact, so its own tight tolerance)."""
    ours, e, q, v, a, tau = case
    along_q, along_x = _steps(ours)

    def fd(f, x0, step):  # noqa: ANN001, ANN202
        return central(f, x0, step, e.nv)

    err = {"dg/dq": rel(derivatives.gravity_derivatives(e, q), fd(e.gravity, q, along_q))}
    dq, dv = derivatives.inverse_dynamics_derivatives(e, q, v, a)
    err["dtau/dq"] = rel(dq, fd(lambda qq: e.inverse_dynamics(qq, v, a), q, along_q))
    err["dtau/dv"] = rel(dv, fd(lambda vv: e.inverse_dynamics(q, vv, a), v, along_x))
    out = derivatives.forward_dynamics_derivatives(e, q, v, tau)
    err["dqdd/dq"] = rel(out[0], fd(lambda qq: e.forward_dynamics(qq, v, tau), q, along_q))
    err["dqdd/dv"] = rel(out[1], fd(lambda vv: e.forward_dynamics(q, vv, tau), v, along_x))
    np.testing.assert_allclose(out[2], np.linalg.inv(e.mass_matrix(q)), rtol=1e-6, atol=1e-9)
    return err
