"""MJCF ``<include>`` expansion and ``<default>`` classes.

Includes: ``<include file="x.xml"/>`` is replaced by the children of ``x.xml``'s
``<mujoco>`` root. The path is taken relative to the main model's folder, else (not
found there) to the including file's folder, as MuJoCo 4 does; it must stay inside the
main model's folder: an absolute path, or one that leaves the folder
(``../``, a symbolic link out), is refused. Every element remembers its file, so an
error names the included file.

Defaults: the top ``<default>`` is class ``main``; a nested ``<default class="c">``
starts from its parent's values. An element takes the class its ``class`` names,
else the nearest ``childclass`` of an enclosing ``<body>`` or ``<frame>``, else
``main``; its own attributes override the class's.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mjcf.frames import Attrs
from mtr_dyn.io.mjcf.schema import ROOT
from mtr_dyn.io.urdf import decode_xml, parse_xml, read_urdf_bytes

# Actuator elements: MuJoCo keeps one actuator default per class, which every one of
# these tags writes and reads (the last written wins).
ACTUATORS = ("general", "motor", "position", "velocity", "intvelocity", "orientation", "pid",
             "damper", "cylinder", "muscle", "adhesion", "dcmotor", "plugin")
# Nesting depth of includes: deeper is a cycle or a generated file out of control.
MAX_INCLUDE_DEPTH = 16
DEFAULT_CLASS = "main"


class Files:
    """Which file each element came from (for error messages)."""

    def __init__(self, main: str) -> None:
        self.main = main
        self._of: dict[int, str] = {}
        self._keep: list[ET.Element] = []  # ids stay valid while the elements live

    def mark(self, root: ET.Element, file: str) -> None:
        for el in root.iter():
            self._of[id(el)] = file
            self._keep.append(el)

    def of(self, el: ET.Element) -> str:
        return self._of.get(id(el), self.main)


def _describe(el: ET.Element) -> str:
    for key in ("name", "class", "file"):
        if el.get(key) is not None:
            return f"<{el.tag} {key}={el.get(key)!r}>"
    return f"<{el.tag}>"


def expand_includes(root: ET.Element, folder: Path, files: Files, depth: int = 0) -> None:
    """Replace every ``<include>`` below ``root`` by the included file's elements."""
    for parent in list(root.iter()):
        children = list(parent)
        if not any(c.tag == "include" for c in children):
            continue
        new: list[ET.Element] = []
        for child in children:
            if child.tag != "include":
                new.append(child)
                continue
            new.extend(_included(child, folder, files, depth))
        for child in children:
            parent.remove(child)
        parent.extend(new)


def _included(el: ET.Element, folder: Path, files: Files, depth: int) -> list[ET.Element]:
    file = files.of(el)
    name = el.get("file")
    where = _describe(el)
    if not name:
        raise ModelError("missing required attribute 'file'", file=file, element=where)
    if depth >= MAX_INCLUDE_DEPTH:
        raise ModelError(
            f"includes nest deeper than {MAX_INCLUDE_DEPTH} (a cycle?)",
            file=file, element=where, value=name,
        )
    # MuJoCo looks in the main model's folder, then in the including file's folder.
    target = (folder / name).resolve()
    if not target.exists() and file != files.main:
        target = (Path(file).parent / name).resolve()
    if Path(name).is_absolute() or not target.is_relative_to(folder.resolve()):
        raise ModelError(
            f"file={name!r} leaves the model's folder {str(folder)!r} (includes must stay "
            "inside it)", file=file, element=where, value=name,
        )
    text = decode_xml(read_urdf_bytes(target), str(target))
    sub = parse_xml(text, str(target))
    if sub.tag != ROOT:
        raise ModelError(
            f"root element is <{sub.tag}>, expected <mujoco>", file=str(target), value=sub.tag
        )
    files.mark(sub, str(target))
    expand_includes(sub, folder, files, depth + 1)
    return list(sub)


# class -> tag -> attribute -> (text, the default that gave it)
Classes = dict[str, dict[str, dict[str, tuple[str, str]]]]


def read_defaults(root: ET.Element, files: Files) -> Classes:
    """Every default class: class -> tag -> attribute -> (text, where it was given)."""
    classes: Classes = {DEFAULT_CLASS: {}}
    for top in root.findall("default"):
        name = top.get("class", DEFAULT_CLASS)
        _read_class(top, name, classes.get(name, {}), classes, files, "")
    return classes


def _read_class(
    el: ET.Element, name: str, inherited: dict[str, dict[str, tuple[str, str]]],
    classes: Classes, files: Files, path: str,
) -> None:
    where = f"{path}<default class={name!r}>"
    if name in classes and inherited is not classes[name]:
        raise ModelError("duplicate default class", file=files.of(el), element=where, value=name)
    values = {tag: dict(attrs) for tag, attrs in inherited.items()}
    for child in el:
        if child.tag == "default":
            continue
        src = f"{where}/<{child.tag}>"
        attrs = values.setdefault(_key(child.tag), {})
        attrs.update({k: (v, src) for k, v in child.attrib.items()})
    classes[name] = values
    for child in el.findall("default"):
        sub = child.get("class")
        if sub is None:
            raise ModelError("a nested <default> needs a class", file=files.of(child),
                             element=f"{where}/<default>")
        _read_class(child, sub, values, classes, files, f"{where}/")


def resolve(
    el: ET.Element, cls: str, classes: Classes, files: Files, where: str
) -> Attrs:
    """The attributes of ``el`` with its default class applied."""
    own = el.get("class")
    name = own if own is not None else cls
    file = files.of(el)
    if name not in classes:
        raise ModelError(
            f"class={name!r} names no <default class>", file=file, element=where, value=name
        )
    base = classes[name].get(_key(el.tag), {})
    values = {**{k: v for k, (v, _) in base.items()}, **el.attrib}
    values.pop("class", None)
    origin = {k: src for k, (_, src) in base.items() if k not in el.attrib}
    return Attrs(file, where, el.tag, values, origin)


def _key(tag: str) -> str:
    if tag in ("spatial", "fixed"):
        return "tendon"  # one tendon default per class
    return "actuator" if tag in ACTUATORS else tag
