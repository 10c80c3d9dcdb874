"""Stage-tree evaluation of a parameter grid (seed section 3.3, Figure 3.2 — done as a tree).

A configuration is a path through the algorithm's stages, and stage *k*'s output depends only
on the parameters of stages 1..k. The grid is therefore evaluated depth first as a tree: each
distinct prefix is computed once, shared by every configuration below it, and released as soon
as its subtree is done (memory is bounded by one output per stage). A stage that carries a
:class:`onroad.stages.SegmentFilter` hint is evaluated as masks over per-segment statistics
computed once per distinct input, and parameter sets that keep the same segments share the
whole subtree below.

Work is cut into :class:`Task` objects — subtrees below a prefix of the first stages — that the
executors (:mod:`onroad.sweeps.executors`) run in worker processes. Each worker remembers the
prefix outputs of its last task, so consecutive tasks of the same branch do not recompute them.
Everything here is module-level and picklable (local processes and Dask workers).

Every stage is called through :meth:`onroad.stages.Chain.run_stage` — the algorithm's own code,
never a copy. Stage functions must not modify their input in place (siblings share it).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from onroad.stages import Chain, SegmentFilter

from .grid import Factor


class OutputColumn:
    """``kept_segments`` of a sweep-declared :class:`SegmentFilter`: the segment ids found at
    ``path`` in a stage's output — ``"segment"`` (a DataFrame column) or ``"samples.segment"``
    (attribute or key ``samples``, then its column ``segment``)."""

    def __init__(self, path: str) -> None:
        self.path = path

    def __call__(self, output: Any) -> Any:
        obj = output
        *heads, column = self.path.split(".")
        for name in heads:
            obj = obj[name] if isinstance(obj, Mapping) else getattr(obj, name)
        return obj[column].to_numpy() if hasattr(obj[column], "to_numpy") else np.asarray(obj[column])

    def __repr__(self) -> str:
        return f"OutputColumn({self.path!r})"


@dataclass
class EvalContext:
    """Everything a worker needs, shipped once per worker (process initialiser / Dask scatter).

    Attributes:
        token: identity of this sweep run (data fingerprint + grid), keys the worker's cache.
        chain: the algorithm.
        data: the chain's input (``drives_primary``).
        extras: static stage inputs by name (``vehicle``, ``campaign_reference``, ...).
        factors: the swept parameters, in stage order.
        base_params: the base case's stage blocks.
        loss_fn: ``loss_fn(model, campaign_reference, loss_params) -> float | {"loss": ..., ...}``.
        loss_params: the loss block of the sweep.
        campaign_reference: passed to ``loss_fn``.
        diagnostics_fn: optional ``diagnostics_fn(model) -> {name: float}``.
        segment_filters: stage name -> path of the kept segment ids in its output, for stages
            declared as segment filters in the sweep's conf (``OutputColumn``); hints carried
            by the chain's stages (``Stage.segment_filter``) apply as well.
        worker_log_level: logging threshold in worker processes (None: unchanged).
    """

    token: str
    chain: Chain
    data: Any
    extras: Mapping[str, Any]
    factors: tuple[Factor, ...]
    base_params: Mapping[str, Mapping[str, Any]]
    loss_fn: Callable[..., Any]
    loss_params: Mapping[str, Any]
    campaign_reference: Any = None
    diagnostics_fn: Callable[[Any], Mapping[str, float]] | None = None
    segment_filters: Mapping[str, str] = field(default_factory=dict)
    worker_log_level: str | None = None
    stage_cols: list[list[int]] = field(default_factory=list)
    hints: list[SegmentFilter | None] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.stage_cols = [[] for _ in self.chain.stages]
        for j, f in enumerate(self.factors):
            self.stage_cols[f.stage_index].append(j)
        self.hints = [
            s.segment_filter
            or (SegmentFilter(kept_segments=OutputColumn(self.segment_filters[s.name])) if s.name in self.segment_filters else None)
            for s in self.chain.stages
        ]

    def block(self, i: int, row: np.ndarray) -> dict[str, Any]:
        """Stage ``i``'s parameter block for a configuration's level codes ``row``."""
        stage = self.chain.stages[i].name
        block = dict(self.base_params.get(stage) or {})
        for j in self.stage_cols[i]:
            f = self.factors[j]
            block[f.param] = f.levels[int(row[j])]
        return block

    def run_stage(self, i: int, data: Any, block: Mapping[str, Any]) -> Any:
        name = self.chain.stages[i].name
        return self.chain.run_stage(i, data, {name: block}, self.extras)


@dataclass
class Task:
    """A subtree: configurations that share the parameters of stages ``0..split``."""

    task_id: int
    split: int
    keys: np.ndarray
    codes: np.ndarray

    def __len__(self) -> int:
        return len(self.keys)


@dataclass
class TaskResult:
    """Losses of one task, aligned with ``keys``."""

    task_id: int
    keys: np.ndarray
    loss: np.ndarray
    error: list[str]
    diagnostics: dict[str, np.ndarray]


def _error_text(stage: str, exc: BaseException) -> str:
    return f"{stage}: {type(exc).__name__}: {exc}"[:500]


class _Collector:
    """Per-task output arrays, filled as leaves are reached."""

    def __init__(self, n: int) -> None:
        self.loss = np.full(n, np.nan)
        self.error = [""] * n
        self.diagnostics: dict[str, np.ndarray] = {}

    def fail(self, rows: np.ndarray, text: str) -> None:
        for r in rows.tolist():
            self.error[r] = text

    def leaf(self, ctx: EvalContext, model: Any, rows: np.ndarray) -> None:
        try:
            value = ctx.loss_fn(model, ctx.campaign_reference, dict(ctx.loss_params))
            diag: dict[str, Any] = {}
            if isinstance(value, Mapping):
                diag = {k: v for k, v in value.items() if k != "loss"}
                value = value["loss"]
            if ctx.diagnostics_fn is not None:
                diag.update(ctx.diagnostics_fn(model))
        except Exception as exc:  # a configuration that cannot be scored is a result, not a crash
            self.fail(rows, _error_text("sweep_loss", exc))
            return
        self.loss[rows] = float(value)
        for name, v in diag.items():
            arr = self.diagnostics.setdefault(name, np.full(len(self.loss), np.nan))
            arr[rows] = float(v) if v is not None else np.nan


def _groups(codes: np.ndarray, rows: np.ndarray, cols: list[int]) -> list[np.ndarray]:
    """Rows grouped by their level codes in ``cols`` (first-seen order)."""
    if not cols or len(rows) == 1:
        return [rows]
    sub = codes[rows][:, cols]
    _, first, inverse = np.unique(sub, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    order = np.argsort(first)
    return [rows[inverse == g] for g in order]


def _walk(ctx: EvalContext, i: int, data: Any, rows: np.ndarray, codes: np.ndarray, out: _Collector) -> None:
    """Depth-first evaluation of stages ``i..`` for ``rows`` that share the input ``data``."""
    chain = ctx.chain
    if i == len(chain.stages):
        out.leaf(ctx, data, rows)
        return
    stage = chain.stages[i]
    groups = _groups(codes, rows, ctx.stage_cols[i])
    hint = ctx.hints[i]
    if hint is not None and not hint.uses_masks and len(groups) > 1:
        _walk_observed(ctx, i, data, groups, codes, out)
        return
    if hint is not None and len(groups) > 1:
        try:
            stats = hint.statistics(data, *(ctx.extras[e] for e in stage.extras))
        except Exception as exc:
            out.fail(rows, _error_text(stage.name, exc))
            return
        by_mask: dict[bytes, list[np.ndarray]] = {}
        masks: dict[bytes, np.ndarray] = {}
        for g in groups:
            try:
                mask = np.asarray(hint.keep(stats, ctx.block(i, codes[g[0]])), dtype=bool)
            except Exception as exc:
                out.fail(g, _error_text(stage.name, exc))
                continue
            key = np.packbits(mask).tobytes() + len(mask).to_bytes(8, "little")
            by_mask.setdefault(key, []).append(g)
            masks[key] = mask
        for key, gs in by_mask.items():
            merged = np.concatenate(gs)
            try:
                child = hint.select(data, stats.index[masks[key]], ctx.block(i, codes[gs[0][0]]))
            except Exception as exc:
                out.fail(merged, _error_text(stage.name, exc))
                continue
            _walk(ctx, i + 1, child, merged, codes, out)
            del child
        return
    for g in groups:
        try:
            child = ctx.run_stage(i, data, ctx.block(i, codes[g[0]]))
        except Exception as exc:
            out.fail(g, _error_text(stage.name, exc))
            continue
        _walk(ctx, i + 1, child, g, codes, out)
        del child


def _walk_observed(ctx: EvalContext, i: int, data: Any, groups: list[np.ndarray], codes: np.ndarray, out: _Collector) -> None:
    """A segment-filter stage in observed form: run it for every parameter group, then evaluate
    the chain below once per distinct set of kept segments (holds one output per distinct set)."""
    hint = ctx.hints[i]
    assert hint is not None and hint.kept_segments is not None
    buckets: dict[bytes, tuple[Any, list[np.ndarray]]] = {}
    for g in groups:
        try:
            child = ctx.run_stage(i, data, ctx.block(i, codes[g[0]]))
            ids = np.unique(np.asarray(hint.kept_segments(child)))
        except Exception as exc:
            out.fail(g, _error_text(ctx.chain.stages[i].name, exc))
            continue
        key = str(ids.dtype).encode() + b":" + ids.tobytes()
        if key in buckets:
            buckets[key][1].append(g)
        else:
            buckets[key] = (child, [g])
    while buckets:
        _, (child, gs) = buckets.popitem()
        _walk(ctx, i + 1, child, np.sort(np.concatenate(gs)), codes, out)
        del child


_local = threading.local()


def _prefix_stack(token: str) -> list[tuple[tuple[int, ...], Any]]:
    """This worker thread's outputs of the last task's prefix stages (reused when shared)."""
    if getattr(_local, "token", None) != token:
        _local.token = token
        _local.stack = []
    return _local.stack


def run_task(ctx: EvalContext, task: Task) -> TaskResult:
    """Evaluate one subtree: the shared prefix (cached per worker), then the tree below it."""
    out = _Collector(len(task))
    rows = np.arange(len(task))
    stack = _prefix_stack(ctx.token)
    data = ctx.data
    row0 = task.codes[0]
    depth_cols: list[int] = []
    for i in range(task.split + 1):
        depth_cols += ctx.stage_cols[i]
        key = tuple(int(row0[j]) for j in depth_cols)
        if i < len(stack) and stack[i][0] == key:
            data = stack[i][1]
            continue
        del stack[i:]
        try:
            data = ctx.run_stage(i, data, ctx.block(i, row0))
        except Exception as exc:
            out.fail(rows, _error_text(ctx.chain.stages[i].name, exc))
            return TaskResult(task.task_id, task.keys, out.loss, out.error, out.diagnostics)
        stack.append((key, data))
    _walk(ctx, task.split + 1, data, rows, task.codes, out)
    return TaskResult(task.task_id, task.keys, out.loss, out.error, out.diagnostics)


def plan_tasks(ctx: EvalContext, keys: np.ndarray, codes: np.ndarray, max_task_configs: int, min_tasks: int) -> list[Task]:
    """Cut the (lexicographically ordered) configurations into subtrees.

    The split stage is the shallowest one at which every subtree holds at most
    ``max_task_configs`` configurations and there are at least ``min_tasks`` subtrees (enough
    to keep every worker busy); subtrees still larger than ``max_task_configs`` are chunked.
    Small tasks bound the work lost when a worker dies and let results stream to the store.
    """
    n = len(keys)
    if n == 0:
        return []
    n_stages = len(ctx.chain.stages)
    last_with_factor = max((i for i in range(n_stages) if ctx.stage_cols[i]), default=-1)
    split, bounds = -1, np.array([0, n])
    m = 0
    for s in range(max(last_with_factor, 0) + 1):
        m += len(ctx.stage_cols[s])
        if m == 0:
            change = np.zeros(0, dtype=bool)
        else:
            change = np.any(codes[1:, :m] != codes[:-1, :m], axis=1)
        b = np.concatenate(([0], np.flatnonzero(change) + 1, [n]))
        split, bounds = s, b
        if np.diff(b).max() <= max_task_configs and len(b) - 1 >= min_tasks:
            break
    tasks: list[Task] = []
    for lo, hi in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
        for a in range(lo, hi, max(max_task_configs, 1)):
            z = min(a + max_task_configs, hi)
            tasks.append(Task(len(tasks), split, keys[a:z], codes[a:z]))
    return tasks
