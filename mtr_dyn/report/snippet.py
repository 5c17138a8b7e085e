"""The report's reproduction snippet: the worst sample with the engines' own calls.

The snippet imports only numpy, Pinocchio, MuJoCo, the standard library and, for a
robot of example-robot-data, that package to find the file. It prepares MuJoCo's text
as mtr_dyn does (``mtr_dyn.engines.mujoco.adapter.mujoco_urdf_text``): no
``<visual>``/``<collision>``/``<mujoco>`` elements, then the compiler settings that keep
every URDF link a body with its URDF inertia. Both mass matrices are printed in
mtr_dyn's dof order.
"""

from __future__ import annotations

from typing import Any

from mtr_dyn.engines.base import ENGINES
from mtr_dyn.report.public import ERD_PREFIX

#: Same text as mtr_dyn.engines.mujoco.adapter.COMPILER_XML (a test checks they agree).
COMPILER_XML = (
    '<mujoco><compiler fusestatic="false" discardvisual="true" '
    'balanceinertia="false" inertiafromgeom="false"/></mujoco>'
)


def _urdf_lines(path: str | None) -> list[str]:
    if path and path.startswith(ERD_PREFIX + "robots/"):
        sub = path[len(ERD_PREFIX + "robots/") :]
        return [
            "import example_robot_data  # only to find the file",
            f"sub = {sub!r}",
            "urdf = os.path.join(example_robot_data.getModelPath(sub), sub)",
        ]
    return [f"urdf = {path!r}  # relative paths: from the folder the report was made in"]


#: Pinocchio's call for each derivative quantity (blocks in our dof order).
PIN_DERIVATIVES = {
    "gravity_derivatives": [
        "dg_dq = pin.computeGeneralizedGravityDerivatives(model, data, q_pin)",
        "print('dg/dq (Pinocchio):', dg_dq[np.ix_(idx_pin, idx_pin)].tolist())",
    ],
    "inverse_dynamics_derivatives": [
        "dtau_dq, dtau_dv, _ = pin.computeRNEADerivatives(model, data, q_pin, v_pin, a_pin)",
        "print('[dtau/dq | dtau/dv] (Pinocchio):', np.hstack([dtau_dq[np.ix_(idx_pin, idx_pin)],"
        " dtau_dv[np.ix_(idx_pin, idx_pin)]]).tolist())",
    ],
    "forward_dynamics_derivatives": [
        "# at the check's shared tau = D a + b (so qdd = a): Pinocchio's own tau",
        "ddq_dq, ddq_dv, Minv = pin.computeABADerivatives(model, data, q_pin, v_pin, tau)",
        "print('[dqdd/dq | dqdd/dv | dqdd/dtau] (Pinocchio):', np.hstack([x[np.ix_(idx_pin, "
        "idx_pin)] for x in (ddq_dq, ddq_dv, Minv)]).tolist())",
    ],
}


