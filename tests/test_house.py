"""The house: the package's import graph read from its source (ast), imports inside
functions included. No circle between modules, no import up the floors, no private name
taken from another module.

The floors, bottom to top (a room may import its own folder and the rooms it lists):

    errors, atomic
    model
    compiled                 (the one layout per robot, the numba kernels, B = 1 entries)
    io | kinematics          (siblings: neither imports the other)
    dynamics
    engines
    validation
    report, formats, check_api, compare_api, references     (the faces)
    cli, pytest_plugin, __main__               (the faces that run the others)
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

import mtr_dyn

PACKAGE = Path(mtr_dyn.__file__).resolve().parent

_BOTTOM = {"errors", "atomic"}
_MODEL = _BOTTOM | {"model"}
_COMPILED = _MODEL | {"compiled"}
_FORMULAS = _COMPILED | {"io", "kinematics"}
_FACES = {"report", "formats", "check_api", "compare_api", "references"}
#: Room -> the rooms it may import besides itself. A room is a top-level folder of the
#: package, or a module directly in it.
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "atomic": {"errors"},
    "model": _BOTTOM,
    "compiled": _MODEL,
    "io": _MODEL,
    "kinematics": _COMPILED,
    "dynamics": _FORMULAS,
    "engines": _FORMULAS | {"dynamics"},
    "validation": _FORMULAS | {"dynamics", "engines"},
    "report": _FORMULAS | {"dynamics", "engines", "validation"},
    "formats": _FORMULAS | {"dynamics", "engines", "validation"},
    "check_api": _FORMULAS | {"dynamics", "engines", "validation", "formats"},
    "compare_api": _FORMULAS | {"dynamics", "engines", "validation"},
    "references": _FORMULAS | {"dynamics", "engines", "validation"},
    "cli": _FORMULAS | {"dynamics", "engines", "validation"} | _FACES,
    "pytest_plugin": _FORMULAS | {"dynamics", "engines", "validation"} | _FACES,
    "__main__": {"cli"},
}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()
PACKAGES = {m for m, p in MODULES.items() if p.name == "__init__.py"}


def _imports(module: str) -> Iterator[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for every import of ``module``."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, [], node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([node.module] if node.module else []))
            names = [a.name for a in node.names]
            for name in names:  # `from pkg import module` imports the module
                if f"{base}.{name}" in MODULES:
                    yield f"{base}.{name}", [], node.lineno
            yield base, names, node.lineno


def _edges() -> dict[str, set[str]]:
    """module -> the package modules it imports (a package's __init__ re-exports, so an
    import of a package is no tie to the modules inside it)."""
    edges: dict[str, set[str]] = {m: set() for m in MODULES}
    for m in MODULES:
        for target, _, _ in _imports(m):
            if target in MODULES and target != m and target not in PACKAGES:
                edges[m].add(target)
    return edges


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else parts[0]


def _circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_the_graph_is_read() -> None:
    # The checks below are only worth something if the reader sees the imports.
    edges = _edges()
    assert len(MODULES) > 50
    assert "mtr_dyn.model.robot" in edges["mtr_dyn.dynamics.euler_lagrange"]
    assert sum(map(len, edges.values())) > 200


def test_no_circle_of_imports() -> None:
    assert _circles(_edges()) == []


def test_a_circle_is_seen() -> None:
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _circles(edges) == [["a", "b", "c"]]


def test_every_room_is_on_a_floor() -> None:
    rooms = {_room(m) for m in MODULES if m != "mtr_dyn"}
    assert rooms - set(ALLOWED) == set(), "a new room needs its floor in ALLOWED"


def test_no_import_up_the_floors() -> None:
    upward = []
    for m in MODULES:
        if m == "mtr_dyn":  # the package's face re-exports every floor
            continue
        for target, _, line in _imports(m):
            if not target.startswith("mtr_dyn.") or target not in MODULES:
                continue
            a, b = _room(m), _room(target)
            if a != b and b not in ALLOWED[a]:
                upward.append(f"{MODULES[m].relative_to(PACKAGE)}:{line} imports {target}")
    assert upward == []


@pytest.mark.parametrize("module", sorted(m for m in MODULES if m != "mtr_dyn"))
def test_no_private_name_from_another_module(module: str) -> None:
    """A name another module needs is public in its module (the issue asks this across
    folders; it holds across modules)."""
    taken = []
    for target, names, line in _imports(module):
        if not target.startswith("mtr_dyn") or target not in MODULES or target == module:
            continue
        taken += [
            f"line {line}: {n} from {target}"
            for n in names
            if n.startswith("_") and not n.startswith("__")
        ]
    assert taken == [], "make the name public in its module"


def test_at_most_ten_modules_loose_in_the_package() -> None:
    loose = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(loose) <= 10, loose


def test_engine_names_are_listed_in_one_file_outside_engines() -> None:
    """Outside ``engines/``, each engine's name is a literal of at most one file (the
    loaders' table of ``validation/loading/engines.py``); everything else reads the
    registry. MJCF's root element is named ``mujoco``: the format's tag, kept once in
    ``io/mjcf/schema.py``."""
    from mtr_dyn.engines.base import ENGINE_NAMES

    allowed_tag = PACKAGE / "io" / "mjcf" / "schema.py"
    files: dict[str, set[str]] = {name: set() for name in ENGINE_NAMES}
    for path in MODULES.values():
        if "engines" in path.relative_to(PACKAGE).parts or path == allowed_tag:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and node.value in files:
                files[node.value].add(str(path.relative_to(PACKAGE)))
    assert {name: sorted(f) for name, f in files.items() if len(f) > 1} == {}
    assert files["pinocchio"], "the scan sees the loaders' table"
