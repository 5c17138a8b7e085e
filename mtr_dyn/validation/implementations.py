"""What the check compares, handed to it as arguments: :class:`Implementations`.

The check (:func:`mtr_dyn.validation.check.check_robot`, ``run_checks``,
``mtr_dyn.check``, the fault runner) receives our loading and our evaluation, the
reference engines' loaders, the maps of the engine adapters' layouts and the
pseudo-inverse of the extra comparison in one frozen record, :data:`DEFAULT` (the real
ones) unless told otherwise. A fault (:mod:`mtr_dyn.validation.faults`) is a function
from one record to another with one member wrapped; no module attribute is replaced
while the check runs, so two checks in one process (or thread) cannot see each
other's faults.

A record goes to the spawned worker processes and to dask workers inside each task.
:data:`DEFAULT` pickles by name (the worker's own DEFAULT); a fault's record carries
its ``recipe`` (a picklable function and its arguments, e.g. the fault's name) and is
rebuilt from it in the worker; any other record pickles its members (module-level
functions pickle, closures do not).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from mtr_dyn.engines import conventions as _conventions
from mtr_dyn.kinematics import pseudoinverse as _pseudoinverse
from mtr_dyn.validation import evaluate as _evaluate
from mtr_dyn.validation import sources as _sources
from mtr_dyn.validation.loading import engines as _loading
from mtr_dyn.validation.loading.request import Loader

#: ``(function, args, member identities)``: see :attr:`Implementations.recipe`.
Recipe = tuple[Callable[..., "Implementations"], tuple[Any, ...], tuple[int, ...]]


@dataclass(frozen=True)
class Conventions:
    """The maps of the engine adapters' layouts that a fault may replace.

    The adapters take it as their optional ``conventions=`` (None there means these
    very functions of :mod:`mtr_dyn.engines.conventions`).

    Attributes:
        index_by_name: ``index_by_name(ours, theirs)``: the engine's joint for each of
            ours (every adapter's layout).
        cos_sin_from_angle: a continuous joint's angle as Pinocchio's (cos θ, sin θ).
    """

    index_by_name: Callable[..., Any]
    cos_sin_from_angle: Callable[[float], Any]


@dataclass(frozen=True)
class Implementations:
    """What one check compares (see the module docstring).

    Attributes:
        load_source_model: our model of a source,
            ``load_source_model(src, **kw) -> Robot`` (:mod:`.sources`).
        evaluate_ours: every quantity of ours,
            ``evaluate_ours(robot, q, v, a, tau, with_derivatives, *, threads)``
            (:mod:`.evaluate`).
        reference_loaders: source kind -> engine -> loader of the reference engines
            (:data:`.loading.engines.REFERENCE_LOADERS`, shared with it: a test that
            puts a fake engine into that table puts it into DEFAULT too).
        conventions: the maps the adapters build their layouts with.
        pinv: the pseudo-inverse of the extra comparison
            (:func:`mtr_dyn.kinematics.pseudoinverse.pinv`).
        recipe: ``(function, args, members)`` that re-creates this record in another
            process (:meth:`with_recipe`), for a record whose members do not pickle (a
            fault's closures). It holds only while the record has the members it was
            given for: a record made from it by ``dataclasses.replace`` with another
            member pickles its members instead (or fails to, saying so), never
            silently re-creates the record it came from. Not compared.
    """

    load_source_model: Callable[..., Any]
    evaluate_ours: Callable[..., dict[str, Any]]
    reference_loaders: Mapping[str, Mapping[str, Loader]]
    conventions: Conventions
    pinv: Callable[..., Any]
    recipe: Recipe | None = dataclasses.field(default=None, compare=False, repr=False)

    def with_recipe(self, function: Callable[..., Implementations], *args: Any) -> Implementations:
        """This record, re-created in another process as ``function(*args)`` (picklable
        by reference: a module-level function and plain arguments)."""
        return dataclasses.replace(self, recipe=(function, args, self._members()))

    def _members(self) -> tuple[int, ...]:
        """The identities of the members (what a recipe was given for)."""
        return tuple(id(getattr(self, f.name)) for f in dataclasses.fields(self)
                     if f.name != "recipe")

    def __reduce__(self) -> Any:
        if self is DEFAULT:
            return "DEFAULT"  # the receiving process's own DEFAULT
        if self.recipe is not None and self.recipe[2] == self._members():
            return (self.recipe[0], self.recipe[1])
        members = tuple(getattr(self, f.name) for f in dataclasses.fields(self)
                        if f.name != "recipe")
        return (Implementations, members)


#: The real implementations: what every check compares unless told otherwise.
DEFAULT = Implementations(
    load_source_model=_sources.load_source_model,
    evaluate_ours=_evaluate.evaluate_ours,
    reference_loaders=_loading.REFERENCE_LOADERS,
    conventions=Conventions(
        index_by_name=_conventions.index_by_name,
        cos_sin_from_angle=_conventions.cos_sin_from_angle,
    ),
    pinv=_pseudoinverse.pinv,
)


__all__ = ["DEFAULT", "Conventions", "Implementations"]
