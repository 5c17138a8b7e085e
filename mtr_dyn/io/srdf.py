"""SRDF: the rotor parameters that example-robot-data keeps beside a URDF.

Only ``<rotor_params>`` is read (what ``example_robot_data.utils.readParamsFromSrdf``
reads): each joint's rotor inertia and gear ratio, as the armature seen at the joint.
The numbers follow the URDF reader's rules (xs:double, finite, here also >= 0); the XML
is parsed by defusedxml, so entities and external references are refused.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import defusedxml.ElementTree as ET

from mtr_dyn.errors import ModelError
from mtr_dyn.io.urdf_elements import ElementReader


def has_rotor_params(path: str | Path) -> bool:
    """Whether the SRDF has a ``<rotor_params>`` section (bad XML names the SRDF)."""
    return read_srdf(Path(path)).find("rotor_params") is not None


def srdf_armature(
    srdf_path: str | Path, joint_names: list[str] | tuple[str, ...]
) -> dict[str, float]:
    """Armature (reflected rotor inertia) per joint from an SRDF's ``<rotor_params>``.

    Each ``<rotor_params><joint name=".." mass=".." gear_ratio=".."/>`` entry gives
    the rotor inertia (attribute ``mass``, in kg m^2 despite its name) and the gear
    ratio ``n``; the inertia seen at the joint is ``armature = rotor_inertia * n**2``
    (example_robot_data.utils.readParamsFromSrdf).  Joints without an entry get 0.

    Args:
        srdf_path: SRDF file.
        joint_names: Joints to report, in the order wanted.

    Returns:
        ``{joint_name: armature}`` for every name in ``joint_names``.

    Raises:
        ModelError: an entry lacks one of the attributes ``name``, ``mass``, ``gear_ratio``.

    Entries for joints not in ``joint_names`` are skipped, as Pinocchio does (e.g.
    ``talos_arm`` reads ``talos.srdf``, which lists every joint of the full robot).
    """
    path = Path(srdf_path)
    reader = ElementReader(str(path))
    armature = dict.fromkeys(joint_names, 0.0)
    params = read_srdf(path).find("rotor_params")
    if params is None:
        return armature
    for joint in params.findall("joint"):
        name = joint.get("name")
        mass, ratio = joint.get("mass"), joint.get("gear_ratio")
        if name is None or mass is None or ratio is None:
            raise ModelError(
                f"needs attributes name, mass, gear_ratio; got {dict(joint.attrib)}",
                file=str(path),
                element="<rotor_params><joint>",
            )
        if name not in armature:
            continue
        # The URDF reader's number rules (xs:double, finite), here also >= 0.
        where = f"<rotor_params><joint name={name!r}>"
        rotor = reader.nonnegative(joint, "mass", where)
        gear = reader.nonnegative(joint, "gear_ratio", where)
        armature[name] = rotor * gear**2
    return armature


def read_srdf(path: Path) -> Any:
    """The SRDF's root element; a missing file, bad XML or entities name the SRDF."""
    from defusedxml import DefusedXmlException

    try:
        return ET.parse(path).getroot()
    except OSError as exc:
        raise ModelError(f"cannot read the SRDF: {exc.strerror}", file=str(path)) from None
    except DefusedXmlException as exc:
        raise ModelError(
            f"refused unsafe XML in the SRDF ({type(exc).__name__})", file=str(path)
        ) from None
    except ET.ParseError as exc:
        raise ModelError(f"the SRDF is not well-formed XML: {exc}", file=str(path)) from None
