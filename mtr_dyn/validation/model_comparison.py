"""The result of comparing two models (:mod:`.model_compare` computes it): one record
per quantity, per model difference and per field not compared, the whole
:class:`ModelComparison` with its verdict, and how it reads: JSON (infinities as
strings), one line of text per item, a Markdown table. Every name read from a model
file is escaped before it reaches the terminal or a Markdown cell.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from mtr_dyn.model.diff import Difference

#: The implementation name of ours in the results.
OURS = "mtr_dyn"
EXIT_EQUIVALENT, EXIT_DIFFERENT, EXIT_BAD_INPUT = 0, 1, 2
#: Statuses, by exit code.
STATUSES = {EXIT_EQUIVALENT: "equivalent", EXIT_DIFFERENT: "different",
            EXIT_BAD_INPUT: "not compared"}

# ------------------------------------------------------------------- results --
@dataclass(frozen=True)
class QuantityResult:
    """One quantity of both models by one implementation, over the states.

    Attributes:
        name: the quantity (a name of :data:`COMPARED`).
        implementation: ``mtr_dyn`` or the engine's name.
        max_rel: the largest relative error over the states (``.compare.compare``).
        max_abs: the largest ``‖x_A − x_B‖`` (the quantity's unit).
        tolerance: what it is judged against.
        passed: within the tolerance at every state.
        state: the state of the largest relative error (0-based).
        where: the worst entry at that state, by A's dof names (``dof`` or ``dof, dof``;
            a Jacobian ``link, row, dof``); "" for a scalar or no difference.
    """

    name: str
    implementation: str
    max_rel: float
    max_abs: float
    tolerance: float
    passed: bool
    state: int
    where: str

    def to_json(self) -> dict[str, Any]:
        return {"max_rel": self.max_rel, "max_abs": self.max_abs, "tolerance": self.tolerance,
                "passed": self.passed, "state": self.state, "where": self.where}


@dataclass(frozen=True)
class DifferenceResult:
    """One model difference and how much it matters: ``consequence`` is its amount
    against the robot's scale (:func:`consequence`), significant above ``rtol``."""

    difference: Difference
    consequence: float
    significant: bool

    def to_json(self) -> dict[str, Any]:
        out = dict(self.difference.to_json())
        out["consequence"] = _json_float(self.consequence)
        out["significant"] = self.significant
        return out


@dataclass(frozen=True)
class NotCompared:
    """A difference of a field one model cannot carry as we read it (an MJCF model's
    velocity limit): listed with the reason, judged neither way."""

    difference: Difference
    reason: str

    def to_json(self) -> dict[str, Any]:
        return {**self.difference.to_json(), "reason": self.reason}


def _json_float(x: float) -> float | str:
    """inf as "inf", NaN as "nan" (JSON has neither)."""
    if math.isnan(x):
        return "nan"
    return x if math.isfinite(x) else ("inf" if x > 0 else "-inf")


def jsonable(x: Any) -> Any:
    """``x`` (dicts, lists, numbers) with every non-finite float as a string."""
    if isinstance(x, dict):
        return {k: jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, float):
        return _json_float(x)
    return x