def snippet(r: dict[str, Any], quantity: str, w: dict[str, Any]) -> str:
    """Python that reproduces the worst sample ``w`` of robot ``r`` (a results dict)."""
    fb = bool(r.get("floating_base", False))
    arm = dict((r.get("conventions") or {}).get("armature") or {})
    n0, m0 = (7, 6) if fb else (0, 0)
    lines = [
        "import os",
        "import xml.etree.ElementTree as ET",
        "",
        "import mujoco",
        "import numpy as np",
        "import pinocchio as pin",
        "",
        *_urdf_lines(r.get("urdf_path")),
        "# mtr_dyn's joint order (q, v, a below are in this order, after the base)",
        f"joint_names = {list(r.get('joint_names') or [])!r}",
        f"armature = {arm!r}  # SRDF rotor inertia * gear ratio², by joint name",
        f"q = np.array({w['q']!r})",
        f"v = np.array({w['v']!r})",
        f"a = np.array({w['a']!r})",
        "",
        "model = pin.buildModelFromUrdf(urdf"
        + (", pin.JointModelFreeFlyer()" if fb else "")
        + ", mimic=False)",
        "arm_pin = np.array(model.armature)",
        "for name, x in armature.items():",
        "    arm_pin[model.joints[model.getJointId(name)].idx_v] = x",
        "model.armature = arm_pin",
        "data = model.createData()",
        "# Pinocchio orders joints by its tree and stores a continuous joint as",
        "# (cos θ, sin θ): map ours by name.",
    ]
    if fb:
        lines.append("# Free flyer: ours = Pinocchio's (x, y, z, qx, qy, qz, qw), v = [Rᵀṗ, ω].")
    lines.append("q_pin, v_pin, a_pin = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)")
    if fb:
        lines.append("q_pin[:7], v_pin[:6], a_pin[:6] = q[:7], v[:6], a[:6]")
    lines += [
        f"idx_pin = list(range({m0}))",
        "for k, name in enumerate(joint_names):",
        "    j = model.joints[model.getJointId(name)]",
        "    if j.nq == 2:",
        f"        q_pin[j.idx_q:j.idx_q + 2] = np.cos(q[{n0} + k]), np.sin(q[{n0} + k])",
        "    else:",
        f"        q_pin[j.idx_q] = q[{n0} + k]",
        f"    v_pin[j.idx_v], a_pin[j.idx_v] = v[{m0} + k], a[{m0} + k]",
        "    idx_pin.append(j.idx_v)",
        "M = pin.crba(model, data, q_pin)[np.ix_(idx_pin, idx_pin)]  # our dof order",
        "b = pin.nonLinearEffects(model, data, q_pin, v_pin)  # C(q, v) v + g(q)",
        "g = pin.computeGeneralizedGravity(model, data, q_pin)",
        "tau = pin.rnea(model, data, q_pin, v_pin, a_pin)",
        "",
        "# MuJoCo: the same URDF without <visual>/<collision>/<mujoco>, and compiler",
        "# settings that keep every link a body with exactly its URDF inertia.",
        "root = ET.parse(urdf).getroot()",
        "for parent in list(root.iter()):",
        "    for child in list(parent):",
        "        if child.tag in ('visual', 'collision', 'mujoco'):",
        "            parent.remove(child)",
        f"root.insert(0, ET.fromstring({COMPILER_XML!r}))",
        "spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding='unicode'))",
        "spec.compiler.alignfree = False  # keep the free joint at the URDF root frame",
    ]
    if fb:
        lines.append("spec.worldbody.first_body().add_freejoint(name='root')")
    if any(f.get("kind") == "mujoco_raw_inertias" for f in r.get("findings") or []):
        lines.append("# MuJoCo refused the raw inertias: mtr_dyn compiled with bounds and wrote")
        lines.append("# the URDF inertias back (see the findings); spec.compile() may refuse here.")
    lines += [
        "for name, x in armature.items():",
        "    spec.joint(name).armature = x",
        "m = spec.compile()",
        "d = mujoco.MjData(m)",
        f"idx_mj = list(range({m0}))",
        "for k, name in enumerate(joint_names):",
        f"    d.qpos[m.jnt_qposadr[m.joint(name).id]] = q[{n0} + k]",
        "    idx_mj.append(m.jnt_dofadr[m.joint(name).id])",
    ]
    if fb:
        lines += [
            "d.qpos[:3], d.qpos[3:7] = q[:3], [q[6], q[3], q[4], q[5]]  # quaternion (w, x, y, z)",
            "# qvel = [ṗ_world, ω_base]: M_ours = S M_mj Sᵀ with S = blkdiag(Rᵀ, I, P);",
            "# M_mj below is MuJoCo's own, without that map.",
        ]
    lines += [
        "mujoco.mj_forward(m, d)",
        "M_mj = np.zeros((m.nv, m.nv))",
        "mujoco.mj_fullM(m, d, M_mj)",
        "M_mj = M_mj[np.ix_(idx_mj, idx_mj)]  # our dof order",
        "print('M (Pinocchio):', M.tolist())",
        "print('M (MuJoCo):', M_mj.tolist())",
        *PIN_DERIVATIVES.get(quantity, []),
        f"# worst: {quantity}, {w.get('pair')}, relative error {w.get('max_rel', 0):.3e}, "
        f"sample {w.get('sample')}",
    ]
    if quantity in PIN_DERIVATIVES:
        lines.append("# MuJoCo's derivatives (mjd_inverseFD, mjd_transitionFD: finite "
                     "differences) are not reproduced here")
    not_here = [rec.name for rec in ENGINES if not rec.in_snippet]
    others = [n for n in str(w.get("pair") or "").split("~") if n in not_here]
    if others:
        lines.append(f"# {' and '.join(others)}: not reproduced here (this snippet calls "
                     "Pinocchio and MuJoCo only)")
    return "\n".join(lines)


__all__ = ["COMPILER_XML", "snippet"]
