"""Sweep specifications and full-factorial grid expansion (seed section 2.7.1).

A sweep varies some parameters of one algorithm (a :class:`onroad.stages.Chain`) over a grid of
levels, each parameter addressed as ``<stage name>.<param>`` — the same stage blocks the
production pipeline reads from ``conf/base/parameters_<algorithm>.yml``. Every parameter not in
the grid keeps the value of the *base case*. The grid is the full factorial design (every
combination), optionally cut to its first ``limit`` configurations or a random ``sample`` for a
quick look.

Configurations are held as an integer array of level codes, one column per factor, ordered by
the stage each factor belongs to and enumerated lexicographically: configurations that share
the parameters of the first stages are neighbours, which is what the tree evaluation of
:mod:`onroad.sweeps.engine` exploits.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from onroad.stages import Chain


class SweepConfigError(ValueError):
    """A sweep declared in ``conf/base/parameters_sweeps.yml`` that cannot be run."""


def canonical_json(value: Any) -> str:
    """Canonical JSON of a parameter value (sorted keys, no spaces): the identity of a level."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def level_label(value: Any) -> str:
    """Short human label of a level: ``0.5``, ``none``, ``ema alpha=0.05``."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Mapping):
        rest = {k: v for k, v in value.items() if k != "method"}
        head = str(value.get("method", "")).strip()
        body = ",".join(f"{k}={level_label(v)}" for k, v in sorted(rest.items()))
        return " ".join(p for p in (head, body) if p) or "{}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(level_label(v) for v in value) + "]"
    return str(value)


@dataclass(frozen=True)
class Factor:
    """One swept parameter: ``stage.param`` and its levels."""

    path: str
    stage: str
    param: str
    stage_index: int
    levels: tuple[Any, ...]
    labels: tuple[str, ...]
    level_json: tuple[str, ...]

    def level_of(self, label: str) -> Any:
        """The level whose label is ``label``."""
        return self.levels[self.labels.index(label)]


@dataclass(frozen=True)
class ExecutorSpec:
    """Where configurations are evaluated.

    ``kind="processes"``: a local process pool of ``workers`` processes (``workers <= 1`` runs in
    the calling process). ``kind="dask"``: a ``distributed.Client`` on ``scheduler_address``, or
    a fresh ``LocalCluster`` of ``workers`` single-threaded worker processes when it is null.
    """

    kind: str = "processes"
    workers: int = 2
    scheduler_address: str | None = None


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep declaration (one ``sweeps.<namespace>`` block)."""

    namespace: str
    algorithm: str
    base_case: str
    factors: tuple[Factor, ...]
    loss_params: dict[str, Any]
    executor: ExecutorSpec
    chain_ref: str | None = None
    limit: int | None = None
    sample: int | None = None
    seed: int = 0
    max_task_configs: int = 2000
    flush_configs: int = 20000
    flush_seconds: float = 30.0
    significance_level: float = 0.05
    max_median_ratio: float | None = None
    selection_mode: str = "sequential"
    min_selection_configs: int = 30
    pairs: tuple[tuple[str, str], ...] | None = None
    n_pair_factors: int = 4
    segment_filters: dict[str, str] = field(default_factory=dict)
    worker_log_level: str | None = None
    raw: dict[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @property
    def factor_paths(self) -> list[str]:
        return [f.path for f in self.factors]

    def factor(self, path: str) -> Factor:
        for f in self.factors:
            if f.path == path:
                return f
        raise KeyError(f"sweep {self.namespace!r} has no factor {path!r}; factors: {self.factor_paths}")

    @property
    def n_full(self) -> int:
        """Size of the full factorial grid."""
        return int(np.prod([len(f.levels) for f in self.factors], dtype=np.int64))


def _flatten_factors(raw: Mapping[str, Any]) -> dict[str, list[Any]]:
    """Accept ``{"stage.param": [...]}`` and nested ``{"stage": {"param": [...]}}``."""
    out: dict[str, list[Any]] = {}
    for key, value in raw.items():
        if isinstance(value, Mapping):
            for param, levels in value.items():
                out[f"{key}.{param}"] = levels
        else:
            out[str(key)] = value
    return out


def parse_spec(namespace: str, raw: Mapping[str, Any], chain: Chain) -> SweepSpec:
    """Validate one sweep block against its algorithm's chain.

    Raises:
        SweepConfigError: naming the sweep and the offending key (unknown stage, empty levels,
            duplicate labels, bad executor, ...).
    """
    where = f"parameters_sweeps.yml: sweeps.{namespace}"
    raw = dict(raw)
    for key in ("algorithm", "base_case", "factors"):
        if not raw.get(key):
            raise SweepConfigError(f"{where}.{key} is missing; every sweep needs algorithm, base_case, factors")
    factors_raw = _flatten_factors(raw["factors"])
    factors: list[Factor] = []
    for path, levels in factors_raw.items():
        stage, _, param = path.partition(".")
        if not param:
            raise SweepConfigError(f"{where}.factors: {path!r} must be '<stage>.<param>'")
        try:
            idx = chain.index(stage)
        except KeyError as exc:
            raise SweepConfigError(f"{where}.factors.{path}: {exc.args[0]}") from None
        if not isinstance(levels, Sequence) or isinstance(levels, str) or len(levels) == 0:
            raise SweepConfigError(f"{where}.factors.{path}: levels must be a non-empty list, got {levels!r}")
        levels = tuple(_plain(v) for v in levels)
        labels = tuple(level_label(v) for v in levels)
        if len(set(labels)) != len(labels):
            raise SweepConfigError(f"{where}.factors.{path}: duplicate levels {list(labels)}")
        factors.append(Factor(path, stage, param, idx, levels, labels, tuple(canonical_json(v) for v in levels)))
    # Stage order first (tree depth), declaration order within a stage (stable sort).
    factors.sort(key=lambda f: f.stage_index)
    ex = dict(raw.get("executor") or {})
    kind = ex.get("kind", "processes")
    if kind not in ("processes", "dask"):
        raise SweepConfigError(f"{where}.executor.kind must be 'processes' or 'dask', got {kind!r}")
    workers = int(ex.get("workers") or 1)
    pairs = raw.get("pairs")
    if pairs is not None:
        pairs = tuple((str(a), str(b)) for a, b in pairs)
        known = {f.path for f in factors}
        for a, b in pairs:
            if a not in known or b not in known:
                raise SweepConfigError(f"{where}.pairs: ({a}, {b}) names a factor not in the grid")
    segment_filters = {str(k): str(v) for k, v in (raw.get("segment_filters") or {}).items()}
    for stage in segment_filters:
        try:
            chain.index(stage)
        except KeyError as exc:
            raise SweepConfigError(f"{where}.segment_filters: {exc.args[0]}") from None
    mode = str(raw.get("selection_mode", "sequential"))
    if mode not in ("sequential", "marginal"):
        raise SweepConfigError(f"{where}.selection_mode must be 'sequential' or 'marginal', got {mode!r}")
    limit, sample = raw.get("limit"), raw.get("sample")
    if limit is not None and sample is not None:
        raise SweepConfigError(f"{where}: give either limit or sample, not both")
    return SweepSpec(
        namespace=namespace,
        algorithm=str(raw["algorithm"]),
        base_case=str(raw["base_case"]),
        factors=tuple(factors),
        loss_params=dict(raw.get("loss_params") or {}),
        executor=ExecutorSpec(kind, workers, ex.get("scheduler_address")),
        chain_ref=raw.get("chain"),
        limit=None if limit is None else int(limit),
        sample=None if sample is None else int(sample),
        seed=int(raw.get("seed", 0)),
        max_task_configs=int(raw.get("max_task_configs", 2000)),
        flush_configs=int(raw.get("flush_configs", 20000)),
        flush_seconds=float(raw.get("flush_seconds", 30.0)),
        significance_level=float(raw.get("significance_level", 0.05)),
        max_median_ratio=None if raw.get("max_median_ratio") is None else float(raw["max_median_ratio"]),
        selection_mode=mode,
        min_selection_configs=int(raw.get("min_selection_configs", 30)),
        pairs=pairs,
        n_pair_factors=int(raw.get("n_pair_factors", 4)),
        segment_filters=segment_filters,
        worker_log_level=None if raw.get("worker_log_level") is None else str(raw["worker_log_level"]).upper(),
        raw=dict(raw),
    )


def _plain(value: Any) -> Any:
    """OmegaConf containers and tuples -> plain dicts/lists (so levels hash and pickle)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def full_factorial_codes(spec: SweepSpec) -> np.ndarray:
    """All level-code combinations, lexicographic (first factor slowest), shape (n, n_factors)."""
    sizes = [len(f.levels) for f in spec.factors]
    if not sizes:
        return np.zeros((1, 0), dtype=np.int16)
    grids = np.indices(sizes, dtype=np.int16)
    return grids.reshape(len(sizes), -1).T.copy()


def expand_codes(spec: SweepSpec) -> np.ndarray:
    """The configurations to evaluate: the full factorial, or its ``limit``/``sample`` subset."""
    codes = full_factorial_codes(spec)
    if spec.limit is not None:
        codes = codes[: max(spec.limit, 0)]
    elif spec.sample is not None and spec.sample < len(codes):
        rng = np.random.default_rng(spec.seed)
        pick = np.sort(rng.choice(len(codes), size=spec.sample, replace=False))
        codes = codes[pick]
    return codes


def effective_params(
    spec: SweepSpec, base_params: Mapping[str, Any], codes_row: Sequence[int], chain: Chain
) -> dict[str, dict[str, Any]]:
    """The complete stage blocks of one configuration (base case + the row's levels)."""
    params = {s: dict(_plain(base_params.get(s) or {})) for s in chain.stage_names}
    for f, c in zip(spec.factors, codes_row):
        params[f.stage][f.param] = f.levels[int(c)]
    return params


def config_keys(
    spec: SweepSpec, base_params: Mapping[str, Any], codes: np.ndarray, chain: Chain
) -> np.ndarray:
    """Hash of every configuration's *effective* parameters, algorithm and loss (16 hex chars).

    The key depends only on what is evaluated, not on how the grid was written: moving a value
    from the grid into the base case, reordering levels or factors keeps every key.
    """
    entries: dict[str, str] = {}
    for stage in chain.stage_names:
        for param, value in (_plain(base_params.get(stage) or {})).items():
            entries[f"{stage}.{param}"] = canonical_json(value)
    for f in spec.factors:
        entries[f.path] = ""  # slot
    paths = sorted(entries)
    header = f"algorithm={spec.algorithm};loss={canonical_json(spec.loss_params)}"
    template = [header] + [f"{p}={entries[p]}" for p in paths]
    slots = [1 + paths.index(f.path) for f in spec.factors]
    filled = [[f"{f.path}={j}" for j in f.level_json] for f in spec.factors]
    keys = np.empty(len(codes), dtype=object)
    row_template = list(template)
    for i, row in enumerate(codes.tolist()):
        for slot, strings, c in zip(slots, filled, row):
            row_template[slot] = strings[c]
        keys[i] = hashlib.blake2b("\n".join(row_template).encode(), digest_size=8).hexdigest()
    return keys


def grid_frame(spec: SweepSpec, codes: np.ndarray, keys: np.ndarray) -> pd.DataFrame:
    """The grid as a table: ``config_key`` and one categorical column of level labels per factor."""
    cols: dict[str, Any] = {"config_key": pd.array(keys, dtype="string")}
    for j, f in enumerate(spec.factors):
        cols[f.path] = pd.Categorical.from_codes(codes[:, j], categories=list(f.labels))
    return pd.DataFrame(cols)


def codes_from_frame(spec: SweepSpec, grid: pd.DataFrame) -> np.ndarray:
    """Level codes of a :func:`grid_frame` table (inverse of the labels)."""
    if not spec.factors:
        return np.zeros((len(grid), 0), dtype=np.int16)
    out = np.empty((len(grid), len(spec.factors)), dtype=np.int16)
    for j, f in enumerate(spec.factors):
        col = grid[f.path]
        if isinstance(col.dtype, pd.CategoricalDtype) and list(col.cat.categories) == list(f.labels):
            out[:, j] = col.cat.codes.to_numpy()
        else:
            mapping = {lab: i for i, lab in enumerate(f.labels)}
            out[:, j] = col.astype(str).map(mapping).to_numpy()
    return out
