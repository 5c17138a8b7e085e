"""The size of a reference file of any model: what is stored, bounded by a byte budget.

A reference file is committed, and rewritten on every ``references update``; a Git host
refuses large files (GitHub warns above 50 MB and refuses above 100 MB), and a
260-dof chain's file with every link's Jacobian at four states was 191 MB. Two rules
keep it small (:func:`fit_to_budget`, called by ``build_document`` on the document it
built):

* **Jacobians of the leaf links only** (the bodies no other body hangs from). Every
  joint lies on the chain of some leaf, so a change of any joint's origin or axis, or
  of the tree, still moves a stored Jacobian (a leaf's Jacobian has one column per
  joint of its chain, each the joint's axis and its lever arm to the leaf); the mass
  matrix, bias forces and gravity are kept whole. A chain of n links stores 6 x nv
  Jacobian numbers per state instead of 6n x nv.
* **Fewer states for a large model**: when the file would exceed
  :data:`REFERENCE_BYTES_BUDGET`, the last states are dropped until it fits, down to
  one state (a model so large that one state exceeds the budget keeps one: a drift
  test needs a value). The document's ``"stored"`` block says what was kept and why,
  and ``references update`` prints it (:func:`budget_note`).

The text written (:func:`reference_text`) is JSON indented by one space, each row of
numbers on one line (a number per line would add a third to the file); sizes are
measured on it (:func:`document_bytes`).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np

#: The largest reference file ``references update`` writes (bytes, UTF-8): under the
#: 10 MB issue 23 asks for, a fifth of the 50 MB at which GitHub warns (100 MB it
#: refuses), so that a folder of several robots' references is still a small commit.
REFERENCE_BYTES_BUDGET = 8_000_000
#: Rows of a link's Jacobian: 3 linear and 3 angular velocity components.
ROWS_PER_LINK = 6


def leaf_links(bodies: Sequence[str], parents: Sequence[int], moving: Sequence[str]) -> list[str]:
    """The names among ``moving`` of the bodies no other body has as its parent.

    Args:
        bodies: every body's name, in model order (body 0 the root).
        parents: the parent body index of each joint's child ``j + 1`` (``joint.parent``).
        moving: the links whose Jacobians were computed, in their order.
    """
    has_child = set(int(p) for p in parents)
    leaves = {name for i, name in enumerate(bodies) if i not in has_child}
    return [name for name in moving if name in leaves]


def robot_leaf_links(robot: Any, moving: Sequence[str]) -> list[str]:
    """:func:`leaf_links` of a :class:`~mtr_dyn.model.Robot`."""
    return leaf_links([b.name for b in robot.bodies], [j.parent for j in robot.joints], moving)


def link_rows(links: Sequence[str], kept: Sequence[str]) -> list[int]:
    """The rows of a stacked Jacobian (``ROWS_PER_LINK`` per link of ``links``) that
    belong to the links ``kept``, in ``kept``'s order."""
    where = {name: i for i, name in enumerate(links)}
    return [ROWS_PER_LINK * where[n] + r for n in kept for r in range(ROWS_PER_LINK)]


def keep_jacobian_links(
    values: dict[str, dict[str, Any]], links: Sequence[str], kept: Sequence[str]
) -> dict[str, dict[str, Any]]:
    """``values`` (engine -> quantity -> (states, ...)) with each ``jacobian`` cut to the
    rows of the links ``kept`` (of the stacked ``links``); nested lists stay lists. A kept
    link that is not among ``links`` leaves ``values`` as they are (the shapes then
    differ, and verify reports the Jacobian as moved)."""
    if list(links) == list(kept) or not set(kept) <= set(links):
        return values
    rows = link_rows(links, kept)
    out: dict[str, dict[str, Any]] = {}
    for engine, by_quantity in values.items():
        out[engine] = dict(by_quantity)
        if "jacobian" in by_quantity:
            jac = np.asarray(by_quantity["jacobian"], dtype=float)
            cut = jac[:, rows, :] if jac.ndim == 3 else jac
            out[engine]["jacobian"] = cut.tolist() if isinstance(
                by_quantity["jacobian"], list) else cut
    return out


def stored_jacobian_rows(
    values: dict[str, dict[str, Any]], robot: Any, stored: Sequence[str]
) -> dict[str, dict[str, Any]]:
    """Recomputed ``values`` (every moving link's Jacobian, ``jacobian_links(robot)``)
    cut to the links a reference file stores (``layout.jacobian_links``): all of them
    in a file written before the budget, the leaves in a file written since."""
    from mtr_dyn.validation.evaluate import jacobian_links

    return keep_jacobian_links(values, jacobian_links(robot), stored)


