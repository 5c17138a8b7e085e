"""The package's error classes: one base class, messages that name file, element and value."""

from __future__ import annotations

import difflib
import functools
from collections.abc import Sequence

from numpy.linalg import LinAlgError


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


class UnknownNameError(MtrDynError, KeyError):
    """A link or joint name the robot does not have.

    Also a :class:`KeyError`, so code written against the old lookups keeps working.
    The message names the robot, the name, the closest valid names and the valid
    ones; the same facts are attributes.
    """

    NAMES_LISTED = 30

    def __init__(
        self, message: str, *, robot: str, kind: str, name: object, suggestions: tuple[str, ...]
    ) -> None:
        super().__init__(message)
        self.robot = robot
        self.kind = kind
        self.name = name
        self.suggestions = suggestions

    def __str__(self) -> str:
        # KeyError's own __str__ shows repr(message), quotes and escapes included.
        return str(self.args[0])

    @classmethod
    def lookup(
        cls, robot: str, kind: str, name: object, valid: Sequence[str]
    ) -> UnknownNameError:
        """The error for ``name`` not among ``valid``, with difflib's close matches.

        At most ``NAMES_LISTED`` valid names are listed (a 10,000-link chain would
        otherwise give a message of 100,000 characters).
        """
        valid = tuple(valid)
        close = tuple(difflib.get_close_matches(name, valid, n=3)) if isinstance(name, str) else ()
        hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
        listed = ", ".join(valid[: cls.NAMES_LISTED])
        if len(valid) > cls.NAMES_LISTED:
            listed += f", ... ({len(valid)} in all: robot.{kind}_names)"
        return cls(
            f"robot {robot!r} has no {kind} {name!r}{hint}; {kind}s: {listed}",
            robot=robot,
            kind=kind,
            name=name,
            suggestions=close,
        )


class SingularMassMatrixError(StateError, LinAlgError):
    """``D(q)`` is not positive definite, so no acceleration solves ``D q̈ = τ − b``.

    Also a :class:`numpy.linalg.LinAlgError`, which ``forward_dynamics`` raised before.
    The message names the dofs that move no mass and the massless bodies behind them.
    """
