"""The validation side: mtr_dyn, Pinocchio, MuJoCo, Drake and iDynTree on the same
robots and states.

For each robot: build our model and the engines' from one source, draw seeded
states, evaluate every quantity in each implementation, compare each pair with
relative norm-wise errors, let the implementations vote on who is odd, and turn
every disagreement into a named finding (which body, which quantity, what value
where). One concept per module:

* :mod:`.quantities`: the table of compared quantities (one record each: tolerance,
  floor, ours, the engines' method, fault groups);
* :mod:`.results`: the records and names everything else passes around;
* :mod:`.sources`: where models come from; :mod:`.sampling`: seeded states;
* :mod:`.evaluate`: every quantity from ours and from an engine;
* :mod:`.compare`: pair errors, floors, tolerances, what is not compared;
* :mod:`.vote`: which implementations agree, and which one is odd;
* :mod:`.bodies`: the per-body table; :mod:`.findings`: diagnosis in words;
* :mod:`.engine_selection`: installed and selected engines; :mod:`.loading`: the
  engines for a check (one loader per engine and source kind, MuJoCo's inertia
  fallback; the request a loader gets);
* :mod:`.implementations`: what the check compares, handed to it (a fault wraps a
  member); :mod:`.check`: one robot end to end; :mod:`.tasks`: one robot's task and its
  worker; :mod:`.run`: many robots, the worker pool (:mod:`.dask_run`: on dask);
* :mod:`.document`: the results document; :mod:`.faults`: fault injection (the table
  and the mistakes); :mod:`.references`: frozen engine values (the standard robots and
  any model file, the schema, the folders, the drift report).

Imports point down: the core formulas, the readers (:mod:`mtr_dyn.io`) and the
engines (:mod:`mtr_dyn.engines`) below; the report and the CLI above.
"""

from mtr_dyn.validation.check import check_robot
from mtr_dyn.validation.compare import compare, quantity_floors
from mtr_dyn.validation.document import results_document, versions
from mtr_dyn.validation.evaluate import evaluate_engine, evaluate_ours, jacobian_links
from mtr_dyn.validation.results import (
    DYNAMIC_QUANTITIES,
    ENGINES,
    IMPLEMENTATIONS,
    PAIRS,
    QUANTITIES,
    REFERENCE_ENGINES,
    STATUSES,
    TOLERANCES,
    Comparison,
    FindingRecord,
    RobotResult,
    pairs_of,
)
from mtr_dyn.validation.run import run_checks
from mtr_dyn.validation.sampling import robot_seed, sample_states
from mtr_dyn.validation.sources import (
    RobotSource,
    as_loaded_sources,
    default_sources,
    load_source_model,
    mjcf_sources,
    sources_by_name,
    standard_sources,
    textbook_sources,
)
from mtr_dyn.validation.vote import votes

__all__ = [
    "DYNAMIC_QUANTITIES",
    "ENGINES",
    "IMPLEMENTATIONS",
    "PAIRS",
    "QUANTITIES",
    "REFERENCE_ENGINES",
    "STATUSES",
    "TOLERANCES",
    "Comparison",
    "FindingRecord",
    "RobotResult",
    "RobotSource",
    "as_loaded_sources",
    "check_robot",
    "compare",
    "default_sources",
    "evaluate_engine",
    "evaluate_ours",
    "jacobian_links",
    "load_source_model",
    "mjcf_sources",
    "pairs_of",
    "quantity_floors",
    "results_document",
    "robot_seed",
    "run_checks",
    "sample_states",
    "sources_by_name",
    "standard_sources",
    "textbook_sources",
    "versions",
    "votes",
]
