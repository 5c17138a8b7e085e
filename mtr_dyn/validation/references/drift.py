"""The drift report of ``references verify``: what moved, in which engine, by how much
and where (the worst dof pair, or the body whose inertial parameters changed).

Three kinds of change are told apart (:class:`Drift` ``kind``):

* ``model_file``: the model file's sha256 differs from the one frozen; the body whose
  mass, com or inertia changed is named (per-body table of the new model against the
  one frozen), and each quantity that moved with it;
* ``engine``: same model file, an engine's output moved (an engine upgrade);
* ``ours``: same model file, our own output moved.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

KINDS: tuple[str, ...] = ("model_file", "engine", "ours")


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
            "errors": list(self.errors),
        }

    def text(self) -> str:
        lines = []
        for robot in self.robots:
            mine = [d for d in self.drifts if d.robot == robot]
            tol = self.tolerances.get(robot, {})
            note = ""
            if tol.get("reason"):
                note = f" (tolerances of the file: {json.dumps(tol['values'])}: {tol['reason']})"
            lines.append(f"{'FAIL' if mine else 'ok':4s} {robot}{note}")
            lines += [f"     {d}" for d in mine]
        lines += [f"FAIL {e}" for e in self.errors]
        status = ("unchanged", "changed", "bad input")[self.exit_code]
        lines.append(f"# {len(self.robots)} reference files verified: {status}")
        return "\n".join(lines)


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
    "KINDS",
    "Drift",
    "DriftReport",
    "body_changes",
    "relative_error",
    "worst_place",
]
