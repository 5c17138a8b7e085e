"""GitHub Actions workflow commands for a results document.

One ``::error file=F,line=N,title=T::message`` per cause of each robot (see
:mod:`mtr_dyn.validation.causes`), at the line of the cause's element (a massless
link, not the body it sits on), the affected bodies and failed quantities listed in
the message; then one per failed quantity that no cause explains, ``line`` being the
line of the ``<link>``/``<body>`` (or ``<joint>``) element the vote or the findings
name, when the file has it; one ``::warning`` per robot that
could not be checked or had nothing dynamic to compare; one ``::error`` (severity
error: the row is "invalid") or ``::warning`` per model finding, at the line of its
element (:func:`model_commands`). Escaping as GitHub's
toolkit does: ``%``, CR and LF in the message; also ``:`` and ``,`` in properties.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from mtr_dyn.formats import disagreement, vote_of
from mtr_dyn.io.source_lines import element_line
from mtr_dyn.validation.causes import cause_block, group_failures


def escape_data(text: str) -> str:
    """A message: ``%`` -> ``%25``, CR -> ``%0D``, LF -> ``%0A``."""
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def escape_property(text: str) -> str:
    """A property value: as a message, and ``:`` -> ``%3A``, ``,`` -> ``%2C``."""
    return escape_data(text).replace(":", "%3A").replace(",", "%2C")


def command(kind: str, message: str, **props: object) -> str:
    """``::kind k=v,...::message`` (properties that are None are left out)."""
    shown = ",".join(f"{k}={escape_property(str(v))}" for k, v in props.items() if v is not None)
    return f"::{kind}{' ' + shown if shown else ''}::{escape_data(message)}"


def _shown_path(path: str | None, root: str | None) -> str | None:
    """``path`` relative to ``root`` (default: the current folder, the checkout in a
    workflow) when inside it, else as given."""
    if not path:
        return None
    base = os.path.abspath(root or os.getcwd())
    full = os.path.abspath(path)
    try:
        inside = os.path.commonpath([base, full]) == base
    except ValueError:  # another drive
        inside = False
    return os.path.relpath(full, base).replace(os.sep, "/") if inside else path


def _named(robot: Mapping[str, Any], quantity: str) -> list[str]:
    """Bodies that explain a failed quantity: the vote's, then those whose models
    differ, then any other body a finding names."""
    out = []
    v = vote_of(robot, quantity)
    if v is not None and v.get("body"):
        out.append(str(v["body"]))
    findings = [f for f in robot.get("findings", []) if f.get("body")]
    out += [str(f["body"]) for f in findings if f["kind"] == "body_model_differs"]
    out += [str(f["body"]) for f in findings]
    return list(dict.fromkeys(out))


def source_line(path: str | None, mjcf: bool, names: list[str]) -> int | None:
    """The line of the first of ``names`` found as a body/link, else as a joint."""
    if not path:
        return None
    tags = ("body", "joint") if mjcf else ("link", "joint")
    for name in names:
        for tag in tags:
            line = element_line(path, tag, name)
            if line is not None:
                return line
    return None


def robot_commands(robot: Mapping[str, Any], root: str | None = None) -> list[str]:
    """The workflow commands of one robot."""
    name, path = str(robot["name"]), robot.get("urdf_path")
    file = _shown_path(path, root)
    if robot["status"] in ("error", "vacuous"):
        said = " ".join(str(robot.get("error") or "").split())
        return [command("warning", f"{name}: {robot['status']}: {said}", file=file,
                        title=f"{name} {robot['status']}")]
    out = []
    failed = [c for c in robot.get("comparisons", []) if not c["passed"]]
    groups, rest = group_failures(
        robot.get("causes") or [], [(c["quantity"], c["pair"]) for c in failed]
    )
    mjcf = robot.get("source") == "mjcf"
    for cause, explained in groups:
        first = (cause.get("elements") or [{}])[0]
        line = first.get("line") or source_line(path, mjcf, list(cause["bodies"]))
        title = f"{name} {cause['engine']} {cause['kind']} {cause['bodies'][0]}"
        shown = _shown_path(first.get("file"), root) or file
        out.append(command("error", cause_block(cause, explained), file=shown, line=line,
                           title=title))
    unexplained = [c for c in failed if (c["quantity"], c["pair"]) in set(rest)]
    for quantity in dict.fromkeys(c["quantity"] for c in unexplained):
        worst = max(
            (c for c in unexplained if c["quantity"] == quantity), key=lambda c: c["max_rel"]
        )
        v = vote_of(robot, quantity)
        text = (v["text"] + "\n" if v and v.get("text") else "") + disagreement(
            robot, quantity, worst["pair"]
        )
        line = source_line(path, mjcf, _named(robot, quantity))
        out.append(command("error", text, file=file, line=line, title=f"{name} {quantity}"))
    return out


def model_commands(robot: Mapping[str, Any], root: str | None = None) -> list[str]:
    """One command per model finding of severity error (``::error``) or warning
    (``::warning``), at its element's line; the vacuous warning of an invalid row
    (its comparisons found nothing dynamic, which ``robot_commands`` says of a
    vacuous row)."""
    name = str(robot["name"])
    out = []
    if robot["status"] == "invalid" and robot.get("compared_status") == "vacuous":
        out.append(command("warning", f"{name}: vacuous: {robot.get('error') or ''}",
                           file=_shown_path(robot.get("urdf_path"), root),
                           title=f"{name} vacuous"))
    for f in robot.get("findings", []):
        severity = f.get("severity", "info")
        if severity not in ("error", "warning"):
            continue
        body = f" {f['body']}" if f.get("body") else ""
        title = f"{name}{body}: {'invalid model' if severity == 'error' else 'model'}"
        out.append(command(
            severity, f"{f['kind']}: {f['detail']}",
            file=_shown_path(f.get("file") or robot.get("urdf_path"), root),
            line=f.get("line"), title=f"{title} ({f['kind']})",
        ))
    return out


def to_github(doc: Mapping[str, Any], root: str | None = None) -> str:
    """Every robot's workflow commands, one per line ("" when all agree)."""
    lines = [
        c for r in doc["robots"] for c in (*robot_commands(r, root), *model_commands(r, root))
    ]
    return "".join(line + "\n" for line in lines)