@dataclass(frozen=True)
class ModelComparison:
    """What :func:`compare_models` found (see the module docstring).

    Attributes:
        a, b: how the two models are named (the argument as given, or the robot's name).
        exit_code: 0 equivalent, 1 different, 2 not compared (bad input).
        reason: the verdict's reason, one sentence.
        quantities: ours on both models, one per quantity of :data:`COMPARED`.
        engine: the engine also asked (None: ours only); ``engine_quantities`` its results,
            ``engine_absent`` why it gave none.
        differences: the model differences, largest consequence first.
        states, seed: how many seeded states, from which seed.
        rtol: the tolerance the user gave (None: the check's per quantity).
        tolerances: the tolerance used per quantity.
        significance_rtol: what a difference's consequence is judged against.
        size_m, mass_kg: A's scales (L and M) the differences are judged against.
        only_a, only_b: joints of one model only (an incomplete match).
        joint_map: the renames given (name in A -> name in B).
        not_compared: the differences of fields one model cannot carry as we read it
            (:data:`MJCF_UNSTATED`), with the reason; they do not decide the verdict.
        ours_absent, differences_absent: why ours gave no quantities, and why the model
            differences were not computed (an SDF side: mtr_dyn reads no SDF).
    """

    a: str
    b: str
    exit_code: int
    reason: str
    quantities: tuple[QuantityResult, ...] = ()
    engine: str | None = None
    engine_quantities: tuple[QuantityResult, ...] = ()
    engine_absent: str | None = None
    differences: tuple[DifferenceResult, ...] = ()
    states: int = 0
    seed: int = 0
    rtol: float | None = None
    tolerances: dict[str, float] = field(default_factory=dict)
    significance_rtol: float = 0.0
    size_m: float = 0.0
    mass_kg: float = 0.0
    only_a: tuple[str, ...] = ()
    only_b: tuple[str, ...] = ()
    joint_map: dict[str, str] = field(default_factory=dict)
    not_compared: tuple[NotCompared, ...] = ()
    ours_absent: str | None = None
    differences_absent: str | None = None

    @property
    def status(self) -> str:
        """"equivalent", "different" or "not compared"."""
        return STATUSES[self.exit_code]

    @property
    def equivalent(self) -> bool:
        return self.exit_code == EXIT_EQUIVALENT

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: ``quantities.<name>.max_rel`` (and where), ``differences``
        as {element, name, field, a, b, amount, unit} (+ consequence, significant),
        ``exit_code``, ``status``, ``reason``, ``states``, ``seed``, ``tolerances``;
        infinities as "inf" (JSON has none)."""
        doc: dict[str, Any] = {
            "a": self.a,
            "b": self.b,
            "status": self.status,
            "exit_code": self.exit_code,
            "reason": self.reason,
            "states": self.states,
            "seed": self.seed,
            "rtol": self.rtol,
            "tolerances": dict(self.tolerances),
            "significance": {"rtol": self.significance_rtol, "size_m": self.size_m,
                             "mass_kg": self.mass_kg},
            "joint_map": dict(self.joint_map),
            "only_a": list(self.only_a),
            "only_b": list(self.only_b),
            "quantities": {r.name: r.to_json() for r in self.quantities},
            "differences": [d.to_json() for d in self.differences],
            "not_compared": [d.to_json() for d in self.not_compared],
        }
        if self.ours_absent is not None:
            doc["quantities_not_compared"] = f"{OURS}: {self.ours_absent}"
        if self.differences_absent is not None:
            doc["differences_not_compared"] = self.differences_absent
        if self.exit_code == EXIT_BAD_INPUT:
            doc["quantities_not_compared"] = self.reason
        if self.engine is not None:
            doc["engine"] = {
                "name": self.engine,
                "absent": self.engine_absent,
                "quantities": {r.name: r.to_json() for r in self.engine_quantities},
            }
        return jsonable(doc)

    def text(self) -> str:
        """One line per difference (largest consequence first), one per quantity, then
        the verdict with its reason; names from the files escaped (one line each)."""
        return "\n".join(_text_lines(self))

    def markdown(self) -> str:
        """A Markdown summary: the verdict, a table of differences, a table of quantities."""
        return _markdown(self)



# ------------------------------------------------------------------ rendering --
def escaped(text: str) -> str:
    """``text`` with every character that is not printable shown as its escape (a line
    break in a joint's name cannot start a new line of the output)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _difference_words(d: Difference) -> str:
    return escaped(d.text())


def short_words(d: Difference) -> str:
    """``body 'l2' mass by 0.75 kg``: the element, its name and the amount, no values."""
    what = "model" if d.element == "model" else f"{d.element} {escaped(repr(d.name))}"
    by = "" if d.amount is None else f" by {d.amount:.3g} {d.unit}"
    return f"{what} {d.field}{by}"


def consequence_words(r: DifferenceResult) -> str:
    if math.isinf(r.consequence):
        return "structural"
    return f"{r.consequence:.3g} of its scale"


def _quantity_line(r: QuantityResult) -> str:
    mark = "ok     " if r.passed else "DIFFERS"
    where = f", worst at state {r.state}: {escaped(r.where)}" if r.where else ""
    return (f"{mark} {r.name:<17} {r.implementation:<8} max_rel {r.max_rel:.3g} "
            f"(tolerance {r.tolerance:g}){where}")


def _text_lines(c: ModelComparison) -> list[str]:
    lines = [f"A: {escaped(c.a)}", f"B: {escaped(c.b)}"]
    for r in c.differences:
        mark = "SIGNIFICANT" if r.significant else "below tol  "
        lines.append(f"{mark} {_difference_words(r.difference)} [{consequence_words(r)}]")
    lines += _not_compared_lines(c.not_compared)
    if c.exit_code == EXIT_BAD_INPUT:
        lines.append("quantities: not compared")
    else:
        if c.differences_absent:
            lines.append(f"differences: not compared: {escaped(c.differences_absent)}")
        if c.ours_absent:
            lines.append(f"{OURS}: not compared: {escaped(c.ours_absent)}")
        lines += [_quantity_line(r) for r in (*c.quantities, *c.engine_quantities)]
        if c.engine is not None and c.engine_absent:
            lines.append(f"{c.engine}: not compared: {escaped(c.engine_absent)}")
        lines.append(f"{c.states} states, seed {c.seed}")
    lines.append(f"{c.status.upper()}: {escaped(c.reason)}")
    return lines


def _not_compared_lines(skipped: Sequence[NotCompared]) -> list[str]:
    """One line per reason: the fields and the joints."""
    by_reason: dict[str, list[NotCompared]] = {}
    for item in skipped:
        by_reason.setdefault(item.reason, []).append(item)
    lines = []
    for reason, items in by_reason.items():
        fields = sorted({i.difference.field for i in items})
        names = ", ".join(dict.fromkeys(repr(i.difference.name) for i in items))
        lines.append(f"not compared: {'/'.join(fields)} of {escaped(names)}: {reason}")
    return lines


def markdown_cell(text: str) -> str:
    """``text`` safe in a Markdown table cell: one line, ``|`` and the characters that
    start Markdown markup escaped."""
    out = escaped(text)
    for ch in "\\`*_[]<>|#":
        out = out.replace(ch, "\\" + ch)
    return out


def _markdown(c: ModelComparison) -> str:
    lines = [
        f"### Model comparison: {markdown_cell(c.status)}",
        "",
        f"A: `{escaped(c.a).replace('`', chr(39))}`, B: `{escaped(c.b).replace('`', chr(39))}`",
        "",
        f"{markdown_cell(c.reason)}",
        "",
    ]
    if c.differences:
        lines += ["| element | name | field | A | B | amount | unit | significant |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in c.differences:
            d = r.difference
            cells = [d.element, d.name, d.field, d.a, d.b, d.amount, d.unit,
                     "yes" if r.significant else "no"]
            lines.append("| " + " | ".join(markdown_cell(_cell_text(x)) for x in cells) + " |")
        lines.append("")
    lines += [f"- {markdown_cell(line)}" for line in _not_compared_lines(c.not_compared)]
    if c.not_compared:
        lines.append("")
    if c.exit_code == EXIT_BAD_INPUT:
        lines.append("Quantities: not compared.")
        return "\n".join(lines) + "\n"
    lines += ["| quantity | implementation | max_rel | tolerance | worst at |",
              "|---|---|---|---|---|"]
    for r in (*c.quantities, *c.engine_quantities):
        lines.append(f"| {r.name} | {markdown_cell(r.implementation)} | {r.max_rel:.3g} | "
                     f"{r.tolerance:g} | {markdown_cell(r.where)} |")
    lines += ["", f"{c.states} states, seed {c.seed}."]
    return "\n".join(lines) + "\n"


def _cell_text(x: Any) -> str:
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_cell_text(v) for v in x) + "]"
    return str(x)


__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_DIFFERENT",
    "EXIT_EQUIVALENT",
    "OURS",
    "STATUSES",
    "DifferenceResult",
    "ModelComparison",
    "NotCompared",
    "QuantityResult",
    "consequence_words",
    "escaped",
    "jsonable",
    "markdown_cell",
    "short_words",
]
