"""The (quantity, pair) comparisons a check row must have made: every quantity of
every pair of its loaded implementations, except the derivatives that an
implementation said it cannot give (``quantities_unavailable``, with the reason in
``not_compared``), a finite-difference reference too coarse for the robot's
conditioning (``compare.FD_MAX_RTOL``, also with its reason) and a quantity zero by
the model's structure where every value is round-off (``compare.trivially_zero``,
whose claims tests/validation/test_compare.py checks against D and g)."""

from __future__ import annotations

from typing import Any

from mtr_dyn.validation.results import QUANTITIES, pairs_of


def _get(row: Any, key: str) -> Any:
    return row[key] if isinstance(row, dict) else getattr(row, key)


def expected_comparisons(row: Any) -> list[tuple[str, str]]:
    """Sorted (quantity, pair) a row (RobotResult or its JSON) must have compared."""
    unavailable = _get(row, "quantities_unavailable")
    coarse = {(n["quantity"], n["pair"]) for n in _get(row, "not_compared")
              if "finite-difference reference's" in n["reason"] and "too coarse" in n["reason"]
              or n["reason"].startswith("zero by structure: ")}
    return sorted(
        (q, p)
        for q in QUANTITIES
        for p in pairs_of(_get(row, "engines_loaded"))
        if not any(q in unavailable.get(n, {}) for n in p.split("~")) and (q, p) not in coarse
    )


def unavailable_pairs(row: Any) -> list[tuple[str, str]]:
    """Sorted (quantity, pair) of loaded pairs left out because an implementation
    cannot give the quantity: each must be in ``not_compared`` with its reason."""
    unavailable = _get(row, "quantities_unavailable")
    return sorted(
        (q, p)
        for p in pairs_of(_get(row, "engines_loaded"))
        for n in p.split("~")
        for q in unavailable.get(n, {})
        if q in QUANTITIES
    )
