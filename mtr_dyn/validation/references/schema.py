"""The structure of a reference file (``references/<robot>.json``), checked by hand.

:func:`validate_reference` checks a parsed document key by key: types, the keys that
must be there, the shapes of the stored arrays against ``layout`` (``nq``, ``nv`` and
the number of Jacobian links), finiteness, and that the file is named after the robot
it stores. Each failure is a :class:`ReferenceFileError` that names the file, the key
path (``values.pinocchio.mass_matrix``) and what was expected.

Two kinds of failure, because ``references verify`` gives them different exit codes:

* :class:`NotAReferenceError`: the file is not a reference file at all (not JSON, not
  a JSON object, or without ``"format": 1``): bad input, exit 2;
* :class:`ReferenceFileError`: a reference file whose content is damaged or does not
  match its robot: exit 1, like a moved value.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mtr_dyn.engines.base import ENGINES
from mtr_dyn.errors import MtrDynError

FORMAT = 1
#: The formats of the files of any model (``references update --urdf/--mjcf``): 2,
#: before the dynamics hash, and 3 (:mod:`.user`).
USER_FORMATS: tuple[int, ...] = (2, 3)
#: Quantities frozen per state (the cheap-to-store core; the rest derive from them).
REF_QUANTITIES: tuple[str, ...] = ("mass_matrix", "bias_forces", "gravity", "jacobian")
#: The engines whose values are frozen (their records' ``frozen_reference``).
REF_ENGINES: tuple[str, ...] = tuple(rec.name for rec in ENGINES if rec.frozen_reference)
#: Rows of one link's Jacobian: linear then angular velocity.
JACOBIAN_ROWS_PER_LINK = 6
_SHA256 = re.compile(r"[0-9a-f]{64}")


class ReferenceFileError(MtrDynError):
    """A reference file is missing, unreadable or does not match its robot.

    ``file`` and ``key`` (a dotted path such as ``values.pinocchio.gravity``) are
    attributes as well as the start of the message.
    """

    def __init__(self, message: str, *, file: str | Path | None = None, key: str = "") -> None:
        where = ": ".join(str(p) for p in (file, key) if p)
        super().__init__(f"{where}: {message}" if where else message)
        self.file = None if file is None else str(file)
        self.key = key
        self.reason = message


class NotAReferenceError(ReferenceFileError):
    """The file is not a reference file at all (not JSON, not an object, no format 1)."""


def _kind(value: Any) -> str:
    """JSON's name for a value's type, for messages."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


