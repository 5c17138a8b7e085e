"""MJCF model composition: ``<replicate>`` and ``<attach>`` expanded in the tree as
MuJoCo 4.0.1 expands them (attach: see :func:`expand_attachments`).

``<replicate count="n" offset="x y z" euler="a b c" sep="s">`` becomes ``n`` copies
of its children, copy ``k`` (0-based) in a ``<frame>`` turned by ``R_k = E(k euler)``
(``E`` the rotation of Euler angles in ``<compiler angle eulerseq>``) at
``p_k = Σ_{i<k} R_i offset``; measured: ``R_k`` is not ``R_1^k`` when several axes
turn. Every name in copy ``k``
gets the suffix ``sep`` + ``k`` zero-padded to the digits of ``n`` (``b-0`` or
``b00``..``b11``); nested replicates append the inner suffix first (``c10`` is inner
copy 1 of outer copy 0). Unnamed elements stay unnamed. Measured against MuJoCo's
compile (names, ``body_pos``, ``body_quat``).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import numpy as np

from mtr_dyn.errors import ModelError
from mtr_dyn.io.mjcf.defaults import DEFAULT_CLASS, Classes, Files, expand_includes, read_defaults
from mtr_dyn.io.mjcf.frames import Attrs, Compiler, orientation
from mtr_dyn.io.mjcf.xml_text import parse_mjcf_xml
from mtr_dyn.io.urdf import decode_xml, read_urdf_bytes

__all__ = ["MAX_REPLICATED", "REPLICATE_ATTRIBUTES", "expand_attachments", "expand_replicates"]

REPLICATE_ATTRIBUTES = frozenset(("count", "offset", "euler", "sep"))
#: Elements replicates may create in all: a bound on ``count`` products (10⁹ copies of
#: a body would exhaust memory); a million is far past any model's size.
MAX_REPLICATED = 1_000_000


def expand_replicates(root: ET.Element, files: Files, compiler: Compiler) -> None:
    """Replace every ``<replicate>`` below ``root`` by its copies, in place (see the
    module docstring); innermost first, so that suffixes nest as MuJoCo's do."""
    reps = [e for e in root.iter() if e.tag == "replicate"]
    if not reps:
        return
    parent_of = {id(c): p for p in root.iter() for c in p}
    made = 0
    for rep in reversed(reps):  # a descendant follows its ancestor in document order
        parent = parent_of[id(rep)]
        count = rep.get("count", "")
        size = sum(1 for _ in rep.iter())  # a copy: a frame and the children's subtrees
        made += size * int(count) if count.strip().isdigit() else 0  # else _copies says why
        if made > MAX_REPLICATED:  # refused before anything is copied
            raise ModelError(f"replicates expand past {MAX_REPLICATED} elements",
                             file=files.of(rep), element="<replicate>", value=count)
        copies = _copies(rep, files, compiler)
        k = list(parent).index(rep)
        parent[k:k + 1] = copies


def _copies(rep: ET.Element, files: Files, compiler: Compiler) -> list[ET.Element]:
    file = files.of(rep)
    a = Attrs(file, "<replicate>", "replicate", dict(rep.attrib), {})
    for attr in rep.attrib:
        if attr not in REPLICATE_ATTRIBUTES:
            raise a.error(f"<replicate> has no attribute {attr!r} (its attributes are: "
                          f"{', '.join(sorted(REPLICATE_ATTRIBUTES))})", attr, rep.get(attr))
    text = rep.get("count")
    if text is None:
        raise a.error("required attribute missing: 'count'")
    count = a.scalar("count", None)
    if count != int(count) or count < 0:
        raise a.error(f"count={text!r}: expected an integer >= 0", "count", text)
    n = int(count)
    if n > MAX_REPLICATED:
        raise a.error(f"count={text!r} is over {MAX_REPLICATED}", "count", text)
    offset = a.floats("offset", 3, [0, 0, 0])
    euler = a.floats("euler", 3, [0, 0, 0])
    sep, width = rep.get("sep", ""), len(str(n))
    out, p = [], np.zeros(3)
    for k in range(n):
        # MuJoCo turns copy k by the euler angles times k (not the k-th power of one
        # step's rotation: the two differ when several axes turn), and steps by offset
        # turned as the previous copy
        turn = Attrs(file, "<replicate>", "replicate",
                     {"euler": " ".join(repr(float(k * v)) for v in euler)}, {})
        R = orientation(turn, compiler)
        frame = ET.Element("frame", {
            "pos": " ".join(repr(float(v)) for v in p),
            "xyaxes": " ".join(repr(float(v)) for v in (*R[:, 0], *R[:, 1]))})
        files.mark(frame, file)
        suffix = f"{sep}{k:0{width}d}"
        frame.extend(_copy(child, suffix, files) for child in rep)
        out.append(frame)
        p = p + R @ offset
    return out


