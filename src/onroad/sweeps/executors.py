"""Where tasks run: the calling process, a local process pool, or a Dask cluster.

All three run the same :func:`onroad.sweeps.engine.run_task` on the same
:class:`~onroad.sweeps.engine.EvalContext`, shipped once per worker (process initialiser /
``Client.scatter(broadcast=True)``), and yield :class:`~onroad.sweeps.engine.TaskResult` objects
as tasks complete, so the caller can stream them to the result store. No scheduling of our own:
``concurrent.futures`` and ``distributed`` do it.
"""

from __future__ import annotations

import logging
import multiprocessing
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

from .engine import EvalContext, Task, TaskResult, run_task
from .grid import ExecutorSpec

log = logging.getLogger(__name__)

_worker_ctx: dict[str, EvalContext] = {}


class SweepExecutorError(RuntimeError):
    """The executor could not run the sweep (dead worker, unreachable scheduler, ...)."""


def quiet_worker(level: str | None) -> None:
    """In a worker process: raise the logging threshold (per-configuration warnings of the
    algorithms would otherwise repeat thousands of times); None leaves logging alone."""
    if level:
        logging.getLogger().setLevel(level)
        logging.getLogger("onroad").setLevel(level)


def _init_worker(ctx: EvalContext) -> None:
    _worker_ctx["ctx"] = ctx
    quiet_worker(ctx.worker_log_level)


def _run_in_worker(task: Task) -> TaskResult:
    return run_task(_worker_ctx["ctx"], task)


def _run_on_dask_worker(ctx: EvalContext, task: Task) -> TaskResult:
    quiet_worker(ctx.worker_log_level)
    return run_task(ctx, task)


def iter_serial(ctx: EvalContext, tasks: Sequence[Task]) -> Iterator[TaskResult]:
    """Run every task in the calling process, in order."""
    for task in tasks:
        yield run_task(ctx, task)


def iter_processes(ctx: EvalContext, tasks: Sequence[Task], workers: int) -> Iterator[TaskResult]:
    """Run the tasks on ``workers`` local processes (spawned: no fork of a threaded parent).

    At most ``2 * workers`` tasks are in flight, so an interruption loses little and results
    arrive in roughly tree order (which keeps each worker's prefix cache warm).
    """
    mp = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp, initializer=_init_worker, initargs=(ctx,))
    pending: set[Any] = set()
    it = iter(tasks)
    try:
        for task in it:
            pending.add(pool.submit(_run_in_worker, task))
            if len(pending) >= 2 * workers:
                break
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                try:
                    result = fut.result()
                except Exception as exc:  # BrokenProcessPool: a worker was killed
                    raise SweepExecutorError(
                        f"a sweep worker process died ({type(exc).__name__}: {exc}); results "
                        "already stored are kept — run the sweep again to resume"
                    ) from exc
                nxt = next(it, None)
                if nxt is not None:
                    pending.add(pool.submit(_run_in_worker, nxt))
                yield result
    finally:
        pool.shutdown(wait=False, cancel_futures=True)


def iter_dask(ctx: EvalContext, tasks: Sequence[Task], spec: ExecutorSpec) -> Iterator[TaskResult]:
    """Run the tasks on a Dask cluster: ``spec.scheduler_address``, or a fresh ``LocalCluster``.

    The context is scattered to every worker once; tasks are submitted with ``pure=False`` and
    collected with ``distributed.as_completed``. A LocalCluster started here is closed here.
    """
    from distributed import Client, LocalCluster, as_completed

    cluster = None
    try:
        if spec.scheduler_address:
            client = Client(spec.scheduler_address, timeout="30s")
        else:
            cluster = LocalCluster(
                n_workers=max(spec.workers, 1), threads_per_worker=1, processes=True, dashboard_address=None
            )
            client = Client(cluster)
    except OSError as exc:
        raise SweepExecutorError(
            f"cannot reach the Dask scheduler at {spec.scheduler_address!r} ({exc}); check "
            "sweeps.<namespace>.executor.scheduler_address or set it to null for a LocalCluster"
        ) from exc
    try:
        ctx_future = client.scatter(ctx, broadcast=True, hash=False)
        futures = [client.submit(_run_on_dask_worker, ctx_future, t, pure=False, key=f"sweep-task-{ctx.token}-{t.task_id}") for t in tasks]
        for fut in as_completed(futures):
            try:
                result = fut.result()
            except Exception as exc:
                raise SweepExecutorError(
                    f"a Dask sweep task failed ({type(exc).__name__}: {exc}); results already "
                    "stored are kept — run the sweep again to resume"
                ) from exc
            fut.release()
            yield result
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def iter_results(ctx: EvalContext, tasks: Sequence[Task], spec: ExecutorSpec) -> Iterator[TaskResult]:
    """Dispatch on ``spec.kind`` (``processes`` with ``workers <= 1`` runs in-process)."""
    if spec.kind == "dask":
        return iter_dask(ctx, tasks, spec)
    if spec.workers <= 1 or len(tasks) <= 1:
        return iter_serial(ctx, tasks)
    return iter_processes(ctx, tasks, spec.workers)
