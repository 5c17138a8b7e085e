"""The package's error classes: one base class, messages that name file, element and value."""

from __future__ import annotations


class MtrDynError(Exception):
    """Base class of every error mtr_dyn raises on purpose."""


class ModelError(MtrDynError, ValueError):
    """A robot description (URDF, DH table, model data) is broken or unsupported.

    The message names the file, the element and the offending value, and what was
    expected, so that a user can fix the file without reading our code.
    """

    def __init__(
        self, message: str, *, file: str | None = None, element: str | None = None
    ) -> None:
        where = ", ".join(p for p in (file, element) if p)
        super().__init__(f"{where}: {message}" if where else message)
        self.file = file
        self.element = element
        self.reason = message


class StateError(MtrDynError, ValueError):
    """A numeric input (q, v, a, tau, a matrix) has the wrong shape or non-finite values."""
