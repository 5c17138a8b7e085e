"""CI-native renderings of the results document (the dict ``mtr-dyn check --json``
writes): JUnit XML, GitHub workflow commands, a Markdown summary.

Each format is a pure function of the document -> str (:mod:`.junit`,
:mod:`.github`, :mod:`.markdown`); this module holds what they share: one test case
per robot x quantity x pair, its id ``robot::quantity::pair`` and its message in words.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

#: The values of ``mtr-dyn check --format``.
FORMATS: tuple[str, ...] = ("text", "json", "junit", "github", "markdown")


@dataclass(frozen=True)
class Case:
    """One test case: ``outcome`` is "passed", "failed", "skipped" or "error"."""

    robot: str
    quantity: str
    pair: str
    outcome: str
    message: str
    detail: str = ""
    #: What a failure is (JUnit's ``type``): "disagree", or "invalid" for the model.
    failure_type: str = "disagree"

    @property
    def id(self) -> str:
        """``panda::mass_matrix::mtr_dyn~pinocchio`` (the pytest plugin's item id)."""
        return f"{self.robot}::{self.quantity}::{self.pair}"


def vote_of(robot: Mapping[str, Any], quantity: str) -> dict[str, Any] | None:
    """The robot's vote on ``quantity``, or None."""
    return next((v for v in robot.get("votes", []) if v["quantity"] == quantity), None)


def disagreement(robot: Mapping[str, Any], quantity: str, pair: str) -> str:
    """The ``quantity_disagrees`` finding of one failed pair (its detail), else a line
    from the comparison itself."""
    head = f"{quantity} {pair}:"
    for f in robot.get("findings", []):
        if f["kind"] == "quantity_disagrees" and f["detail"].startswith(head):
            return str(f["detail"])
    c = next(
        (c for c in robot.get("comparisons", []) if (c["quantity"], c["pair"]) == (quantity, pair)),
        None,
    )
    if c is None:
        return f"{quantity} {pair}: disagrees"
    return (
        f"{head} max relative error {c['max_rel']:.3e} (tolerance {c['tolerance']:.0e}) "
        f"at sample {c['worst_sample']}"
    )


def failure_text(robot: Mapping[str, Any], quantity: str, pair: str) -> str:
    """The finding in words, the vote's text, and the bodies whose models differ."""
    lines = [disagreement(robot, quantity, pair)]
    v = vote_of(robot, quantity)
    if v is not None and v.get("text"):
        lines.append("vote: " + str(v["text"]))
    names = set(pair.split("~"))
    for f in robot.get("findings", []):
        if f["kind"] == "body_model_differs" and any(f"; {n} mass" in f["detail"] for n in names):
            lines.append(str(f["detail"]))
    return "\n".join(lines)


def finding_place(f: Mapping[str, Any], short: bool = False) -> str:
    """``/models/robot.urdf:127`` (the model file and the element's line), as much as
    known; ``short``: the file's name only (``robot.urdf:127``)."""
    file, line = f.get("file"), f.get("line")
    if file and short:
        file = os.path.basename(str(file))
    return f"{file}:{line}" if file and line else str(file or "")


def model_finding_text(f: Mapping[str, Any], short: bool = False) -> str:
    """``error inertia_triangle_inequality on 'link_3' (robot.urdf:127): detail``."""
    body = f" on {str(f['body'])!r}" if f.get("body") else ""
    place = finding_place(f, short)
    where = f" ({place})" if place else ""
    return f"{f.get('severity', 'info')} {f['kind']}{body}{where}: {f['detail']}"


def model_cases(robot: Mapping[str, Any]) -> Iterator[Case]:
    """The case ``robot::model::-`` of a robot whose model has findings of severity
    error (the status "invalid"): failed, each such finding a line of its detail."""
    from mtr_dyn.validation.severities import findings_of, invalid_text

    errors = findings_of(robot.get("findings", []), "error")
    if errors:
        detail = "\n".join(model_finding_text(f) for f in errors)
        yield Case(str(robot["name"]), "model", "-", "failed", invalid_text(errors),
                   detail, "invalid")


def robot_cases(robot: Mapping[str, Any]) -> Iterator[Case]:
    """The test cases of one robot: each compared pair, each pair not compared
    (skipped, with the reason); an error or vacuous row has one more case,
    ``robot::check::-`` (an error, a failure), and an invalid model one more,
    ``robot::model::-`` (a failure: :func:`model_cases`)."""
    name = str(robot["name"])
    said = " ".join(str(robot.get("error") or "").split())
    if robot["status"] == "error":
        yield Case(name, "check", "-", "error", said or "could not be checked")
    elif (robot.get("compared_status") or robot["status"]) == "vacuous":  # exit 1 as well
        yield Case(name, "check", "-", "failed", f"vacuous: {said}", f"vacuous: {said}")
    yield from model_cases(robot)
    for c in robot.get("comparisons", []):
        q, pair = c["quantity"], c["pair"]
        if c["passed"]:
            yield Case(name, q, pair, "passed", "")
        else:
            text = failure_text(robot, q, pair)
            yield Case(name, q, pair, "failed", text.split("\n", 1)[0], text)
    for n in robot.get("not_compared", []):
        yield Case(name, n["quantity"], n["pair"], "skipped", str(n["reason"]))


def grouped_cases(robot: Mapping[str, Any]) -> Iterator[Case]:
    """:func:`robot_cases` with the failures grouped by cause: one failed case
    ``robot::cause::<cause id>`` per cause (its text, elements, bodies and the failed
    quantities and pairs it explains), then the failed pairs no cause explains, each
    its own case; passed, skipped and error cases as there."""
    from mtr_dyn.validation.causes import cause_block, cause_text, group_failures

    failed = [(c["quantity"], c["pair"]) for c in robot.get("comparisons", []) if not c["passed"]]
    groups, rest = group_failures(robot.get("causes") or [], failed)
    explained = set(failed) - set(rest)
    name = str(robot["name"])
    for cause, fs in groups:
        yield Case(name, "cause", str(cause["id"]), "failed",
                   cause_text(cause, quantities=False), cause_block(cause, fs))
    for case in robot_cases(robot):
        if case.outcome == "failed" and (case.quantity, case.pair) in explained:
            continue
        yield case


def cases(doc: Mapping[str, Any]) -> Iterator[Case]:
    """Every robot's test cases, in the document's order."""
    for robot in doc["robots"]:
        yield from robot_cases(robot)


def render(doc: Mapping[str, Any], fmt: str) -> str:
    """The document in format ``fmt`` (one of :data:`FORMATS` but "text")."""
    if fmt == "json":
        import json

        return json.dumps(doc, indent=1, allow_nan=False, default=str) + "\n"
    if fmt == "junit":
        from mtr_dyn.formats.junit import to_junit

        return to_junit(doc)
    if fmt == "github":
        from mtr_dyn.formats.github import to_github

        return to_github(doc)
    if fmt == "markdown":
        from mtr_dyn.formats.markdown import to_markdown

        return to_markdown(doc)
    raise ValueError(f"format {fmt!r}: choose from {', '.join(FORMATS[1:])}")
