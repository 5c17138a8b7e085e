"""Stand-alone reproducers of engine defects: one template per measured quantity.

Each template becomes a ``reproduce.py`` that imports only numpy, the Python standard
library and the engines involved (never ``mtr_dyn``), loads the model file beside it,
prints the engine's value, the other value (MuJoCo's compiled model, or the file's) and
the expected one with where it comes from, and exits 1 while they differ (the defect is
present) and 0 once they agree; where it cannot measure (the model does not load) it
says why on stderr and exits 2. Every name from the model file enters the script
through ``repr``, so it is a Python literal whatever it holds.

Templates (:data:`TEMPLATES`):

* ``body_mass``: a URDF link's mass in Drake against its ``<inertial><mass value>``;
* ``link_inertia``: a URDF link's rotational inertia (its trace) in iDynTree against its
  ``<inertial><inertia>`` (a link iDynTree made a frame has none);
* ``total_mass``: the mass of the moving bodies, the engine's against MuJoCo's
  compiled ``body_mass`` (which applies ``settotalmass`` and the default classes);
* ``joint_position``: a joint's anchor at q = 0, in its tree's root body frame, Drake's
  against MuJoCo's compiled ``xanchor``;
* ``armature``: a joint's armature in Drake's model (the reflected rotor inertia of its
  actuator, 0 without one) against MuJoCo's compiled ``dof_armature``;
* ``axis_line``: a joint's axis line at q = 0 in the world (its point closest to the
  origin, and its direction), Pinocchio's against MuJoCo's compiled ``xanchor`` and
  ``xaxis``;
* ``gravity``: the engine's gravity against MuJoCo's effective gravity;
* ``joint_count``: the engine's number of velocity coordinates against MuJoCo's ``nv``;
* ``loader_mass``: the mass on a link's joint in ``example_robot_data.load(name)``'s
  model against the URDF's masses of that link and the links fixed to it.
"""

from __future__ import annotations

import string
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from mtr_dyn.engines.base import DRAKE, IDYNTREE, MUJOCO, PINOCCHIO
from mtr_dyn.validation.defects.catalogue import LOADER, LOADER_DISTRIBUTION

#: Relative difference above which a reproducer says the values differ: the defects
#: found are 1e-3 and more relative, while two float64 readings of one file agree to
#: ~1e-15 (the conventions measured); 1e-9 sits far from both.
RELATIVE_TOL = 1e-9
#: Absolute floor of that comparison, in the quantity's unit (kg, m, m/s², count): a
#: value expected to be 0 (a massless link) is judged against this.
ABSOLUTE_TOL = 1e-12

_COMMON = '''\
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
MODEL = HERE / $model
TARGET = $target
RTOL, ATOL = $rtol, $atol  # float64 readings of one file agree to ~1e-15


def differs(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return bool(np.max(np.abs(a - b)) > max(ATOL, RTOL * max(np.max(np.abs(a)), np.max(np.abs(b)))))


def report(quantity, other_name, other, engine_name, got, expected, why):
    print(f"{quantity}:")
    print(f"  {other_name}: {np.array2string(np.asarray(other, float), precision=9)}")
    print(f"  {engine_name}: {np.array2string(np.asarray(got, float), precision=9)}")
    print(f"  expected: {np.array2string(np.asarray(expected, float), precision=9)} ({why})")
    bad = differs(got, expected)
    print("DEFECT PRESENT: the values differ" if bad else "fixed: the values agree")
    return 1 if bad else 0
'''

_MUJOCO_MOVING_MASS = '''
def mujoco_moving():
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(MODEL))
    moving = [b for b in range(1, m.nbody) if int(m.body_weldid[b]) != 0]
    names = [m.body(b).name or f"body{b}" for b in moving]
    return m, names, float(sum(m.body_mass[b] for b in moving))
'''

_ENGINE_TOTAL_MASS = {
    DRAKE.name: '''
def engine_total_mass(names):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(MODEL))
    return float(sum(plant.GetBodyByName(n).default_mass() for n in names
                     if plant.HasBodyNamed(n)))
''',
    PINOCCHIO.name: '''
def engine_total_mass(names):
    import pinocchio as pin

    model = pin.buildModelFromMJCF(str(MODEL))
    return float(sum(model.inertias[j].mass for j in range(1, model.njoints)))
''',
}