def _copy(el: ET.Element, suffix: str, files: Files) -> ET.Element:
    """A deep copy of ``el`` with ``suffix`` on every name, each copy remembering its
    original's file (iterative: a subtree may be deep)."""
    def clone(e: ET.Element) -> ET.Element:
        attrs = dict(e.attrib)
        if attrs.get("name"):
            attrs["name"] += suffix
        c = ET.Element(e.tag, attrs)
        c.text, c.tail = e.text, e.tail
        files.mark(c, files.of(e))
        return c

    return _copy_tree(el, clone)


def _copy_tree(el: ET.Element, clone: Callable[[ET.Element], ET.Element]) -> ET.Element:
    """``clone`` of ``el`` with the clones of its descendants in the same tree shape
    (iterative: a subtree may be nested deeper than Python's recursion limit)."""
    top = clone(el)
    stack = [(el, top)]
    while stack:
        src, dst = stack.pop()
        for child in src:
            c = clone(child)
            dst.append(c)
            stack.append((child, c))
    return top


#: Compiler settings that change how a file's numbers read: an attached model must
#: share the host's (one compiler reads the expanded tree).
_COMPILER_KEYS = ("angle", "eulerseq", "autolimits", "inertiafromgeom", "inertiagrouprange",
                  "balanceinertia", "settotalmass", "boundmass", "boundinertia", "alignfree")
_NAMED = frozenset(("body", "joint", "freejoint", "geom", "site", "frame", "camera", "light"))


def expand_attachments(root: ET.Element, folder: Path | None, files: Files) -> Classes:
    """Replace every ``<attach model="m" body="b" prefix="p"/>`` by a copy of body ``b``
    of the model ``<asset><model name="m" file="...">`` names, as MuJoCo 4.0.1 attaches
    it (measured): the body keeps its own pose, placed in the attach's parent; every
    name in the copy gets the prefix; the child's default classes apply to the copy
    and the host's do not. Returns the child's classes (named ``m/<class>``) for the
    reader to add to its own.

    Refused, with the reason: an attached model whose compiler reads numbers
    differently from the host's (angle units, Euler sequence, ...), ``frame=``
    attachments, mesh geoms and actuator armature in the copy.
    """
    attaches = [e for w in root.findall("worldbody") for e in w.iter() if e.tag == "attach"]
    if not attaches:
        return {}
    if folder is None:
        raise ModelError("<attach> needs a model folder (load the file with load_mjcf)",
                         file=files.main, element="<attach>", value=attaches[0].get("model"))
    models = {m.get("name"): m for a in root.findall("asset") for m in a.findall("model")}
    parent_of = {id(c): p for w in root.findall("worldbody") for p in w.iter() for c in p}
    host = _compiler_values(root)
    classes: Classes = {}
    loaded: dict[str, tuple[ET.Element, Files]] = {}
    for el in attaches:
        file, where = files.of(el), f"<attach model={el.get('model')!r}>"
        for attr in el.attrib:
            if attr not in ("model", "body", "prefix"):
                raise ModelError(f"<attach {attr}=...> is not supported (model, body and "
                                 "prefix are)", file=file, element=where, value=el.get(attr))
        name, body = el.get("model"), el.get("body")
        if name not in models:
            raise ModelError(f"model={name!r} names no <asset><model>", file=file,
                             element=where, value=name)
        if not body:
            raise ModelError("missing required attribute 'body'", file=file, element=where)
        if name not in loaded:
            loaded[name] = _load_child(models[name], folder, files, host)
            classes.update({f"{name}/{c}": v for c, v in read_defaults(*loaded[name]).items()})
        child_root, child_files = loaded[name]
        copy = _attached(child_root, child_files, files, name, body, el.get("prefix", ""),
                         where, file)
        parent = parent_of[id(el)]
        k = list(parent).index(el)
        parent[k:k + 1] = [copy]
    return classes


