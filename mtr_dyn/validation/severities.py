"""How serious each model finding is, and which rows fail a run (``--fail-on``).

:data:`SEVERITY_TABLE` is the one place a finding kind gets its severity:

- ``error``: the model is physically invalid (no rigid body has it: the triangle
  inequality of the principal moments broken, a negative moment, inertia without
  mass). The row's status is "invalid" and, by default, the run fails, even when the
  engines agree: MuJoCo refuses a tensor breaking the triangle inequality and Drake
  replaces it (the check writes the raw values back), so an agreement on it says
  nothing about a robot that no rigid body can be.
- ``warning``: valid, but likely a mistake of the model's author.
- ``info``: every other kind (what a reader or an engine did, a note).

A mimic of a missing joint has no entry: the reader refuses that file (an error row).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from mtr_dyn.io.source_lines import element_line
from mtr_dyn.validation.results import FindingRecord

#: kind -> (severity, why). Kinds not listed are "info".
SEVERITY_TABLE: dict[str, tuple[str, str]] = {
    "inertia_triangle_inequality": (
        "error", "principal moments with I_a + I_b < I_c: no mass distribution has them"),
    # A moment below 0 (beyond round-off) also breaks the triangle inequality (sorted
    # a <= b <= c: a < 0 gives a + b < c), an error; what this kind adds is a moment of
    # zero: a point mass or a thin rod, a limit of real bodies.
    "inertia_not_positive_definite": (
        "warning", "a principal moment of zero: a point mass or a thin rod, a limit no "
        "solid body reaches"),
    "asymmetric_inertia": ("error", "an inertia tensor is symmetric by definition"),
    "non_finite_inertia": ("error", "an inertia that is not finite describes no body"),
    "nonpositive_mass": (
        "error", "inertia with mass <= 0 (a massless link with inertia): no body has it, "
        "and Drake makes such a link a 1 kg sphere"),
    "massless_moving_body": (
        "warning", "a moving body with no mass: valid when a body with mass hangs below "
        "it, else D is singular"),
    "missing_limit": ("warning", "a revolute or prismatic joint without <limit>: URDF "
                      "requires one, and its range is unknown"),
    "incomplete_limit": ("warning", "a <limit> without effort or velocity, which URDF "
                         "requires"),
    "negative_limit": ("warning", "a bound on |effort| or |velocity| below 0: a sign "
                       "error, though no compared quantity uses it"),
    "ignored_continuous_limits": ("warning", "lower > upper on a continuous joint: "
                                  "ignored, but written by mistake"),
    "duplicate_frame_name": ("warning", "two frames of one name: the second is not kept"),
}

#: The statuses ``--fail-on`` may name (a row's ``compared_status``, else its status),
#: and the severities (a row with a finding of that severity): ``invalid`` is severity
#: "error", ``warning`` severity "warning".
FAIL_ON_STATUSES: tuple[str, ...] = ("disagree", "vacuous", "error")
FAIL_ON_SEVERITIES: dict[str, str] = {"invalid": "error", "warning": "warning"}
FAIL_ON_CHOICES: tuple[str, ...] = (*FAIL_ON_STATUSES, *FAIL_ON_SEVERITIES)
#: What fails a run by default: every status but "agree" (vacuous: nothing dynamic was
#: compared, as before), and an invalid model. Warnings do not.
DEFAULT_FAIL_ON: frozenset[str] = frozenset(("disagree", "vacuous", "error", "invalid"))
#: ``--fail-on none``: nothing fails the run (the outputs still say everything).
FAIL_ON_NONE = "none"


def severity_of(kind: str) -> str:
    """The severity of a finding kind: "error", "warning" or "info"."""
    return SEVERITY_TABLE.get(kind, ("info", ""))[0]


def _tags(source: str) -> tuple[str, ...]:
    """The elements a finding's body may be, in the order tried: an MJCF body or site,
    a URDF link; then a joint of that name."""
    return ("body", "joint", "site") if source == "mjcf" else ("link", "joint")


def _line(path: str, tags: tuple[str, ...], name: str) -> int | None:
    """1-based line of the first element of ``tags`` named ``name``, or None."""
    for tag in tags:
        line = element_line(path, tag, name)
        if line is not None:
            return line
    return None


def model_findings(findings: Iterable[Any], path: str | None, source: str) -> list[FindingRecord]:
    """The model reader's findings (``kind``, ``body``, ``detail``) as records: each
    one's severity from the table, and, for an error or a warning, the model file and
    the line of its element (``<link>``/``<body>``, else ``<joint>``) when found."""
    tags = _tags(source)
    lines: dict[str, int | None] = {}  # one parse of the file per body named
    out = []
    for f in findings:
        severity = severity_of(f.kind)
        if severity == "info" or not path:
            out.append(FindingRecord(f.kind, f.body, f.detail, severity))
            continue
        if f.body and f.body not in lines:
            lines[f.body] = _line(path, tags, f.body)
        line = lines.get(f.body) if f.body else None
        out.append(FindingRecord(f.kind, f.body, f.detail, severity, path, line))
    return out


def _get(f: Any, key: str, default: Any = None) -> Any:
    """A field of a finding, a record or its JSON dict."""
    return f.get(key, default) if isinstance(f, Mapping) else getattr(f, key, default)


def findings_of(findings: Iterable[Any], severity: str) -> list[Any]:
    """The findings (records or dicts) of one severity."""
    return [f for f in findings if _get(f, "severity", "info") == severity]


def invalid_text(findings: Sequence[Any]) -> str:
    """``invalid model: inertia_triangle_inequality on 'a', 'b' (why)``: each kind of
    severity "error", with its bodies and the table's reason, on one line."""
    kinds: dict[str, list[str]] = {}
    for f in findings_of(findings, "error"):
        names = kinds.setdefault(str(_get(f, "kind")), [])
        body = _get(f, "body")
        if body and repr(str(body)) not in names:
            names.append(repr(str(body)))
    parts = []
    for kind, names in kinds.items():
        why = SEVERITY_TABLE.get(kind, ("", ""))[1]
        on = f" on {', '.join(names)}" if names else ""
        parts.append(f"{kind}{on}" + (f" ({why})" if why else ""))
    return "invalid model: " + "; ".join(parts)


