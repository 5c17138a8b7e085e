"""JUnit XML of a results document: one test case per robot x quantity x pair, and
one per cause (``cause::<cause id>``, :mod:`mtr_dyn.validation.causes`) in place of the
failed pairs it explains.

``classname`` is the robot and ``name`` is ``quantity::pair``, so that a CI's test view
shows ``robot::quantity::pair``. A failed pair is a ``<failure>`` carrying the
finding in words; a pair not compared is ``<skipped>`` with the reason; a robot
that could not be checked is one ``<error>`` case; a model with findings of severity
error is one ``<failure type="invalid">`` case, ``model::-``, naming each. Written
with ElementTree, so names from any model file are escaped.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

from mtr_dyn.formats import Case, grouped_cases

# Characters XML 1.0 cannot hold at all, even escaped (C0 controls but tab, CR, LF).
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def _clean(text: object) -> str:
    """``text`` with the characters XML cannot carry replaced by U+FFFD."""
    return _NOT_XML.sub("\ufffd", str(text))


def _testcase(suite: ET.Element, case: Case, file: str | None, seconds: float) -> None:
    el = ET.SubElement(
        suite,
        "testcase",
        classname=_clean(case.robot),
        name=_clean(f"{case.quantity}::{case.pair}"),
        time=f"{seconds:.3f}",
    )
    if file:
        el.set("file", _clean(file))
    if case.outcome == "failed":
        child = ET.SubElement(el, "failure", message=_clean(case.message),
                              type=case.failure_type)
        child.text = _clean(case.detail or case.message)
    elif case.outcome == "error":
        child = ET.SubElement(el, "error", message=_clean(case.message), type="error")
        child.text = _clean(case.message)
    elif case.outcome == "skipped":
        ET.SubElement(el, "skipped", message=_clean(case.message))


def to_junit(doc: Mapping[str, Any]) -> str:
    """The document as JUnit XML (``<testsuites>``, one ``<testsuite>`` per robot)."""
    root = ET.Element("testsuites", name="mtr-dyn check")
    totals = dict.fromkeys(("tests", "failures", "errors", "skipped"), 0)
    for robot in doc["robots"]:
        found = list(grouped_cases(robot))
        counts = {
            "tests": len(found),
            "failures": sum(c.outcome == "failed" for c in found),
            "errors": sum(c.outcome == "error" for c in found),
            "skipped": sum(c.outcome == "skipped" for c in found),
        }
        suite = ET.SubElement(root, "testsuite", name=_clean(robot["name"]))
        for k, n in counts.items():
            suite.set(k, str(n))
            totals[k] += n
        seconds = float(robot.get("seconds") or 0.0)
        suite.set("time", f"{seconds:.3f}")
        per_case = seconds / len(found) if found else 0.0  # the check times robots only
        for case in found:
            _testcase(suite, case, robot.get("urdf_path"), per_case)
    for k, n in totals.items():
        root.set(k, str(n))
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, "unicode") + "\n"