def _compiler_values(root: ET.Element) -> dict[str, str]:
    out: dict[str, str] = {}
    for c in root.findall("compiler"):
        out.update({k: v for k, v in c.attrib.items() if k in _COMPILER_KEYS})
    return out


def _load_child(model: ET.Element, folder: Path, files: Files, host: dict[str, str]
                ) -> tuple[ET.Element, Files]:
    file, name = files.of(model), model.get("file")
    where = f"<model name={model.get('name')!r}>"
    if not name:
        raise ModelError("missing required attribute 'file'", file=file, element=where)
    target = (folder / name).resolve()
    if not target.is_file() or target.parts[:2] in (("/", "proc"), ("/", "sys"), ("/", "dev")):
        raise ModelError(f"file={name!r} is not a regular model file ({str(target)!r})",
                         file=file, element=where, value=name)
    key = str(target)
    root = parse_mjcf_xml(decode_xml(read_urdf_bytes(target), key), key)
    child = Files(key)
    child.mark(root, key)
    child.included.add(key)
    expand_includes(root, target.parent, child)
    theirs = _compiler_values(root)
    for k in sorted(set(host) | set(theirs)):
        if host.get(k) != theirs.get(k):
            raise ModelError(f"the attached model's <compiler {k}={theirs.get(k)!r}> differs "
                             f"from the host's ({host.get(k)!r}): not supported (one compiler "
                             "reads the expanded model)", file=key, element="<compiler>",
                             value=theirs.get(k))
    return root, child


def _attached(child_root: ET.Element, child_files: Files, files: Files, model: str,
              body: str, prefix: str, where: str, file: str) -> ET.Element:
    """The copy of ``body`` of the child, prefixed, its classes renamed ``model/...``."""
    stack = [(w, DEFAULT_CLASS) for w in child_root.findall("worldbody")]
    found = None
    while stack and found is None:
        el, cls = stack.pop()
        for c in el:
            if c.tag == "body" and c.get("name") == body:
                if el.tag == "frame":
                    raise ModelError(f"body {body!r} sits in a <frame> of the attached model: "
                                     "not supported", file=file, element=where, value=body)
                found = (c, cls)
                break
            if c.tag in ("body", "frame"):
                stack.append((c, c.get("childclass", cls)))
    if found is None:
        raise ModelError(f"the attached model has no body {body!r}", file=file,
                         element=where, value=body)
    src, cls = found
    for e in src.iter():
        if e.tag == "geom" and (e.get("mesh") or e.get("type") == "mesh"):
            raise ModelError("mesh geoms in an attached body are not supported", file=file,
                             element=where, value=e.get("mesh"))
    for section in child_root.findall("actuator"):
        for act in section:
            if act.get("armature") is not None:
                raise ModelError("actuator armature in an attached model is not supported",
                                 file=child_files.main, element=f"<{act.tag}>",
                                 value=act.get("armature"))

    def clone(e: ET.Element) -> ET.Element:
        attrs = dict(e.attrib)
        if e.tag in _NAMED and attrs.get("name"):
            attrs["name"] = prefix + attrs["name"]
        for key in ("class", "childclass"):
            if key in attrs:
                attrs[key] = f"{model}/{attrs[key]}"
        c = ET.Element(e.tag, attrs)
        files.mark(c, child_files.of(e))
        return c

    top = _copy_tree(src, clone)
    if "childclass" not in top.attrib:  # the class the body's elements take in the child
        top.set("childclass", f"{model}/{cls}")
    return top
