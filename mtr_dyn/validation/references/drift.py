"""The drift report of ``references verify``: what moved, in which engine, by how much
and where (the worst dof pair, or the model element that changed).

Four kinds of change are told apart (:class:`Drift` ``kind``):

* ``model_file``: the model's dynamics changed (format 3: its dynamics sha256; format
  2: the model file's sha256): one drift per changed element (joint origin, axis,
  limits, armature, damping; body mass, com, inertia), one per model or included file
  whose bytes changed, then each quantity that moved with them;
* ``engine``: same model, an engine's output moved;
* ``ours``: same model, our own output moved;
* ``reference_file``: the file contradicts itself, its model or the installed
  engines (``where`` is the key: ``values.mtr_dyn``, ``layout.dof_names``, ...).

The text groups near-identical drifts of one quantity across engines into one line
(:func:`grouped_lines`); the JSON keeps one drift per engine.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

KINDS: tuple[str, ...] = ("model_file", "engine", "ours", "reference_file")
#: Two engines' drifts of one quantity are one line when their sizes agree to this
#: relative amount: on one model the engines agree to ~1e-10, so an edit of the model
#: moves each by the same amount to many digits, while 1 % still parts two causes.
GROUP_RTOL = 1e-2


@dataclass(frozen=True)
class Drift:
    """One change found by verify (see the module docstring for ``kind``)."""

    robot: str
    kind: str
    engine: str | None
    quantity: str | None
    max_rel: float | None
    where: str | None
    detail: str

    def __str__(self) -> str:
        who = f" [{self.engine}]" if self.engine else ""
        what = f" {self.quantity}" if self.quantity else ""
        by = f" moved by {self.max_rel:.3e} relative" if self.max_rel is not None else ""
        at = f" at {self.where}" if self.where else ""
        return f"{self.robot}: {self.kind}{who}{what}{by}{at}: {self.detail}"


@dataclass
class DriftReport:
    """Every file verified: drifts, bad input, the tolerances applied per robot."""

    drifts: list[Drift] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    robots: list[str] = field(default_factory=list)
    tolerances: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: Exit codes of built-in (format 1) reference files verified on the way.
    builtin_codes: list[int] = field(default_factory=list)
    #: Per robot, the model differences (``Difference.to_json()``, frozen -> now).
    differences: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    #: Per robot, what is true but no drift (bytes changed, dynamics not; format 2).
    notes: dict[str, list[str]] = field(default_factory=dict)
    #: Per built-in (format 1) robot, the lines its own verification printed.
    builtin_lines: dict[str, list[str]] = field(default_factory=dict)

    @property
    def exit_code(self) -> int:
        """0 unchanged, 1 changed, 2 bad input (the worst wins)."""
        if self.errors or 2 in self.builtin_codes:
            return 2
        return 1 if self.drifts or 1 in self.builtin_codes else 0

    def to_json(self) -> dict[str, Any]:
        return {
            "exit_code": self.exit_code,
            "status": ("unchanged", "changed", "bad input")[self.exit_code],
            "robots": list(self.robots),
            "tolerances": self.tolerances,
            "drifts": [asdict(d) for d in self.drifts],
            "differences": {r: list(d) for r, d in self.differences.items()},
            "notes": {r: list(n) for r, n in self.notes.items()},
            "errors": list(self.errors),
        }

    def text(self) -> str:
        lines = []
        for robot in self.robots:
            if robot in self.builtin_lines:  # a format-1 file: its own verdict and lines
                lines += self.builtin_lines[robot]
                continue
            mine = [d for d in self.drifts if d.robot == robot]
            tol = self.tolerances.get(robot, {})
            note = ""
            if tol.get("reason"):
                note = f" (tolerances of the file: {json.dumps(tol['values'])}: {tol['reason']})"
            lines.append(f"{'FAIL' if mine else 'ok':4s} {robot}{note}")
            lines += [f"     note: {n}" for n in self.notes.get(robot, [])]
            lines += [f"     {line}" for line in grouped_lines(mine)]
        lines += [f"FAIL {e}" for e in self.errors]
        status = ("unchanged", "changed", "bad input")[self.exit_code]
        lines.append(f"# {len(self.robots)} reference files verified: {status}")
        return "\n".join(_printable(line) for line in lines)


def _printable(line: str) -> str:
    """One line as printed: a character that is not printable (a line break in a
    robot's name read from its file) shown as its escape, so no name adds a line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in line)


def grouped_lines(drifts: Sequence[Drift]) -> list[str]:
    """One line per drift, except that drifts of one robot, kind, quantity, place and
    detail whose sizes agree within :data:`GROUP_RTOL` are one line naming every
    engine: ``"r: model_file mass_matrix moved 3.2e-03 relative in mtr_dyn, pinocchio
    (worst at j2,j2): ..."``. Order: first appearance."""
    groups: list[list[Drift]] = []
    for d in drifts:
        if d.quantity is None or d.engine is None or d.max_rel is None:
            groups.append([d])
            continue
        for g in groups:
            h = g[0]
            alike = (h.quantity is not None and h.engine is not None and h.max_rel is not None
                     and (h.robot, h.kind, h.quantity, h.where, h.detail)
                     == (d.robot, d.kind, d.quantity, d.where, d.detail)
                     and abs(h.max_rel - d.max_rel) <= GROUP_RTOL * max(h.max_rel, d.max_rel))
            if alike:
                g.append(d)
                break
        else:
            groups.append([d])
    return [_group_line(g) for g in groups]


def _group_line(group: Sequence[Drift]) -> str:
    d = group[0]
    if d.quantity is None or d.engine is None or d.max_rel is None:
        return str(d)
    engines = ", ".join(str(x.engine) for x in group)
    worst = max(x.max_rel for x in group if x.max_rel is not None)
    at = f" (worst at {d.where})" if d.where else ""
    return (f"{d.robot}: {d.kind} {d.quantity} moved {worst:.1e} relative in {engines}"
            f"{at}: {d.detail}")


# ------------------------------------------------------------------ comparisons --
def relative_error(stored: np.ndarray, now: np.ndarray) -> float:
    """Largest norm-wise relative error over states (Frobenius/2-norm per state)."""
    from mtr_dyn.validation.references.frozen import relative_error as rel

    return rel(stored, now)


def worst_place(
    quantity: str,
    stored: np.ndarray,
    now: np.ndarray,
    dof_names: Sequence[str],
    links: Sequence[str],
) -> str | None:
    """Where stored and now differ most: ``"dof_i,dof_j"`` for a matrix, the dof for a
    vector, ``"link row k,dof"`` for a stacked Jacobian."""
    a, b = np.asarray(stored, dtype=float), np.asarray(now, dtype=float)
    if a.shape != b.shape or a.size == 0:
        return None
    idx = np.unravel_index(int(np.argmax(np.abs(a - b))), a.shape)[1:]

    def name(i: int) -> str:
        return dof_names[i] if i < len(dof_names) else str(i)

    if quantity == "jacobian" and len(idx) == 2:
        row, col = idx
        link = links[row // 6] if row // 6 < len(links) else f"row {row}"
        part = ("vx", "vy", "vz", "wx", "wy", "wz")[row % 6]
        return f"{link} {part},{name(int(col))}"
    return ",".join(name(int(i)) for i in idx)


def body_changes(
    stored: Sequence[dict[str, Any]], now: Sequence[dict[str, Any]]
) -> list[tuple[str, str, float]]:
    """(body, property, relative change) of every body whose mass, com or inertia
    differs from the frozen table, largest first; a body added or removed has change
    inf."""
    old = {r["body"]: r for r in stored}
    new = {r["body"]: r for r in now}
    out = []
    for name in sorted(set(old) | set(new)):
        if name not in old or name not in new:
            out.append((name, "added" if name in new else "removed", float("inf")))
            continue
        for prop in ("mass", "com", "inertia"):
            a, b = np.asarray(old[name][prop], float), np.asarray(new[name][prop], float)
            scale = max(float(np.max(np.abs(a), initial=0.0)), 1e-300)
            if prop == "com":
                scale = max(scale, 1e-3)  # a com at the origin: judge against 1 mm
            rel = float(np.max(np.abs(a - b), initial=0.0)) / scale
            if rel > BODY_CHANGE_RTOL:
                out.append((name, prop, rel))
    return sorted(out, key=lambda t: -t[2])


#: A body parameter read from the same text is the same float; anything above this
#: relative change is an edit of the file (round-off of the parse is ~1e-16).
BODY_CHANGE_RTOL = 1e-12


__all__ = [
    "GROUP_RTOL",
    "KINDS",
    "Drift",
    "DriftReport",
    "body_changes",
    "grouped_lines",
    "relative_error",
    "worst_place",
]
