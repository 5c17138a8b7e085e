"""Engine defects found by a run: the catalogue (distinct defects grouped across robots by
cause), the minimiser (delta debugging of a model file while a defect persists), the
reproducers (a stand-alone ``reproduce.py`` and ``README.md`` per defect kind) and the
bundle (``check --bundle DIR``: one folder per defect)."""

from mtr_dyn.validation.defects.catalogue import catalogue

__all__ = ["catalogue"]
