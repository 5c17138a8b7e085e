"""Pairs of model files for ``compare``: a small arm written as URDF and as MJCF by hand
(each field a parameter, so a test edits one number and knows the amount), and MuJoCo's
own export of a URDF (``mj_saveLastXML``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

#: The arm's numbers: three joints (two hinges, one slide) on a fixed base.
ARM: dict[str, Any] = {
    "j1_xyz": "0 0 0.1", "j1_axis": "0 0 1", "j1_lower": "-1.5", "j1_upper": "1.5",
    "j1_damping": "0.1", "j1_armature": "0",
    "l1_mass": "2.0", "l1_com": "0 0 0.2", "l1_inertia": ("0.02", "0.02", "0.004"),
    "j2_xyz": "0 0.05 0.4", "j2_axis": "0 1 0", "j2_lower": "-2", "j2_upper": "2",
    "l2_mass": "1.5", "l2_com": "0 0 0.15", "l2_inertia": ("0.01", "0.01", "0.002"),
    "j3_xyz": "0 0 0.3", "j3_axis": "0 0 1", "j3_lower": "0", "j3_upper": "0.1",
    "l3_mass": "0.5", "l3_com": "0 0 0.05", "l3_inertia": ("0.001", "0.001", "0.0005"),
}
JOINTS = ("j1", "j2", "j3")
KINDS = {"j1": ("revolute", "hinge"), "j2": ("revolute", "hinge"), "j3": ("prismatic", "slide")}


def arm_urdf(names: dict[str, str] | None = None, **edits: Any) -> str:
    """The arm as URDF text; ``edits`` replace numbers of :data:`ARM`, ``names`` rename
    joints (old -> new)."""
    p = {**ARM, **edits}
    names = names or {}
    parts = ['<?xml version="1.0"?>', '<robot name="arm">', '  <link name="world"/>']
    parent = "world"
    for i, j in enumerate(JOINTS, start=1):
        link = f"l{i}"
        ixx, iyy, izz = p[f"{link}_inertia"]
        damping = p.get(f"{j}_damping")
        dynamics = f'    <dynamics damping="{damping}"/>\n' if damping is not None else ""
        parts += [
            f'  <link name="{link}">',
            f'    <inertial><origin xyz="{p[link + "_com"]}"/><mass value="{p[link + "_mass"]}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>',
            "    <visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry></visual>",
            "  </link>",
            f'  <joint name="{names.get(j, j)}" type="{KINDS[j][0]}">',
            f'    <parent link="{parent}"/><child link="{link}"/>',
            f'    <origin xyz="{p[j + "_xyz"]}" rpy="0 0 0"/><axis xyz="{p[j + "_axis"]}"/>',
            f'    <limit lower="{p[j + "_lower"]}" upper="{p[j + "_upper"]}" effort="10" '
            'velocity="2"/>',
            dynamics + "  </joint>",
        ]
        parent = link
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def arm_mjcf(**edits: Any) -> str:
    """The same arm as MJCF text (body frame = the URDF joint frame, hinge/slide at
    the body origin, diagonal inertia at the com, the URDF's effort limit 10 as the
    joint's actuatorfrcrange; MJCF has no velocity limit); ``edits`` as :func:`arm_urdf`."""
    p = {**ARM, **edits}
    lines = ['<mujoco model="arm">', '  <compiler angle="radian"/>', "  <worldbody>"]
    for i, j in enumerate(JOINTS, start=1):
        link, pad = f"l{i}", "  " * (i + 1)
        extra = f' damping="{p[j + "_damping"]}"' if p.get(j + "_damping") else ""
        arm = p.get(f"{j}_armature")
        extra += f' armature="{arm}"' if arm else ""
        lines += [
            f'{pad}<body name="{link}" pos="{p[j + "_xyz"]}">',
            f'{pad}  <joint name="{j}" type="{KINDS[j][1]}" axis="{p[j + "_axis"]}" '
            f'range="{p[j + "_lower"]} {p[j + "_upper"]}" actuatorfrcrange="-10 10"{extra}/>',
            f'{pad}  <inertial pos="{p[link + "_com"]}" mass="{p[link + "_mass"]}" '
            f'diaginertia="{" ".join(p[link + "_inertia"])}"/>',
        ]
    lines += ["  " * (i + 1) + "</body>" for i in range(len(JOINTS), 0, -1)]
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines) + "\n"


def write(path: Path, text: str) -> str:
    path.write_text(text, encoding="utf-8")
    return str(path)


def mujoco_export(urdf: str | Path, folder: Path) -> str:
    """MuJoCo's own MJCF of a URDF: the URDF as the project gives it to MuJoCo
    (``mujoco_urdf_text``: no visuals or collisions, every link kept as a body with its
    URDF inertia) compiled by ``MjModel.from_xml_path`` and written by
    ``mj_saveLastXML`` (6 significant digits)."""
    import mujoco

    from mtr_dyn.engines.mujoco.adapter import mujoco_urdf_text

    given = folder / f"{Path(urdf).stem}.mujoco.urdf"
    given.write_text(mujoco_urdf_text(urdf), encoding="utf-8")
    model = mujoco.MjModel.from_xml_path(str(given))
    out = folder / f"{Path(urdf).stem}.mujoco.xml"
    mujoco.mj_saveLastXML(str(out), model)
    return str(out)


def arm_sdf(**edits: Any) -> str:
    """The same arm as SDFormat 1.7 text: link poses in the model frame (the sums of the
    URDF origins, every rotation the identity), joints at their child link's origin, axes
    in the joint frame; ``edits`` as :func:`arm_urdf`."""
    p = {**ARM, **edits}
    lines = ['<?xml version="1.0"?>', '<sdf version="1.7">', '  <model name="arm">']
    origin = [0.0, 0.0, 0.0]
    parent = "world"
    for i, j in enumerate(JOINTS, start=1):
        link = f"l{i}"
        origin = [o + float(x) for o, x in zip(origin, p[f"{j}_xyz"].split(), strict=True)]
        ixx, iyy, izz = p[f"{link}_inertia"]
        damping = p.get(f"{j}_damping") or "0"
        lines += [
            f'    <link name="{link}">',
            f"      <pose>{' '.join(repr(o) for o in origin)} 0 0 0</pose>",
            f"      <inertial><pose>{p[link + '_com']} 0 0 0</pose>"
            f"<mass>{p[link + '_mass']}</mass><inertia><ixx>{ixx}</ixx><iyy>{iyy}</iyy>"
            f"<izz>{izz}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>",
            "    </link>",
            f'    <joint name="{j}" type="{KINDS[j][0]}">',
            f"      <parent>{parent}</parent><child>{link}</child>",
            f"      <axis><xyz>{p[j + '_axis']}</xyz><limit><lower>{p[j + '_lower']}</lower>"
            f"<upper>{p[j + '_upper']}</upper><effort>10</effort><velocity>2</velocity>"
            f"</limit><dynamics><damping>{damping}</damping></dynamics></axis>",
            "    </joint>",
        ]
        parent = link
    lines += ["  </model>", "</sdf>"]
    return "\n".join(lines) + "\n"
