"""Run one sweep: expand, skip what is stored, evaluate the rest, stream it to the store.

:func:`run_sweep` is what the ``sweeps`` pipeline's evaluation node calls; it knows nothing of
Kedro. It prints a tqdm bar (configurations, rate, ETA) and returns the results of the current
grid for the current input version.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from onroad.stages import Chain

from .engine import EvalContext, TaskResult, plan_tasks
from .executors import iter_results
from .fingerprint import sweep_fingerprint
from .grid import SweepSpec, codes_from_frame, config_keys, expand_codes
from .store import ResultStore

log = logging.getLogger(__name__)


class SweepEvaluationError(RuntimeError):
    """Every configuration of a sweep failed: a bug or unusable input, not a sensitivity."""


def _results_frame(spec: SweepSpec, results: list[TaskResult], labels: dict[str, np.ndarray]) -> pd.DataFrame:
    keys = np.concatenate([r.keys for r in results])
    frame = pd.DataFrame({"config_key": pd.array(keys.astype(str), dtype="string")})
    pos = pd.Index(labels["config_key"]).get_indexer(keys)
    for f in spec.factors:
        frame[f.path] = pd.array(labels[f.path][pos], dtype="string")
    frame["loss"] = np.concatenate([r.loss for r in results])
    frame["error"] = pd.array([e for r in results for e in r.error], dtype="string")
    names = sorted({n for r in results for n in r.diagnostics})
    for name in names:
        frame[name] = np.concatenate([r.diagnostics.get(name, np.full(len(r.keys), np.nan)) for r in results])
    return frame


def run_sweep(
    spec: SweepSpec,
    chain: Chain,
    data: Any,
    base_params: Mapping[str, Any],
    extras: Mapping[str, Any],
    loss_fn: Callable[..., Any],
    store: ResultStore,
    campaign_reference: Any = None,
    diagnostics_fn: Callable[[Any], Mapping[str, float]] | None = None,
    progress: bool = True,
    grid: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Evaluate every configuration of ``spec`` not yet in ``store``; return the grid's results.

    ``grid`` (from :func:`onroad.sweeps.grid.grid_frame`) fixes the configurations; by default
    they are expanded from ``spec``. Configurations must be in lexicographic grid order (as
    expanded) for prefixes to be shared.

    Returns:
        one row per configuration of the grid (in grid order): ``config_key``, one label column
        per factor, ``loss``, ``error``, diagnostics, and ``data_fingerprint``.

    Raises:
        SweepEvaluationError: when no configuration of the grid could be scored.
    """
    t0 = time.perf_counter()
    fingerprint = sweep_fingerprint(chain, data, {**extras, "campaign_reference": campaign_reference}, loss_fn)
    store.clean_temporaries()
    if grid is None:
        codes = expand_codes(spec)
        keys = config_keys(spec, base_params, codes, chain)
    else:  # the grid node's table (same expansion, computed once)
        codes = codes_from_frame(spec, grid)
        keys = grid["config_key"].astype(str).to_numpy(dtype=object)
    labels: dict[str, np.ndarray] = {"config_key": keys}
    for j, f in enumerate(spec.factors):
        labels[f.path] = np.asarray(f.labels, dtype=object)[codes[:, j]]
    stored = store.stored_keys(fingerprint)
    todo = np.fromiter((k not in stored for k in keys), dtype=bool, count=len(keys))
    n_todo = int(todo.sum())
    log.info(
        "sweep %s: %d configurations, %d already stored (input %s), %d to evaluate",
        spec.namespace, len(keys), len(keys) - n_todo, fingerprint, n_todo,
    )
    ctx = EvalContext(
        token=f"{fingerprint}-{spec.namespace}",
        chain=chain,
        data=data,
        extras=dict(extras),
        factors=spec.factors,
        base_params={s: dict(base_params.get(s) or {}) for s in chain.stage_names},
        loss_fn=loss_fn,
        loss_params=dict(spec.loss_params),
        campaign_reference=campaign_reference,
        diagnostics_fn=diagnostics_fn,
        segment_filters=spec.segment_filters,
        worker_log_level=spec.worker_log_level,
    )
    workers = max(spec.executor.workers, 1)
    tasks = plan_tasks(ctx, keys[todo], codes[todo], spec.max_task_configs, min_tasks=4 * workers)
    buffer: list[TaskResult] = []
    n_buffered, last_flush = 0, time.monotonic()

    def flush() -> None:
        nonlocal n_buffered, last_flush
        if buffer:
            store.append(fingerprint, _results_frame(spec, buffer, labels))
            buffer.clear()
        n_buffered, last_flush = 0, time.monotonic()

    bar = tqdm(total=n_todo, unit="config", desc=f"sweep {spec.namespace}", disable=not progress or n_todo == 0, smoothing=0.1)
    try:
        for result in iter_results(ctx, tasks, spec.executor):
            buffer.append(result)
            n_buffered += len(result.keys)
            bar.update(len(result.keys))
            if n_buffered >= spec.flush_configs or time.monotonic() - last_flush >= spec.flush_seconds:
                flush()
    finally:
        flush()  # also on Ctrl-C / a dead worker: everything finished is kept
        bar.close()
    table = store.load(fingerprint)
    table = table.set_index("config_key").reindex(pd.Index(keys.astype(str), name="config_key")).reset_index()
    for f in spec.factors:  # labels of this grid (a key may have been stored by another grid)
        table[f.path] = pd.array(labels[f.path], dtype="string")
    table["data_fingerprint"] = fingerprint
    elapsed = time.perf_counter() - t0
    log.info(
        "sweep %s: %d configurations evaluated in %.1f s (%.0f config/s)",
        spec.namespace, n_todo, elapsed, n_todo / elapsed if elapsed > 0 else float("nan"),
    )
    if len(table) and not np.isfinite(table["loss"].to_numpy(dtype=float)).any():
        errors = table["error"].dropna()
        first = errors[errors != ""].iloc[0] if (errors != "").any() else "no error recorded"
        raise SweepEvaluationError(
            f"sweep {spec.namespace}: none of the {len(table)} configurations could be scored; "
            f"first error: {first}"
        )
    return table