class _Checker:
    """Checks of one file: each raises a ReferenceFileError naming the file and key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, key: str, message: str) -> ReferenceFileError:
        return ReferenceFileError(message, file=self.path, key=key)

    def obj(self, parent: dict[str, Any], key: str, prefix: str = "") -> dict[str, Any]:
        return self.typed(parent, key, dict, "an object", prefix)

    def typed(
        self, parent: dict[str, Any], key: str, types: Any, what: str, prefix: str = ""
    ) -> Any:
        """``parent[key]``, which must exist and be an instance of ``types`` (no bool
        where a number is asked for: JSON's true is not 1)."""
        full = f"{prefix}.{key}" if prefix else key
        if key not in parent:
            raise self.fail(full, f"missing; expected {what}")
        value = parent[key]
        is_bool = isinstance(value, bool)
        if not isinstance(value, types) or (is_bool and bool not in _as_tuple(types)):
            raise self.fail(full, f"is {_kind(value)}, expected {what}")
        return value

    def names(self, parent: dict[str, Any], key: str, prefix: str, n: int | None = None) -> list:
        full = f"{prefix}.{key}"
        value = self.typed(parent, key, list, "a list of names", prefix)
        bad = [i for i, x in enumerate(value) if not isinstance(x, str) or not x]
        if bad:
            raise self.fail(f"{full}[{bad[0]}]", f"is {value[bad[0]]!r}, expected a name")
        if n is not None and len(value) != n:
            raise self.fail(full, f"has {len(value)} names, expected {n}")
        return value

    def array(self, value: Any, key: str, shape: Sequence[int | None]) -> np.ndarray:
        """``value`` as a finite float array of ``shape`` (None: any length >= 1)."""
        expected = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
        if not isinstance(value, list):
            raise self.fail(key, f"is {_kind(value)}, expected an array of shape {expected}")
        try:
            arr = np.asarray(value)
        except ValueError:  # ragged nesting
            raise self.fail(key, f"rows of unequal length; expected shape {expected}") from None
        # numpy would read True as 1.0 and "1" as a string: the leaves must be JSON numbers.
        leaf_types = set(map(type, np.asarray(value, dtype=object).ravel()))
        odd = sorted(t.__name__ for t in leaf_types - {int, float})
        if odd:
            raise self.fail(key, f"holds {', '.join(odd)} entries, expected numbers")
        ok = arr.ndim == len(shape) and all(
            (s is None and a >= 1) or a == s for a, s in zip(arr.shape, shape, strict=False)
        )
        if not ok:
            raise self.fail(key, f"has shape {arr.shape}, expected {expected}")
        try:
            arr = arr.astype(float)
        except OverflowError:  # a JSON integer beyond float's range
            raise self.fail(key, "holds an integer beyond float range") from None
        if not np.all(np.isfinite(arr)):
            index = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
            raise self.fail(
                key, f"entry {list(index)} is {float(arr[index])}, expected a finite number"
            )
        return arr


def _as_tuple(types: Any) -> tuple:
    return types if isinstance(types, tuple) else (types,)


def check_marker(doc: Any, path: Path) -> dict[str, Any]:
    """The document, if it is a reference file of this format; else NotAReferenceError."""
    if not isinstance(doc, dict):
        raise NotAReferenceError(
            f"the top level is {_kind(doc)}, expected an object with \"format\": {FORMAT}: "
            "not a reference file",
            file=path,
        )
    if doc.get("format") != FORMAT:
        got = "missing" if "format" not in doc else f"is {doc['format']!r}"
        raise NotAReferenceError(
            f"{got}, expected {FORMAT}: not a reference file this version reads",
            file=path,
            key="format",
        )
    return doc


def _check_provenance(c: _Checker, doc: dict[str, Any]) -> None:
    prov = c.obj(doc, "provenance")
    versions = c.obj(prov, "versions", "provenance")
    for k, v in versions.items():
        if not isinstance(v, str):
            raise c.fail(f"provenance.versions.{k}", f"is {_kind(v)}, expected a string")
    c.typed(prov, "urdf_file", str, "a path", "provenance")
    sha = c.typed(prov, "urdf_sha256", str, "a sha256 (64 hex digits)", "provenance")
    if not _SHA256.fullmatch(sha):
        raise c.fail("provenance.urdf_sha256", f"is {sha[:80]!r}, expected 64 hex digits")
    srdf = c.typed(prov, "srdf_file", (str, type(None)), "a path or null", "provenance")
    want = "a sha256 (64 hex digits)" if srdf else "null (there is no srdf_file)"
    srdf_sha = c.typed(prov, "srdf_sha256", (str, type(None)), want, "provenance")
    if (srdf is None) != (srdf_sha is None) or (srdf_sha and not _SHA256.fullmatch(srdf_sha)):
        raise c.fail("provenance.srdf_sha256", f"is {srdf_sha!r}, expected {want}")
    for key in ("seed", "robot_seed"):
        c.typed(prov, key, int, "an integer", "provenance")
    for key in ("date", "command"):
        c.typed(prov, key, str, "a string", "provenance")


def _check_layout(c: _Checker, doc: dict[str, Any]) -> dict[str, Any]:
    lay = c.obj(doc, "layout")
    for key in ("floating_base", "use_srdf_armature"):
        c.typed(lay, key, bool, "true or false", "layout")
    for key in ("nq", "nv"):
        if c.typed(lay, key, int, "a non-negative integer", "layout") < 0:
            raise c.fail(f"layout.{key}", f"is {lay[key]}, expected a non-negative integer")
    if lay["nq"] < lay["nv"]:
        raise c.fail("layout.nq", f"is {lay['nq']} < nv = {lay['nv']}, expected nq >= nv")
    c.names(lay, "joint_names", "layout")
    c.names(lay, "dof_names", "layout", lay["nv"])
    c.names(lay, "jacobian_links", "layout")
    c.typed(lay, "jacobian_rows", str, "a string", "layout")
    return lay


def _check_arrays(c: _Checker, doc: dict[str, Any], lay: dict[str, Any]) -> None:
    nq, nv = lay["nq"], lay["nv"]
    states = c.obj(doc, "states")
    q = c.array(c.typed(states, "q", list, "an array", "states"), "states.q", (None, nq))
    n = q.shape[0]
    c.array(states["v"] if "v" in states else None, "states.v", (n, nv))
    rows = JACOBIAN_ROWS_PER_LINK * len(lay["jacobian_links"])
    shapes = {
        "mass_matrix": (n, nv, nv),
        "bias_forces": (n, nv),
        "gravity": (n, nv),
        "jacobian": (n, rows, nv),
    }
    values = c.obj(doc, "values")
    extra = sorted(set(values) - set(REF_ENGINES))
    if extra:
        raise c.fail(f"values.{extra[0]}", f"unexpected engine; expected {', '.join(REF_ENGINES)}")
    for engine in REF_ENGINES:
        by_q = c.obj(values, engine, "values")
        extra = sorted(set(by_q) - set(REF_QUANTITIES))
        if extra:
            raise c.fail(
                f"values.{engine}.{extra[0]}",
                f"unexpected quantity; expected {', '.join(REF_QUANTITIES)}",
            )
        for quantity in REF_QUANTITIES:
            key = f"values.{engine}.{quantity}"
            if quantity not in by_q:
                raise c.fail(key, f"missing; expected an array of shape {shapes[quantity]}")
            c.array(by_q[quantity], key, shapes[quantity])


def load_json(path: str | Path) -> dict[str, Any]:
    """A reference file's JSON object, any format (NotAReferenceError: not an object)."""
    doc = parse_json(path)
    if not isinstance(doc, dict):
        raise NotAReferenceError("the top level is not an object: not a reference file",
                                 file=path)
    if doc.get("format") not in (FORMAT, *USER_FORMATS):
        raise NotAReferenceError(
            f"format is {doc.get('format')!r}, expected {FORMAT}, 2 or 3: not a reference "
            "file",
            file=path, key="format")
    return doc


def parse_json(path: str | Path) -> Any:
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except OSError as exc:
        raise ReferenceFileError(f"cannot read the file: {exc.strerror or exc}", file=p) from exc
    except UnicodeDecodeError as exc:
        raise NotAReferenceError(
            f"not UTF-8 text (byte {exc.start}): not a reference file", file=p
        ) from None
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise NotAReferenceError(
            f"not JSON ({exc.msg} at line {exc.lineno}, column {exc.colno}): "
            "not a reference file",
            file=p,
        ) from None
    except RecursionError:
        raise NotAReferenceError(
            "not JSON (nested too deeply): not a reference file", file=p
        ) from None
    return doc


def validate_reference(doc: Any, path: str | Path) -> dict[str, Any]:
    """Check the whole structure of a parsed reference file; returns it unchanged.

    Raises:
        NotAReferenceError: not an object with ``"format": 1``.
        ReferenceFileError: any other key missing, of the wrong type or shape, a
            non-finite number, or a file not named ``<robot>.json``.
    """
    p = Path(path)
    c = _Checker(p)
    check_marker(doc, p)
    robot = c.typed(doc, "robot", str, "the robot's name")
    if not robot:
        raise c.fail("robot", "is empty, expected the robot's name")
    expected = f"{robot.replace('/', '_')}.json"
    if p.name != expected:
        raise c.fail(
            "robot",
            f"is {robot!r}, but the file is named {p.name}: expected a file {expected} "
            f"(or the robot {p.stem!r})",
        )
    _check_provenance(c, doc)
    lay = _check_layout(c, doc)
    _check_arrays(c, doc, lay)
    return doc


def check_layout_matches(
    path: str | Path, lay: dict[str, Any], robot: Any, links: Sequence[str]
) -> list[str]:
    """The stored layout against the robot built from the stored URDF.

    Counts that fix the arrays' shapes (nq, nv, Jacobian links) must match: a
    ReferenceFileError otherwise. Differing names are returned as problems (the values
    are still compared, and will show what moved).
    """
    how = "with a floating base" if lay["floating_base"] else "with a fixed base"
    counts = {"nq": robot.nq, "nv": robot.nv, "jacobian_links": len(links)}
    for key, value in counts.items():
        stored = len(lay[key]) if key == "jacobian_links" else lay[key]
        if stored != value:
            raise ReferenceFileError(
                f"the file stores {stored}{' links' if key == 'jacobian_links' else ''}, "
                f"the robot built from its URDF {how} has {value}",
                file=path,
                key=f"layout.{key}",
            )
    problems = []
    for key, value in (
        ("joint_names", list(robot.joint_names)),
        ("dof_names", list(robot.dof_names)),
        ("jacobian_links", list(links)),
    ):
        if lay[key] != value:
            problems.append(
                f"{path}: layout.{key}: the file stores {short_repr(lay[key])}, the robot "
                f"built from its URDF has {short_repr(value)}"
            )
    return problems


def short_repr(value: Any, limit: int = 200) -> str:
    """``repr(value)``, cut to ``limit`` characters with "..." (a long list in a message)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


__all__ = [
    "FORMAT",
    "REF_ENGINES",
    "REF_QUANTITIES",
    "USER_FORMATS",
    "NotAReferenceError",
    "ReferenceFileError",
    "check_layout_matches",
    "check_marker",
    "load_json",
    "validate_reference",
]
