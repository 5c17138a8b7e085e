"""Hand-made cross-check documents for the report tests (no engine needed).

They follow the data contract of ``mtr_dyn.validation``: statuses ``agree``,
``disagree``, ``error`` and ``vacuous``; ``not_compared`` entries; per-comparison
``tolerance`` (forward dynamics widened by cond(M)); ``engine_log`` findings.
"""

from __future__ import annotations

from typing import Any

from mtr_dyn.validation import PAIRS, QUANTITIES

#: The quantities' default tolerance in these documents.
DEFAULT_TOL = 1e-10
#: A forward-dynamics tolerance widened by cond(M) (the contract's per-comparison value).
WIDENED_TOL = 3.2e-7


def comparison(quantity: str, pair: str, max_rel: float, tol: float = DEFAULT_TOL,
               samples: int = 3) -> dict[str, Any]:
    return {"quantity": quantity, "pair": pair, "max_abs": max_rel, "max_rel": max_rel,
            "tolerance": tol, "passed": max_rel <= tol, "worst_sample": 0,
            "rel_per_sample": [max_rel] * samples}


def robot(name: str, status: str, comparisons: list[dict[str, Any]], **extra: Any) -> dict:
    base = {
        "name": name, "source": "urdf", "nq": 2, "nv": 2, "status": status, "error": None,
        "comparisons": comparisons, "findings": [], "urdf_path": f"{name}.urdf",
        "srdf_path": None, "floating_base": False, "joint_names": ["j1", "j2"],
        "dof_names": ["j1", "j2"], "seed": 0, "worst": {}, "mass_matrix_delta": {},
        "body_table": [], "conventions": {}, "engines_loaded": ["mtr_dyn"], "seconds": 0.1,
        "not_compared": [],
    }
    base.update(extra)
    return base


def document(robots: list[dict[str, Any]]) -> dict[str, Any]:
    return {
        "versions": {"mtr_dyn": "test"}, "seed": 0, "samples": 3,
        "tolerances": dict.fromkeys(QUANTITIES, DEFAULT_TOL), "date": "2026-12-16",
        "command": "hand-made", "robots": robots,
    }


def all_agree(name: str, rel: float = 1e-15) -> dict[str, Any]:
    return robot(name, "agree", [comparison(q, p, rel) for q in QUANTITIES for p in PAIRS])
