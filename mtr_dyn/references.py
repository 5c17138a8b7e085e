"""Frozen references of any model, for regression in CI (``mtr-dyn references``).

* :func:`freeze` (``mtr-dyn references update --urdf/--mjcf``): freeze a model file
  into ``directory/<name>.json`` (the model's own name, or ``name``), format 3: the
  parsed model and its dynamics sha256, the sha256 of every file it read, per-body
  table, ours and each engine's values at seeded states, why each other engine is
  absent; never overwrites other values or another model without ``force``.
* :func:`verify` (``mtr-dyn references verify``): the dynamics hash decides whether the
  model changed (bytes alone: clean, with a note); a changed model is named element by
  element (``DriftReport.differences``), then the quantities that moved; a file that
  contradicts itself, its model or the installed engines fails naming the key
  (:mod:`mtr_dyn.validation.references.integrity`). :class:`DriftReport`:
  ``exit_code`` 0 unchanged, 1 changed, 2 bad input.
"""

from __future__ import annotations

from mtr_dyn.validation.references.drift import Drift, DriftReport
from mtr_dyn.validation.references.schema import NotAReferenceError, ReferenceFileError
from mtr_dyn.validation.references.user import FreezeReport, freeze, verify

__all__ = [
    "Drift",
    "DriftReport",
    "FreezeReport",
    "NotAReferenceError",
    "ReferenceFileError",
    "freeze",
    "verify",
]