_TOTAL_MASS_MAIN = '''
def main():
    _, names, expected = mujoco_moving()
    got = engine_total_mass(names)
    return report("mass of the moving bodies (kg)", "MuJoCo $mj_version (compiled body_mass)",
                  expected, "$title $version", got, expected,
                  "MuJoCo's compiled model, which applies <compiler settotalmass> and the "
                  "default classes: MuJoCo's compiler defines MJCF")
'''

_BODY_MASS = '''
import xml.etree.ElementTree as ET


def file_mass():
    for link in ET.parse(MODEL).getroot().iter("link"):
        if link.get("name") == TARGET:
            mass = link.find("inertial/mass")
            return float(mass.get("value")) if mass is not None else 0.0
    raise SystemExit(f"no link {TARGET!r} in {MODEL}")


def drake_mass():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(MODEL))
    return float(plant.GetBodyByName(TARGET).default_mass())


def main():
    expected = file_mass()
    return report(f"mass of link {TARGET!r} (kg)", "the URDF's <inertial><mass value>",
                  expected, "$title $version", drake_mass(), expected,
                  "the URDF's own value: a link's mass is the <mass value> of its "
                  "<inertial>, here 0 with a nonzero inertia")
'''

_LINK_INERTIA = '''
import xml.etree.ElementTree as ET


def file_trace():
    for link in ET.parse(MODEL).getroot().iter("link"):
        if link.get("name") == TARGET:
            inertia = link.find("inertial/inertia")
            if inertia is None:
                return 0.0
            return sum(float(inertia.get(k, "0")) for k in ("ixx", "iyy", "izz"))
    raise SystemExit(f"no link {TARGET!r} in {MODEL}")


def idyntree_trace():
    import idyntree.bindings as idt

    loader = idt.ModelLoader()
    if not loader.loadModelFromFile(str(MODEL)):
        raise SystemExit(f"iDynTree's ModelLoader refused {MODEL}")
    model = loader.model()
    index = model.getLinkIndex(TARGET)
    if index < 0:  # the link became a frame: the model holds no inertia of it
        print(f"  (iDynTree has no link {TARGET!r}: it made it a frame)")
        return 0.0
    Y = model.getLink(index).getInertia()
    return float(np.trace(Y.getRotationalInertiaWrtCenterOfMass().toNumPy()))


def main():
    expected = file_trace()
    return report(f"trace of the rotational inertia of link {TARGET!r} (kg m²)",
                  "the URDF's <inertial><inertia>", expected, "$title $version",
                  idyntree_trace(), expected,
                  "the URDF's own value: ixx + iyy + izz of the link's <inertia>, which a "
                  "mass of 0 does not remove (no other reader drops it)")
'''

_ARMATURE = '''
def mujoco_armature():
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(MODEL))
    return float(m.dof_armature[int(m.joint(TARGET).dofadr[0])])


def drake_armature():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(MODEL))
    plant.Finalize()
    reflected = 0.0  # Drake's M holds a joint's armature only as its actuator's
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        if actuator.joint().name() == TARGET:
            reflected = float(actuator.default_reflected_inertia())
    return reflected


def main():
    expected = mujoco_armature()
    return report(f"armature of joint {TARGET!r} (kg m² or kg)",
                  "MuJoCo $mj_version (compiled dof_armature)", expected, "$title $version",
                  drake_armature(), expected,
                  "MuJoCo's compiled model: the joint's armature adds to its diagonal of M "
                  "whether or not an actuator drives it, and MuJoCo's compiler defines MJCF")
'''