def parse_fail_on(text: str) -> frozenset[str]:
    """``"disagree,error,invalid,warning"`` -> those names; ``"none"`` -> nothing.

    Raises:
        ValueError: an unknown or empty name, saying which are valid.
    """
    names = [n.strip() for n in text.split(",")]
    if names == [FAIL_ON_NONE]:
        return frozenset()
    for n in names:
        if n not in FAIL_ON_CHOICES:
            shown = repr(n) if n else "an empty name"
            raise ValueError(
                f"{shown} in {text!r}: choose from {', '.join(FAIL_ON_CHOICES)} (or "
                f"{FAIL_ON_NONE!r})"
            )
    return frozenset(names)


def fail_reasons(row: Mapping[str, Any], fail_on: Iterable[str] = DEFAULT_FAIL_ON) -> list[str]:
    """What in ``fail_on`` a results row (``RobotResult.to_json()``) has: its compared
    status (``disagree``), ``invalid`` for a finding of severity error, ``warning``
    for one of severity warning. Empty: the row passes."""
    chosen = set(fail_on)
    out = []
    compared = row.get("compared_status") or row.get("status")
    if compared in chosen and compared in FAIL_ON_STATUSES:
        out.append(str(compared))
    findings = row.get("findings") or []
    for name, severity in FAIL_ON_SEVERITIES.items():
        if name in chosen and findings_of(findings, severity):
            out.append(name)
    return out


def row_fails(row: Mapping[str, Any], fail_on: Iterable[str] = DEFAULT_FAIL_ON) -> bool:
    """Whether a results row fails a run that fails on ``fail_on``."""
    return bool(fail_reasons(row, fail_on))


def document_fails(doc: Mapping[str, Any], fail_on: Iterable[str] = DEFAULT_FAIL_ON) -> bool:
    """Whether any robot of a results document fails (``mtr-dyn check`` exits 1)."""
    chosen = frozenset(fail_on)
    return any(row_fails(r, chosen) for r in doc["robots"])
