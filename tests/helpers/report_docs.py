"""Hand-made cross-check documents for the report tests (no engine needed).

They follow the data contract of ``mtr_dyn.validation``: statuses ``agree``,
``disagree``, ``error``, ``vacuous`` and ``invalid``; ``not_compared`` entries;
per-comparison ``tolerance`` (forward dynamics widened by cond(M)); ``engine_log``
findings.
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


# ------------------------------------------------- five implementations (issue 12) --
#: The implementations of issue 12 (``validation.results.IMPLEMENTATIONS`` after it lands).
FIVE = ("mtr_dyn", "pinocchio", "mujoco", "drake", "idyntree")
#: Their ten pairs, in that order (``itertools.combinations``, as ``results.PAIRS``).
TEN_PAIRS = tuple(f"{a}~{b}" for i, a in enumerate(FIVE) for b in FIVE[i + 1:])


def vote(quantity: str, verdict: str, groups: list[list[str]], odd: str | None = None,
         worst_pair: str = TEN_PAIRS[0], worst_rel: float = 1e-15, text: str = "",
         **extra: Any) -> dict[str, Any]:
    """A ``votes`` entry of the contract (section 3)."""
    minority = [n for g in groups[1:] for n in g]
    return {"quantity": quantity, "verdict": verdict, "groups": groups, "odd": odd,
            "minority": minority, "worst_pair": worst_pair, "worst_rel": worst_rel,
            "tolerance": DEFAULT_TOL, "body": None, "amount": None, "text": text, **extra}


def five_way(name: str, odd: str | None = None, bad: dict[str, float] | None = None,
             absent: dict[str, str] | None = None, status: str | None = None) -> dict:
    """A robot compared by all five implementations (less ``absent``): every pair at
    1e-15, except that the pairs of ``odd`` have ``bad[quantity]`` for the quantities in
    ``bad``; the votes say so (``odd_one_out`` where ``odd`` is set)."""
    bad = bad or {}
    absent = absent or {}
    present = [n for n in FIVE if n not in absent]
    comps, skipped, votes = [], [], []
    for q in QUANTITIES:
        for p in TEN_PAIRS:
            missing = [n for n in p.split("~") if n in absent]
            if missing:
                skipped.append({"quantity": q, "pair": p, "reason": absent[missing[0]]})
                continue
            rel = bad[q] if q in bad and odd in p.split("~") else 1e-15
            comps.append(comparison(q, p, rel))
        if q in bad and odd:
            rest = [n for n in present if n != odd]
            votes.append(vote(q, "odd_one_out", [rest, [odd]], odd=odd,
                              worst_pair=f"mtr_dyn~{odd}", worst_rel=bad[q],
                              text=f"{odd} differs from the other {len(rest)}: {q}, "
                                   f"{bad[q]:.1e}"))
        else:
            votes.append(vote(q, "agree", [present]))
    failed = any(not c["passed"] for c in comps)
    return robot(name, status or ("disagree" if failed else "agree"), comps,
                 not_compared=skipped, votes=votes, engines_loaded=present,
                 engines_absent=dict(absent))


def five_way_document(robots: list[dict[str, Any]], engines: dict | None = None) -> dict:
    """A document with the issue-12 keys ``engines`` and ``implementations``."""
    doc = document(robots)
    doc["engines"] = engines if engines is not None else {
        n: {"selected": True, "installed": True, "version": f"{n}-1.0", "message": None}
        for n in FIVE[1:]
    }
    doc["implementations"] = ["mtr_dyn"] + [
        n for n, e in doc["engines"].items() if e["selected"] and e["installed"]]
    return doc


# ------------------------------------------------------ invalid models (issue 22) --
def invalid_robot(name: str, urdf_path: str, line: int | None, body: str = "rod",
                  compared_status: str = "agree") -> dict[str, Any]:
    """A row whose engines agree (or ``compared_status``) but whose model has an inertia
    breaking the triangle inequality at ``line`` of ``urdf_path``: status "invalid"."""
    row = all_agree(name) if compared_status == "agree" else robot(name, compared_status, [])
    finding = {"kind": "inertia_triangle_inequality", "body": body,
               "detail": "principal moments 0.1 + 0.1 < 0.5 kg m² (no rigid body has such "
               "a tensor)", "severity": "error", "file": urdf_path, "line": line}
    row.update(status="invalid", compared_status=compared_status, urdf_path=urdf_path,
               error=f"invalid model: inertia_triangle_inequality on {body!r}; the "
               f"comparisons: {compared_status}", findings=[finding])
    return row