_AXIS_LINE = '''
def line(point, axis):
    """(the line's point closest to the world origin, its unit direction): 6 numbers."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    p = np.asarray(point, float)
    return np.concatenate([p - (p @ a) * a, a])


def mujoco_line():
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(MODEL))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)  # at qpos0: every hinge and slide at 0
    j = m.joint(TARGET).id
    return line(d.xanchor[j], d.xaxis[j])


def pinocchio_line():
    import pinocchio as pin

    model = pin.buildModelFromMJCF(str(MODEL))
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    jid = model.getJointId(TARGET)
    if jid >= model.njoints:
        raise SystemExit(f"Pinocchio's model has no joint {TARGET!r}")
    col = np.asarray(data.J).reshape(6, model.nv)[:, model.joints[jid].idx_v]
    v, w = col[:3], col[3:]  # a rotation about a line through p: v = p x w (world frame)
    return line(np.cross(w, v) / (w @ w), w)


def main():
    expected = mujoco_line()
    return report(f"axis line of joint {TARGET!r} at q = 0, in the world: its point closest "
                  "to the origin (m), then its direction",
                  "MuJoCo $mj_version (compiled xanchor, xaxis)", expected, "$title $version",
                  pinocchio_line(), expected,
                  "MuJoCo's compiled model: every body's pos and quat place what hangs from "
                  "it, a jointless root body's too, and MuJoCo's compiler defines MJCF")
'''

_JOINT_POSITION = '''
def in_root(p_world, p_root, R_root):
    return np.asarray(R_root, float).T @ (np.asarray(p_world, float) - np.asarray(p_root, float))


def mujoco_anchor():
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(MODEL))
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)  # at qpos0: every hinge and slide at 0
    j = m.joint(TARGET).id
    root = int(m.body_rootid[int(m.jnt_bodyid[j])])
    name = m.body(root).name or f"body{root}"
    return in_root(d.xanchor[j], d.xpos[root], d.xmat[root].reshape(3, 3)), name


def drake_anchor(root_name):
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(MODEL))
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    X_J = plant.GetJointByName(TARGET).frame_on_child().CalcPoseInWorld(ctx)
    X_R = plant.EvalBodyPoseInWorld(ctx, plant.GetBodyByName(root_name))
    return in_root(X_J.translation(), X_R.translation(), X_R.rotation().matrix())


def main():
    expected, root = mujoco_anchor()
    got = drake_anchor(root)
    return report(f"anchor of joint {TARGET!r} at q = 0, in root body {root!r}'s frame (m)",
                  "MuJoCo $mj_version (compiled xanchor)", expected, "$title $version",
                  got, expected,
                  "MuJoCo's compiled model: a joint's pos is in the frame of its own body, "
                  "and MuJoCo's compiler defines MJCF")
'''

_ENGINE_GRAVITY = {
    DRAKE.name: '''
def engine_gravity():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(MODEL))
    return np.array(plant.gravity_field().gravity_vector())
''',
    PINOCCHIO.name: '''
def engine_gravity():
    import pinocchio as pin

    return np.array(pin.buildModelFromMJCF(str(MODEL)).gravity.linear)
''',
}

_GRAVITY_MAIN = '''
def mujoco_gravity():
    import mujoco

    m = mujoco.MjModel.from_xml_path(str(MODEL))
    if int(m.opt.disableflags) & int(mujoco.mjtDisableBit.mjDSBL_GRAVITY):
        return np.zeros(3)
    return np.array(m.opt.gravity)


def main():
    expected = mujoco_gravity()
    return report("gravity (m/s^2)", "MuJoCo $mj_version (opt.gravity, 0 if disabled)",
                  expected, "$title $version", engine_gravity(), expected,
                  "<option gravity> and <flag gravity>, as MuJoCo's compiler reads them")
'''

_JOINT_COUNT = '''
def main():
    import mujoco
    import pinocchio as pin

    expected = mujoco.MjModel.from_xml_path(str(MODEL)).nv
    got = pin.buildModelFromMJCF(str(MODEL)).nv
    return report("velocity coordinates (nv)", "MuJoCo $mj_version (compiled nv)", expected,
                  "$title $version", got, expected,
                  "every joint of every subtree of <worldbody>, as MuJoCo compiles them")
'''