def _is_number_row(obj: Any) -> bool:
    return isinstance(obj, list) and bool(obj) and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) for x in obj
    )


def _text(obj: Any, depth: int) -> str:
    """``obj`` as JSON indented by one space per level, a row of numbers on one line."""
    if _is_number_row(obj) or not isinstance(obj, (list, dict)) or not obj:
        return json.dumps(obj, allow_nan=False)
    pad, inner = " " * depth, " " * (depth + 1)
    if isinstance(obj, dict):
        items = [f"{inner}{json.dumps(str(k))}: {_text(v, depth + 1)}" for k, v in obj.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    items = [f"{inner}{_text(v, depth + 1)}" for v in obj]
    return "[\n" + ",\n".join(items) + f"\n{pad}]"


def reference_text(doc: dict[str, Any]) -> str:
    """The text of a reference file: JSON (non-finite numbers refused, ValueError),
    indented by one space, each row of numbers on one line, a final newline."""
    return _text(doc, 0) + "\n"


def document_bytes(doc: dict[str, Any]) -> int:
    """The size of ``doc`` as ``references update`` writes it (bytes, UTF-8)."""
    return len(reference_text(doc).encode("utf-8"))


def _first_states(doc: dict[str, Any], n: int) -> dict[str, Any]:
    """``doc`` with its first ``n`` states and the values at them."""
    values = {
        e: {k: v[:n] for k, v in by.items()} for e, by in doc["values"].items()
    }
    states = {k: v[:n] for k, v in doc["states"].items()}
    return {**doc, "states": states, "values": values}


def states_within(doc: dict[str, Any], budget: int) -> int:
    """How many of ``doc``'s states fit in ``budget`` bytes (at least 1)."""
    sampled = len(doc["states"]["q"])
    total = document_bytes(doc)
    if total <= budget or sampled <= 1:
        return sampled
    fixed = document_bytes(_first_states(doc, 0))
    per_state = max((total - fixed) / sampled, 1.0)
    n = int(max(1, min(sampled - 1, (budget - fixed) // per_state)))
    while n > 1 and document_bytes(_first_states(doc, n)) > budget:
        n -= 1
    return n


def fit_to_budget(
    doc: dict[str, Any], robot: Any, budget: int = REFERENCE_BYTES_BUDGET
) -> dict[str, Any]:
    """``doc`` (a reference document: ``layout.jacobian_links``, ``states``, ``values``)
    storing the Jacobians of the leaf links of ``robot`` only and as many of its states
    as fit in ``budget`` bytes (at least one), with a ``"stored"`` block saying so.
    """
    links = list(doc["layout"]["jacobian_links"])
    leaves = robot_leaf_links(robot, links)
    values = keep_jacobian_links(doc["values"], links, leaves)
    out = {**doc, "layout": {**doc["layout"], "jacobian_links": leaves}, "values": values}
    sampled = len(doc["states"]["q"])
    kept = states_within(out, budget)
    out = _first_states(out, kept)
    reason = (
        f"the file would exceed {budget:,} bytes with all {sampled}" if kept < sampled
        else f"all {sampled} fit in {budget:,} bytes"
    )
    out["stored"] = {
        "jacobians": "leaf links only (every joint lies on a leaf's chain)",
        "states_sampled": sampled,
        "states_kept": kept,
        "bytes_budget": budget,
        "reason": reason,
    }
    return out


def budget_note(doc: dict[str, Any]) -> str | None:
    """One line saying how many states the budget kept and why (None: all of them)."""
    stored = doc.get("stored")
    if not isinstance(stored, dict):
        return None
    kept, sampled = stored.get("states_kept"), stored.get("states_sampled")
    if not isinstance(kept, int) or not isinstance(sampled, int) or kept >= sampled:
        return None
    return (
        f"kept {kept} of {sampled} states: {stored.get('reason')} (the size budget of a "
        "reference file, a Git host refuses large files)"
    )


__all__ = [
    "REFERENCE_BYTES_BUDGET",
    "ROWS_PER_LINK",
    "budget_note",
    "reference_text",
    "document_bytes",
    "fit_to_budget",
    "keep_jacobian_links",
    "leaf_links",
    "link_rows",
    "robot_leaf_links",
    "states_within",
    "stored_jacobian_rows",
]
