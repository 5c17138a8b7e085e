"""Running many robots: in this process, or in a pool of spawned workers that a
dead worker or Ctrl-C cannot hang."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from mtr_dyn.validation.implementations import DEFAULT, Implementations
from mtr_dyn.validation.results import RobotResult
from mtr_dyn.validation.sources import RobotSource

# Re-exported: the task and its worker live in .tasks, shared with .dask_run.
from mtr_dyn.validation.tasks import Task as Task
from mtr_dyn.validation.tasks import check_worker as check_worker
from mtr_dyn.validation.tasks import start_order as start_order

#: How often (s) the pool's waiting loop looks at the interrupt flag.
POLL_SECONDS = 0.1
#: How long (s) an interrupted run waits for the pool's manager thread to see EOF
#: and end; it ends in milliseconds once the workers are dead and our pipe end shut.
MANAGER_JOIN_SECONDS = 10.0


def run_checks(
    sources: Sequence[RobotSource],
    samples: int,
    seed: int,
    *,
    jobs: int = 1,
    fix_inertias: bool = True,
    progress: Callable[[dict[str, Any]], None] | None = None,
    engines: Sequence[str] | None = None,
    threads: int = 1,
    scheduler: str | None = None,
    implementations: Implementations = DEFAULT,
) -> list[dict[str, Any]]:
    """Check many robots, in ``jobs`` worker processes; results in the sources' order.

    ``engines``: the reference engines to compare with ours (None: all installed).
    ``threads``: threads per robot for our batched evaluation (bit-identical results).
    ``scheduler``: the address of a dask.distributed scheduler (``tcp://host:8786``)
    whose workers run the robots instead (:mod:`.dask_run`; ``jobs`` is then unused).
    ``implementations``: what is compared (see :mod:`.implementations`); it goes to the
    workers with each task, so it must pickle when ``jobs`` > 1 or on dask.

    ``progress`` is called with each robot's result as soon as it is finished (in the
    order they finish). A worker that dies (segfault, out of memory) turns its robot
    into an error row. Ctrl-C (SIGINT) stops the workers and raises
    :class:`KeyboardInterrupt` here, once, from this function's own code.
    """
    chosen = None if engines is None else tuple(engines)
    tasks: list[Task] = [
        (s, samples, seed, fix_inertias, chosen, threads, implementations) for s in sources
    ]
    results: list[dict[str, Any] | None] = [None] * len(tasks)

    def done(i: int, row: dict[str, Any]) -> None:
        results[i] = row
        if progress:
            progress(row)

    if scheduler is not None or (jobs > 1 and len(tasks) > 1):
        _ensure_picklable(implementations)
    if scheduler is not None:
        from mtr_dyn.validation.dask_run import run_on_dask

        run_on_dask(tasks, scheduler, done)
        return [r for r in results if r is not None]
    if jobs <= 1 or len(tasks) <= 1:
        for i, t in enumerate(tasks):
            done(i, check_worker(t))
        return [r for r in results if r is not None]
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    lost = _run_pool(tasks, jobs, ctx, done)
    # A dead worker breaks the whole pool: rerun each lost robot alone, so that only
    # the one that kills its process becomes an error row.
    for i in sorted(lost):
        done(i, _worker_isolated(tasks[i], ctx))
    return [r for r in results if r is not None]


def _ensure_picklable(implementations: Implementations) -> None:
    """Refuse, before any worker starts, a record that cannot reach a worker process."""
    import pickle

    try:
        pickle.dumps(implementations)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise ValueError(
            "implementations must pickle to run in worker processes (module-level "
            f"functions, or a recipe that rebuilds them): {type(exc).__name__}: {exc}"
        ) from exc


def _run_pool(
    tasks: list[Task],
    jobs: int,
    ctx: Any,
    done: Callable[[int, dict[str, Any]], None],
) -> list[int]:
    """Run ``tasks`` on ``jobs`` spawned workers; returns the indices whose worker died.

    SIGINT reaches the whole process group. The workers ignore it (the disposition is
    inherited through spawn's exec), and the parent only sets a flag, so that no
    KeyboardInterrupt lands inside the executor's locks (that left it hung or raised
    "release unlocked lock"); the loop then stops the workers and raises.
    """
    import concurrent.futures as cf
    import signal
    import threading

    interrupted = threading.Event()
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.getsignal(signal.SIGINT) if in_main else None
    lost: list[int] = []
    pool = cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_ignore_sigint)
    try:
        if in_main:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # the spawned workers inherit this
        futs = {pool.submit(check_worker, tasks[i]): i for i in start_order(tasks)}
        if in_main:
            signal.signal(signal.SIGINT, lambda *_: interrupted.set())
        pending = set(futs)
        while pending:
            finished, pending = cf.wait(pending, POLL_SECONDS, cf.FIRST_COMPLETED)
            if interrupted.is_set():
                raise KeyboardInterrupt
            for fut in finished:
                try:
                    row = fut.result()
                except Exception:  # noqa: BLE001 - BrokenProcessPool: a worker died
                    lost.append(futs[fut])
                    continue
                done(futs[fut], row)
    except BaseException:
        _stop_pool(pool)
        raise
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)
    pool.shutdown(wait=True)
    return lost


def _ignore_sigint() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_pool(pool: Any) -> None:
    """Cancel what has not started, end the running workers, and wait for them.

    A worker ended while it sends a result (a robot's result is hundreds of kB,
    several pipe buffers) leaves a partial message in the result pipe. The executor's
    manager thread then waits in ``recv`` for bytes that never come, since this
    process holds the pipe's write end too, and the interpreter's exit, which joins
    that thread, hangs (seen twice in CI: the stacks showed the thread in ``recv``).
    Closing our write end once the workers are dead turns the partial message into
    EOF, which the thread handles as a broken pool. The pool's own references are
    taken first: ``shutdown`` drops them (``_result_queue`` becomes None).
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())
    result_queue = getattr(pool, "_result_queue", None)
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        proc.terminate()
    for proc in processes:
        proc.join(timeout=10)
        if proc.is_alive():
            proc.kill()
            proc.join(timeout=5)
    writer = getattr(result_queue, "_writer", None)
    if writer is not None and not writer.closed:
        writer.close()
    if manager is not None:
        manager.join(timeout=MANAGER_JOIN_SECONDS)


def _worker_isolated(task: Task, ctx: Any) -> dict[str, Any]:
    import concurrent.futures as cf

    with cf.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        try:
            return pool.submit(check_worker, task).result()
        except Exception as exc:  # noqa: BLE001 - the worker process died
            return RobotResult(
                task[0].name,
                task[0].source,
                0,
                0,
                "error",
                f"worker process died: {type(exc).__name__}: {exc}",
            ).to_json()