_LOADER_MASS = '''
import xml.etree.ElementTree as ET

LOADER = $loader


def urdf_mass():
    """TARGET's mass with the links that hang from it by fixed joints, from the URDF."""
    root = ET.parse(MODEL).getroot()
    mass = {}
    for link in root.findall("link"):
        m = link.find("inertial/mass")
        mass[link.get("name")] = float(m.get("value")) if m is not None else 0.0
    fixed = {}
    for j in root.findall("joint"):
        if j.get("type") == "fixed":
            fixed.setdefault(j.find("parent").get("link"), []).append(j.find("child").get("link"))
    total, todo = 0.0, [TARGET]
    while todo:
        name = todo.pop()
        total += mass.get(name, 0.0)
        todo += fixed.get(name, [])
    return total


def loader_mass():
    import example_robot_data

    model = example_robot_data.load(LOADER).model
    joint = model.frames[model.getFrameId(TARGET)].parentJoint
    return float(model.inertias[joint].mass)


def main():
    expected = urdf_mass()
    return report(f"mass on the joint of link {TARGET!r} (kg)",
                  "the URDF (the link and the links fixed to it)", expected,
                  f"example_robot_data.load({LOADER!r}) $version", loader_mass(), expected,
                  "the sum of the <mass value> of the link and of the links fixed to it, "
                  "in the URDF the loader reads (a copy is beside this script)")
'''

_TAIL = '''

if __name__ == "__main__":
    try:
        code = main()
    except (Exception, SystemExit) as exc:  # pydrake's failed checks raise SystemExit
        print(f"could not measure: {type(exc).__name__}: {exc}", file=sys.stderr)
        code = 2  # neither present nor fixed: the model did not load
    sys.exit(code)
'''


@dataclass(frozen=True)
class Template:
    """One reproducer kind: what it measures and the engines it imports.

    Attributes:
        name: the template's name (a catalogue kind's ``reproducer``).
        quantity: what is measured, in words, with its unit.
        engines: the engine at fault first, then the others the script imports.
        target: what ``TARGET`` names (``"link"``, ``"joint"`` or ``""``: nothing).
    """

    name: str
    quantity: str
    engines: tuple[str, ...]
    target: str


TEMPLATES: Mapping[str, Template] = {
    "body_mass": Template("body_mass", "a URDF link's mass (kg)", (DRAKE.name,), "link"),
    "link_inertia": Template("link_inertia", "a URDF link's rotational inertia, its trace "
                             "(kg m²)", (IDYNTREE.name,), "link"),
    "total_mass": Template("total_mass", "the mass of the moving bodies (kg)",
                           (DRAKE.name, PINOCCHIO.name), ""),
    "joint_position": Template("joint_position", "a joint's anchor at q = 0 (m)",
                               (DRAKE.name,), "joint"),
    "armature": Template("armature", "a joint's armature (kg m² or kg)", (DRAKE.name,),
                         "joint"),
    "axis_line": Template("axis_line", "a hinge's axis line at q = 0 in the world (m)",
                          (PINOCCHIO.name,), "joint"),
    "gravity": Template("gravity", "gravity (m/s²)", (DRAKE.name, PINOCCHIO.name), ""),
    "joint_count": Template("joint_count", "the number of velocity coordinates",
                            (PINOCCHIO.name,), ""),
    "loader_mass": Template("loader_mass", "the mass on a link's joint (kg)",
                            (LOADER,), "link"),
}


def engines_of(template: str, engine: str) -> tuple[str, ...]:
    """The engines a ``template`` reproducer of ``engine``'s defect imports: the engine,
    and MuJoCo where the expected value is MuJoCo's compiled model."""
    if template == "loader_mass":
        return (LOADER, PINOCCHIO.name)
    return (engine,) if template in ("body_mass", "link_inertia") else (engine, MUJOCO.name)


def _body(template: str, engine: str) -> str:
    if template == "body_mass":
        return _BODY_MASS
    if template == "link_inertia":
        return _LINK_INERTIA
    if template == "total_mass":
        return _MUJOCO_MOVING_MASS + _ENGINE_TOTAL_MASS[engine] + _TOTAL_MASS_MAIN
    if template == "joint_position":
        return _JOINT_POSITION
    if template == "armature":
        return _ARMATURE
    if template == "axis_line":
        return _AXIS_LINE
    if template == "gravity":
        return _ENGINE_GRAVITY[engine] + _GRAVITY_MAIN
    if template == "joint_count":
        return _JOINT_COUNT
    if template == "loader_mass":
        return _LOADER_MASS
    raise KeyError(f"no reproducer template {template!r}; known: {sorted(TEMPLATES)}")


