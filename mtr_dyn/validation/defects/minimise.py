"""Delta debugging of a model file: remove bodies, joints and elements while a defect
persists.

The predicate says whether the defect persists on a candidate text (the bundle's runs
the reproducer on it in a child process, so an engine that aborts ends only the child).
Each step proposes a smaller model; a proposal is kept when the predicate holds on it.
The steps, in order: whole sections and decorations (actuators, sensors, visuals...);
every subtree that holds none of the names to keep, in one go; then each body or link
whose subtree holds none of them, with its subtree, largest first; for MJCF, the
attributes of contact, rendering, limits and the solver (together, else one name at a
time) and each joint alone; for URDF, the root link while it has one child (its child
becomes the root). Greedy, so the result is 1-minimal for those steps only, not the
smallest model that shows the defect.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable, Collection
from dataclasses import dataclass, field

#: MJCF sections that reference bodies and joints, or add nothing to the dynamics of the
#: tree; removing them first lets the bodies go.
MJCF_SECTIONS = ("actuator", "sensor", "tendon", "equality", "contact", "keyframe",
                 "visual", "statistic", "custom", "extension", "size")
#: MJCF elements inside bodies that carry no mass (sites, cameras, lights).
MJCF_DECORATIONS = ("site", "camera", "light")
#: URDF elements that carry no dynamics (meshes of visuals and collisions need files).
URDF_DECORATIONS = ("visual", "collision", "transmission", "gazebo")
#: URDF elements that carry no terms of D, C or g (damping and friction go elsewhere).
URDF_EXTRAS = ("dynamics", "safety_controller", "calibration", "contact")
#: MJCF attributes of contact, rendering, actuation limits, passive forces and the
#: solver: tried away together, then one name at a time if the defect needs one.
MJCF_EXTRA_ATTRIBUTES = (
    "rgba", "material", "texture", "condim", "friction", "contype", "conaffinity",
    "solref", "solimp", "solreflimit", "solimplimit", "margin", "gap", "user", "group",
    "damping", "stiffness", "frictionloss", "springref", "range", "limited", "ctrlrange",
    "ctrllimited", "iterations", "solver", "integrator", "timestep")


@dataclass
class Minimised:
    """What the minimiser made: the text, the body counts before and after, the predicate
    calls and the steps kept (in words)."""

    text: str
    bodies_before: int
    bodies_after: int
    calls: int = 0
    kept: list[str] = field(default_factory=list)


def body_count(root: ET.Element, fmt: str) -> int:
    """Bodies of the model: MJCF ``<body>`` elements, URDF ``<link>`` elements."""
    return sum(1 for _ in root.iter("body" if fmt == "mjcf" else "link"))


def _text(root: ET.Element) -> str:
    return ET.tostring(root, encoding="unicode")


def _parents(root: ET.Element) -> dict[ET.Element, ET.Element]:
    return {c: p for p in root.iter() for c in p}


# --------------------------------------------------------------------- MJCF ----------
def _mjcf_names(body: ET.Element) -> set[str]:
    """Names of the body, its joints and everything below it."""
    return {e.get("name", "") for e in body.iter() if e.tag in ("body", "joint", "freejoint")}


def _mjcf_subtrees(root: ET.Element, keep: Collection[str], outermost: bool = True
                   ) -> list[ET.Element]:
    """Bodies whose subtree holds no name of ``keep`` (outermost only, or all of them),
    largest first."""
    out: list[ET.Element] = []

    def walk(el: ET.Element) -> None:
        for b in el.findall("body"):
            if _mjcf_names(b) & set(keep):
                walk(b)
            else:
                out.append(b)
                if not outermost:
                    walk(b)

    for world in root.iter("worldbody"):
        walk(world)
    return sorted(out, key=lambda b: -sum(1 for _ in b.iter("body")))


# --------------------------------------------------------------------- URDF ----------
def _urdf_tree(root: ET.Element) -> tuple[dict[str, list[ET.Element]], dict[str, ET.Element]]:
    """(parent link -> its joints, child link -> its joint)."""
    children: dict[str, list[ET.Element]] = {}
    parent_joint: dict[str, ET.Element] = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        children.setdefault(p.get("link", ""), []).append(j)
        parent_joint[c.get("link", "")] = j
    return children, parent_joint


def _urdf_below(link: str, children: dict[str, list[ET.Element]]) -> list[str]:
    out, todo = [], [link]
    while todo:
        name = todo.pop()
        out.append(name)
        todo += [c.get("link", "") for j in children.get(name, ()) if (c := j.find("child"))
                 is not None]
    return out


def _urdf_remove_subtree(root: ET.Element, link: str) -> None:
    children, parent_joint = _urdf_tree(root)
    gone = set(_urdf_below(link, children))
    for el in list(root):
        if el.tag == "link" and el.get("name") in gone:
            root.remove(el)
        elif el.tag == "joint":
            c = el.find("child")
            if c is not None and c.get("link") in gone:
                root.remove(el)


def _urdf_subtrees(root: ET.Element, keep: Collection[str], outermost: bool = True
                   ) -> list[str]:
    """Links whose subtree holds no link or joint of ``keep`` (outermost only, or all of
    them), largest first."""
    children, parent_joint = _urdf_tree(root)
    links = [link.get("name", "") for link in root.findall("link")]
    roots = [n for n in links if n not in parent_joint]
    out: list[str] = []

    def names(link: str) -> set[str]:
        below = _urdf_below(link, children)
        joints = {parent_joint[n].get("name", "") for n in below if n in parent_joint}
        return set(below) | joints

    def walk(link: str) -> None:
        for j in children.get(link, ()):
            c = j.find("child")
            child = c.get("link", "") if c is not None else ""
            if names(child) & set(keep):
                walk(child)
            else:
                out.append(child)
                if not outermost:
                    walk(child)

    for r in roots:
        walk(r)
    return sorted(out, key=lambda n: -len(_urdf_below(n, children)))


def _urdf_drop_root(root: ET.Element, keep: Collection[str]) -> bool:
    """Remove the root link and its one joint (its child becomes the root); False where
    the root has another number of children or is to be kept."""
    children, parent_joint = _urdf_tree(root)
    roots = [link for link in root.findall("link") if link.get("name") not in parent_joint]
    if len(roots) != 1 or roots[0].get("name") in keep:
        return False
    joints = children.get(roots[0].get("name", ""), [])
    if len(joints) != 1 or joints[0].get("name") in keep:
        return False
    root.remove(roots[0])
    root.remove(joints[0])
    return True


# --------------------------------------------------------------------- steps ---------
def _remove_all(root: ET.Element, tags: Collection[str]) -> int:
    parents = _parents(root)
    found = [e for e in root.iter() if e.tag in tags]
    for e in found:
        parents[e].remove(e)
    return len(found)


def _fixed_steps(fmt: str, keep: Collection[str]) -> list[tuple[str, Callable[[ET.Element], bool]]]:
    """(what, edit) pairs tried once each: ``edit`` changes a copy in place, False if it
    changed nothing."""
    if fmt == "mjcf":
        steps: list[tuple[str, Callable[[ET.Element], bool]]] = [
            (f"removed <{tag}>", lambda r, t=tag: _remove_all(r, (t,)) > 0)
            for tag in MJCF_SECTIONS]
        steps.append(("removed sites, cameras, lights",
                      lambda r: _remove_all(r, MJCF_DECORATIONS) > 0))
        steps.append(("removed <asset> and the materials that name it", _drop_assets))
        steps.append(("removed <default>", lambda r: _remove_all(r, ("default",)) > 0))
    else:
        steps = [("removed visuals, collisions, transmissions",
                  lambda r: _remove_all(r, URDF_DECORATIONS) > 0),
                 ("removed <dynamics>, <safety_controller>, <calibration>, <contact>",
                  lambda r: _remove_all(r, URDF_EXTRAS) > 0)]
    steps.append(("removed every subtree without a kept name",
                  lambda r: _remove_subtrees(r, fmt, keep, None)))
    return steps


def _drop_attributes(root: ET.Element, names: Collection[str]) -> bool:
    """Remove the attributes ``names`` from every element; False if none had one."""
    found = False
    for e in root.iter():
        for n in names:
            if n in e.attrib:
                del e.attrib[n]
                found = True
    return found


def _drop_assets(root: ET.Element) -> bool:
    """Remove ``<asset>`` and the ``material`` attributes that would name what it held."""
    if not _remove_all(root, ("asset",)):
        return False
    for e in root.iter():
        e.attrib.pop("material", None)
    return True


def _remove_joint(root: ET.Element, keep: Collection[str], i: int) -> bool:
    """Remove the ``i``-th MJCF joint not in ``keep``; False if there is none."""
    joints = [e for e in root.iter() if e.tag in ("joint", "freejoint")
              and e.get("name", "") not in keep and _in_worldbody(root, e)]
    if i >= len(joints):
        return False
    _parents(root)[joints[i]].remove(joints[i])
    return True


def _in_worldbody(root: ET.Element, e: ET.Element) -> bool:
    return any(e is x for w in root.iter("worldbody") for x in w.iter())


def _remove_subtrees(root: ET.Element, fmt: str, keep: Collection[str], i: int | None) -> bool:
    """Remove the ``i``-th removable subtree (None: all of them); False if there is none."""
    if fmt == "mjcf":
        bodies = _mjcf_subtrees(root, keep, i is None)
        chosen = bodies if i is None else bodies[i:i + 1]
        parents = _parents(root)
        for b in chosen:
            parents[b].remove(b)
        return bool(chosen)
    links = _urdf_subtrees(root, keep, i is None)
    chosen_links = links if i is None else links[i:i + 1]
    for link in chosen_links:
        _urdf_remove_subtree(root, link)
    return bool(chosen_links)


def _removable(root: ET.Element, fmt: str, keep: Collection[str]) -> int:
    return len(_mjcf_subtrees(root, keep, False) if fmt == "mjcf"
               else _urdf_subtrees(root, keep, False))


def without(text: str, tags: Collection[str]) -> str:
    """``text`` with every element of ``tags`` removed (a URDF's visuals and collisions,
    whose meshes would not travel with the copy)."""
    root = ET.fromstring(text)
    _remove_all(root, tags)
    return _text(root)


def minimise(text: str, fmt: str, predicate: Callable[[str], bool],
             keep: Collection[str] = ()) -> Minimised:
    """The smallest model the steps reach from ``text`` on which ``predicate`` holds.

    Args:
        text: the model (``fmt`` ``"urdf"`` or ``"mjcf"``), without a DTD (ElementTree
            would apply its attribute defaults; see the conventions).
        predicate: True where the defect persists on a candidate text.
        keep: body, link or joint names no step removes (the defect's bodies).

    Raises:
        ValueError: the predicate does not hold on ``text`` itself.
    """
    root = ET.fromstring(text)
    before = body_count(root, fmt)
    out = Minimised(text, before, before, calls=1)
    if not predicate(text):
        raise ValueError("the defect does not show on the model as given")

    def attempt(what: str, edit: Callable[[ET.Element], bool]) -> bool:
        nonlocal root
        trial = ET.fromstring(_text(root))
        if not edit(trial):
            return False
        candidate = _text(trial)
        out.calls += 1
        if not predicate(candidate):
            return False
        root, out.text = trial, candidate
        out.kept.append(what)
        return True

    for what, edit in _fixed_steps(fmt, keep):
        attempt(what, edit)
    i = 0  # each subtree alone, largest first: a kept removal shrinks the list
    while i < _removable(root, fmt, keep):
        if not attempt("removed one subtree",
                       lambda r, i=i: _remove_subtrees(r, fmt, keep, i)):
            i += 1
    if fmt == "mjcf" and not attempt(
            "removed contact, rendering, limit and solver attributes",
            lambda r: _drop_attributes(r, MJCF_EXTRA_ATTRIBUTES)):
        for name in MJCF_EXTRA_ATTRIBUTES:
            attempt(f"removed the {name} attributes", lambda r, n=name: _drop_attributes(r, (n,)))
    i = 0
    while fmt == "mjcf" and i < sum(1 for _ in root.iter("joint")) + 1:
        if not attempt("removed one joint", lambda r, i=i: _remove_joint(r, keep, i)):
            i += 1
    while fmt == "urdf" and attempt("removed the root link", lambda r: _urdf_drop_root(r, keep)):
        pass
    out.bodies_after = body_count(root, fmt)
    return out


__all__ = ["MJCF_DECORATIONS", "MJCF_EXTRA_ATTRIBUTES", "MJCF_SECTIONS", "URDF_DECORATIONS",
           "URDF_EXTRAS", "Minimised",
           "body_count", "minimise", "without"]
