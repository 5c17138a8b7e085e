"""One engine on one model, in a process of its own (``mtr-dyn compare --engine``).

The engine is loaded as the check loads it (:func:`.loading.engines.load_reference`) in a
spawned process; the parent then asks for its values at states, as often as it needs
(the states of B are known only after A's layout is). An engine's C++ abort, a segfault
or a hang (Drake aborts on some massless bodies) ends that process, never the caller's:
each answer is then the reason, in words ("drake ended the process (SIGABRT)").
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtr_dyn.model.robot import Robot
from mtr_dyn.validation.implementations import Implementations
from mtr_dyn.validation.sources import RobotSource

#: Time limit (s) of one load or one evaluation: the slowest standard robot loads and
#: evaluates in under 30 s on a loaded 2-core machine, plus 2-3 s of imports in a fresh
#: process; past this the engine is taken as hung and stopped.
ENGINE_SECONDS = 600.0
#: How long (s) a process told to stop may take to end before it is killed.
STOP_SECONDS = 5.0


@dataclass(frozen=True)
class Layout:
    """What the loaded engine holds: its joints (our layout's order: the base block, then
    one coordinate per joint), whether the base floats, and its links by name."""

    joint_names: tuple[str, ...]
    floating_base: bool
    nq: int
    nv: int
    links: tuple[str, ...]


def _load(engine: str, src: RobotSource, robot: Robot | None, impl: Implementations,
          messages: Any) -> tuple[Any, Any]:
    """(adapter, None) or (None, why it did not load)."""
    from mtr_dyn.validation.loading.engines import LoadRequest, load_reference
    from mtr_dyn.validation.results import RobotResult

    nq, nv = (robot.nq, robot.nv) if robot is not None else (0, 0)
    res = RobotResult(src.name, src.source, nq, nv, "error", None)
    req = LoadRequest(src, robot, res, True, [], messages, conventions=impl.conventions)
    eng = load_reference(engine, req, impl.reference_loaders)
    if eng is None:
        return None, res.engines_absent.get(engine, f"{engine} did not load the model")
    return eng, None


def _layout(eng: Any, robot: Robot | None) -> Layout:
    links = getattr(eng, "link_names", None)
    if robot is not None:
        from mtr_dyn.validation.evaluate import jacobian_links

        links = jacobian_links(robot)
    return Layout(tuple(eng.joint_names), bool(eng.floating_base), int(eng.nq), int(eng.nv),
                  tuple(links or ()))


def serve(conn: Any, engine: str, src: RobotSource, robot: Robot | None,
          impl: Implementations) -> None:
    """The spawned process: load, send the :class:`Layout` (or the reason), then answer
    each request ``(links, q, v, a, tau)`` with the values (or the reason) until None.
    pydrake raises SystemExit for a failed C++ check: an answer too, with its text."""
    from mtr_dyn.engines.messages import captured_engine_messages
    from mtr_dyn.validation.evaluate import evaluate_engine

    try:
        with captured_engine_messages() as messages:
            try:
                eng, why = _load(engine, src, robot, impl, messages)
                conn.send(why if eng is None else _layout(eng, robot))
            except (Exception, SystemExit) as exc:  # any failure is the engine's answer
                eng = None
                conn.send(f"{engine} failed: {type(exc).__name__}: {exc}")
            while (request := conn.recv()) is not None:
                if eng is None:
                    conn.send("not loaded")
                    continue
                links, q, v, a, tau = request
                try:
                    conn.send(evaluate_engine(eng, links, q, v, a, tau, False, {}))
                except (Exception, SystemExit) as exc:  # said, as above
                    conn.send(f"{engine} failed: {type(exc).__name__}: {exc}")
    except (EOFError, BrokenPipeError):  # the parent went away
        pass
    finally:
        conn.close()


class EngineProcess:
    """``engine`` on one model in a spawned process (see the module docstring).

    Use as a context manager; :attr:`layout` is the engine's layout or None, with
    :attr:`absent` saying why; :meth:`values` the quantities at states, or the reason.
    ``implementations``: the loaders to load it with (None: the real ones; a test hands
    in one that crashes; it must pickle, as a record of module-level functions does).
    """

    def __init__(self, engine: str, src: RobotSource, robot: Robot | None,
                 timeout: float = ENGINE_SECONDS,
                 implementations: Implementations | None = None) -> None:
        from mtr_dyn.validation.implementations import DEFAULT

        self.engine, self.timeout = engine, timeout
        impl = DEFAULT if implementations is None else implementations
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=serve, args=(child, engine, src, robot, impl),
                                 daemon=True)
        self._proc.start()
        child.close()
        first = self._receive()
        self.layout: Layout | None = first if isinstance(first, Layout) else None
        self.absent: str | None = None if self.layout is not None else str(first)

    def _receive(self) -> Any:
        from mtr_dyn.validation.isolation import signal_text

        try:
            if self._conn.poll(self.timeout):
                return self._conn.recv()
        except (EOFError, ConnectionResetError):
            self._proc.join(STOP_SECONDS)
            return f"{self.engine} ended the process ({signal_text(self._proc.exitcode)})"
        self._proc.kill()
        return f"{self.engine} took more than {self.timeout:g} s (stopped)"

    def values(self, links: Sequence[str], q: np.ndarray, v: np.ndarray, a: np.ndarray,
               tau: np.ndarray) -> dict[str, np.ndarray] | str:
        """Every quantity at the states (B, ...) by the engine, or why it gave none."""
        if self.layout is None:
            return str(self.absent)
        try:
            self._conn.send((list(links), q, v, a, tau))
        except (BrokenPipeError, OSError):
            return f"{self.engine} ended the process"
        return self._receive()

    def close(self) -> None:
        try:
            self._conn.send(None)
        except (BrokenPipeError, OSError):
            pass
        self._conn.close()
        self._proc.join(STOP_SECONDS)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join(STOP_SECONDS)

    def __enter__(self) -> EngineProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


__all__ = ["ENGINE_SECONDS", "EngineProcess", "Layout", "serve"]