def reproducer_script(template: str, engine: str, model_file: str, target: str,
                      summary: str, versions: Mapping[str, str], loader: str = "") -> str:
    """The text of ``reproduce.py`` for ``engine``'s defect measured by ``template``.

    Args:
        template: a name of :data:`TEMPLATES`.
        engine: the engine at fault (one of the template's ``engines``).
        model_file: the model's file name, beside the script.
        target: the link or joint measured ('' for a whole-model quantity).
        summary: the defect in one line (the docstring's first line).
        versions: the document's versions (engine name -> version).
        loader: the robot ``example_robot_data.load`` is given (``loader_mass`` only).
    """
    spec = TEMPLATES[template]
    if engine not in spec.engines:
        raise KeyError(f"template {template!r} reproduces defects of {spec.engines}, "
                       f"not {engine!r}")
    title = {r.name: r.title for r in (DRAKE, PINOCCHIO, MUJOCO, IDYNTREE)}.get(engine, engine)
    imports = ", ".join(engines_of(template, engine))
    one_line = " ".join(summary.split())  # a comment line, whatever the text holds
    doc = (f"# Reproducer: {one_line}\n# Needs numpy and {imports} only. Prints "
           f"{spec.quantity}: the engine's value,\n# the other one and the expected one; "
           "exits 1 while the defect is present, 0 once it is fixed.\n\n")
    fields = {"model": repr(model_file), "target": repr(target), "rtol": repr(RELATIVE_TOL),
              "atol": repr(ABSOLUTE_TOL)}
    text = string.Template(_COMMON).substitute(fields)
    body = string.Template(_body(template, engine)).substitute(
        title=title, loader=repr(loader),
        version=versions.get(LOADER_DISTRIBUTION if engine == LOADER else engine, "unknown"),
        mj_version=versions.get(MUJOCO.name, "unknown"))
    return doc + text + body + _TAIL


def _version_key(name: str) -> str:
    """The document's versions key of an engine (the loader: its distribution's)."""
    return LOADER_DISTRIBUTION if name == LOADER else name


def readme_text(defect: Mapping[str, object], template: str, target: str, bodies: int,
                robot: str, output: str, versions: Mapping[str, str],
                engines: Sequence[str]) -> str:
    """``README.md`` for the engine's issue tracker: versions, what was expected and why,
    what came out (``output``: the reproducer's stdout), and how to run it."""
    spec = TEMPLATES[template]
    what = f" ({spec.target} `{target}`)" if target else ""
    lines = [
        f"# {defect['summary']}",
        "",
        "## Versions",
        "",
        *(f"- {name} {versions.get(_version_key(name), 'unknown')}" for name in engines),
        f"- numpy {versions.get('numpy', 'unknown')}, Python {versions.get('python', 'unknown')}",
        "",
        "## What was expected, and why",
        "",
        f"Measured: {spec.quantity}{what}. The expected value and its source are the "
        "`expected:` line of the output below.",
        "",
        "## What came out",
        "",
        "```text",
        output.rstrip(),
        "```",
        "",
        "## How to run",
        "",
        "```sh",
        "python reproduce.py   # exit 1: the defect is present; 0: fixed",
        "```",
        "",
        (f"The URDF beside it is the file `{robot}`'s loader reads ({bodies} links; "
         "visuals and collisions removed), for the expected value; the loader reads its "
         "own copy, so it is not minimised." if template == "loader_mass" else
         f"The model file beside it is a minimised form of `{robot}`'s model ({bodies} "
         f"{'body' if bodies == 1 else 'bodies'}): bodies, joints and elements were "
         "removed while the defect persisted."),
        f"Found on {len(defect.get('robots') or [])} robot(s): "
        + ", ".join(f"`{r}`" for r in defect.get("robots") or []) + ".",
        "",
    ]
    return "\n".join(lines)


__all__ = ["ABSOLUTE_TOL", "RELATIVE_TOL", "TEMPLATES", "Template", "engines_of",
           "readme_text", "reproducer_script"]
