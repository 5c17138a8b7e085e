"""The fault-injection table of the report: one row per (fault, robot), one column per
reference engine (did the pair mtr_dyn~<engine> catch the fault, by how many orders of
magnitude over the tolerance; "not compared" where the engine gave no values).

Rows are those of ``mtr_dyn.validation.faults.injection.run_fault_injection``; each carries
``by_reference`` (engine -> state, quantity, orders, reason). Rows written before the
per-reference columns have none: their cells say "not recorded".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from mtr_dyn.report.summary import reference_engines


def fault_references(rows: Sequence[dict[str, Any]]) -> list[str]:
    """The columns: the reference engines, then any other engine a row names."""
    names = list(reference_engines())
    for row in rows:
        names += [e for e in row.get("by_reference") or {} if e not in names]
    return names


def _orders(x: Any) -> str:
    if isinstance(x, (int, float)):
        return "∞" if math.isinf(x) else f"{x:.1f}"
    return "?"


def reference_cell(engine: str, entry: dict[str, Any] | None) -> dict[str, str]:
    """text, cls and title of one reference's cell (see the module docstring)."""
    pair = f"mtr_dyn~{engine}"
    if entry is None:
        return {"text": "–", "cls": "nr", "title": f"{pair}: not recorded in this table"}
    state = entry.get("state")
    orders = _orders(entry.get("orders_above_tolerance"))
    if state == "caught":
        title = (f"{entry.get('pair', pair)} caught it: {entry.get('quantity')}, relative "
                 f"error {entry.get('max_rel', 0):.2e}, {orders} orders of magnitude above "
                 f"the tolerance {entry.get('tolerance', 0):.1e}")
        return {"text": f"yes, {orders}", "cls": "caught", "title": title}
    if state == "missed":
        title = f"{entry.get('pair', pair)} compared it and did not catch it"
        if entry.get("orders_above_tolerance") is not None:
            title += f" (worst: {entry.get('quantity')}, {orders} orders from the tolerance)"
        return {"text": "no", "cls": "missed", "title": title}
    return {"text": "not compared", "cls": "nc",
            "title": f"{pair}: not compared: {entry.get('reason') or 'no reason given'}"}


def fault_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The table's rows: fault, robot (and the body the check named, "" if none),
    caught, worst comparison, and one cell per reference of :func:`fault_references`."""
    refs = fault_references(rows)
    out = []
    for f in rows:
        by_ref = f.get("by_reference") or {}
        orders = f.get("orders_above_tolerance")
        out.append({
            "description": f.get("description") or f.get("fault") or "",
            "robot": f.get("robot") or "–",
            # The body the check named for the fault (its top cause in ours), if any.
            "body": f.get("body") or "",
            "caught": bool(f.get("caught")),
            "note": f.get("note") or f.get("error") or "",
            "quantity": f.get("caught_by_quantity") or "–",
            "pair": f.get("caught_by_pair") or "–",
            "orders": _orders(orders) if orders is not None else "–",
            "cells": [reference_cell(e, by_ref.get(e)) for e in refs],
        })
    return out


__all__ = ["fault_references", "fault_rows", "reference_cell"]
