"""The package's error classes: one base class, messages that name file, element and value."""

from __future__ import annotations

import functools


class MtrDynError(Exception):
    """Base class of every error mtr_dyn raises on purpose."""


class ModelError(MtrDynError, ValueError):
    """A robot description (URDF, DH table, model data) is broken or unsupported.

    The message names the file, the element and the offending value, and what was
    expected, so that a user can fix the file without reading our code.

    Attributes:
        file: the file (or model name) that is broken, or None.
        element: the element, attribute path or argument, or None.
        value: the offending value as it was given (text for a file), or None.
        reason: the message without the file and element prefix.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        element: str | None = None,
        value: object = None,
    ) -> None:
        where = ", ".join(p for p in (file, element) if p)
        super().__init__(f"{where}: {message}" if where else message)
        self.file = file
        self.element = element
        self.value = value
        self.reason = message

    def __reduce__(self) -> tuple[object, ...]:
        # Keyword-only attributes do not survive the default Exception pickling
        # (worker processes send errors back pickled).
        kwargs = {"file": self.file, "element": self.element, "value": self.value}
        return (functools.partial(type(self), self.reason, **kwargs), ())


class StateError(MtrDynError, ValueError):
    """A numeric input (q, v, a, tau, a matrix) has the wrong shape or non-finite values."""
