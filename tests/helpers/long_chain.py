"""A long serial chain as a URDF file: ``n`` revolute joints, each link a small box
(for the size of a reference file: issue 23 measured a 260-dof chain's)."""

from __future__ import annotations

from pathlib import Path


def chain_urdf_text(n: int, name: str = "chain", mass: float = 1.0) -> str:
    """A URDF of ``n`` revolute joints in a row (axes alternating z, y; 0.1 m apart),
    each child link of mass ``mass`` kg with its com 0.05 m along x."""
    links = ['  <link name="base"/>']
    joints = []
    for i in range(1, n + 1):
        links.append(
            f'  <link name="l{i}"><inertial><origin xyz="0.05 0 0"/><mass value="{mass}"/>'
            '<inertia ixx="0.01" iyy="0.02" izz="0.03" ixy="0" ixz="0" iyz="0"/>'
            "</inertial></link>"
        )
        parent = "base" if i == 1 else f"l{i - 1}"
        axis = "0 0 1" if i % 2 else "0 1 0"
        joints.append(
            f'  <joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i}"/><origin xyz="0.1 0 0"/><axis xyz="{axis}"/>'
            '<limit lower="-3" upper="3" effort="10" velocity="10"/></joint>'
        )
    body = "\n".join(links + joints)
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n{body}\n</robot>\n'


def write_chain_urdf(folder: Path, n: int, name: str = "chain", mass: float = 1.0) -> Path:
    """``folder/<name>.urdf``: :func:`chain_urdf_text`."""
    path = folder / f"{name}.urdf"
    path.write_text(chain_urdf_text(n, name, mass), encoding="utf-8")
    return path
