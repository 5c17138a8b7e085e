"""Which attributes each MJCF element the reader interprets may carry.

The lists are MuJoCo 4.0.1's (``mujoco.mj_printSchema``). MuJoCo refuses an unknown
attribute; so does this reader, for the elements whose meaning it reads, so that a
typo (``armture="0.1"``) is an error and not a silently dropped value. Defaults take
the same attributes as the element, without ``name`` and ``class``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from mtr_dyn.errors import ModelError

#: The root element of an MJCF file (the format is named for its engine; this is the tag).
ROOT = "mujoco"

ORIENTATION = ("quat", "axisangle", "euler", "xyaxes", "zaxis")

ATTRIBUTES: dict[str, frozenset[str]] = {
    "compiler": frozenset((
        "alignfree", "angle", "assetdir", "autolimits", "balanceinertia", "boundinertia",
        "boundmass", "conflict", "coordinate", "discardvisual", "eulerseq", "fitaabb",
        "fusestatic", "inertiafromgeom", "inertiagrouprange", "meshdir", "passthrough",
        "savecanonical", "savecompiled", "saveinertial", "settotalmass", "strippath",
        "texturedir", "usethread",
    )),
    "option": frozenset((
        "actuatorgroupdisable", "ccd_iterations", "ccd_tolerance", "cone", "density", "gravity",
        "impratio", "integrator", "iterations", "jacobian", "ls_iterations", "ls_tolerance",
        "magnetic", "noslip_iterations", "noslip_tolerance", "o_friction", "o_margin",
        "o_solimp", "o_solref", "sdf_initpoints", "sdf_iterations", "sleep_tolerance", "solver",
        "timestep", "tolerance", "viscosity", "wind",
    )),
    "flag": frozenset((
        "actuation", "autoreset", "clampctrl", "constraint", "contact", "damper", "diagexact",
        "energy", "equality", "eulerdamp", "filterparent", "frictionloss", "fwdinv", "gravity",
        "invdiscrete", "ipc", "island", "limit", "midphase", "multiccd", "nativeccd",
        "override", "refsafe", "sensor", "sleep", "speculative", "spring", "warmstart",
    )),
    "body": frozenset((
        "axisangle", "childclass", "euler", "fuse", "gravcomp", "mocap", "name", "pos", "quat",
        "simple", "sleep", "user", "xyaxes", "zaxis",
    )),
    "inertial": frozenset((
        "axisangle", "diaginertia", "euler", "fullinertia", "mass", "pos", "quat", "xyaxes",
        "zaxis",
    )),
    "joint": frozenset((
        "actuatorfrclimited", "actuatorfrcrange", "actuatorgravcomp", "armature", "axis",
        "class", "damping", "frictionloss", "group", "limited", "margin", "name", "pos",
        "range", "ref", "solimpfriction", "solimplimit", "solreffriction", "solreflimit",
        "springdamper", "springref", "springyield", "stiffness", "type", "user",
    )),
    "freejoint": frozenset((
        "align", "group", "name",
    )),
    "geom": frozenset((
        "adhesion", "axisangle", "castshadow", "class", "conaffinity", "condim", "contype",
        "density", "euler", "fitscale", "fluidcoef", "fluidshape", "friction", "fromto", "gap",
        "group", "hfield", "margin", "mass", "material", "mesh", "name", "pos", "priority",
        "quat", "rgba", "shellinertia", "size", "solimp", "solmix", "solref", "surfacevel",
        "type", "user", "xyaxes", "zaxis",
    )),
    "site": frozenset((
        "axisangle", "class", "euler", "fromto", "group", "material", "mesh", "name", "pos",
        "quat", "rgba", "size", "type", "user", "xyaxes", "zaxis",
    )),
    "frame": frozenset(("name", "childclass", "pos", *ORIENTATION)),
    "include": frozenset(("file",)),
}
# Elements a <default> may hold whose attributes the reader checks.
DEFAULTABLE = ("joint", "geom", "site")


def check_attributes(el: ET.Element, file: str, where: str, *, in_default: bool = False) -> None:
    """Refuse an attribute MuJoCo does not define for ``el`` (ModelError naming it)."""
    known = ATTRIBUTES.get(el.tag)
    if known is None:
        return
    for attr, value in el.attrib.items():
        ok = attr in known and not (in_default and attr in ("name", "class"))
        if not ok:
            raise ModelError(
                f"<{el.tag}> has no attribute {attr!r} (MuJoCo's are: "
                f"{', '.join(sorted(known))})", file=file, element=where, value=value,
            )
