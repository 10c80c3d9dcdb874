"""Bootstrap over segments: confidence intervals for estimates built from many segments.

Samples within one coastdown or constant-speed segment are strongly correlated (same road,
wind, temperature, driver), so resampling *samples* would understate the uncertainty. The
bootstrap here resamples whole segments with replacement: each replicate is a vector of
multiplicities (how often each segment is drawn), the caller recomputes its estimate from
those weights, and the percentile interval of the replicates is the confidence interval.
Plain numerics; nothing here knows about Kedro.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


class BootstrapError(ValueError):
    """The bootstrap cannot run (too few segments, bad count or level, no valid replicate)."""


@dataclass(frozen=True)
class BootstrapResult:
    """Percentile intervals per estimated quantity.

    Attributes:
        low, high: interval bounds per quantity (same order as the estimate vector).
        replicates: the valid replicate estimates, shape (n_valid, n_quantities).
        n_failed: replicates whose estimate raised (e.g. too few points to fit).
        confidence: the interval's level (0.9 = 5th to 95th percentile).
    """

    low: np.ndarray
    high: np.ndarray
    replicates: np.ndarray
    n_failed: int
    confidence: float


def segment_weights(n_segments: int, n_resamples: int, seed: int) -> np.ndarray:
    """Multiplicity of each segment in each replicate, shape (n_resamples, n_segments): a
    multinomial draw of ``n_segments`` segments with replacement."""
    rng = np.random.default_rng(seed)
    p = np.full(n_segments, 1.0 / n_segments)
    return rng.multinomial(n_segments, p, size=n_resamples).astype(float)


def bootstrap_segments(
    n_segments: int,
    estimate: Callable[[np.ndarray], np.ndarray],
    n_resamples: int,
    confidence: float = 0.9,
    seed: int = 0,
    min_valid_fraction: float = 0.5,
) -> BootstrapResult:
    """Percentile bootstrap of ``estimate(weights)`` over ``n_segments`` segments.

    ``estimate`` receives one weight per segment (its multiplicity in the replicate, 0 when not
    drawn) and returns a 1-D vector (e.g. f0, f1, f2). A replicate whose estimate raises
    ``ValueError`` counts as failed; fewer than ``min_valid_fraction`` valid replicates raise
    :class:`BootstrapError`.
    """
    if n_segments < 2:
        raise BootstrapError(f"a bootstrap over segments needs >= 2 segments, got {n_segments}")
    if int(n_resamples) < 10:
        raise BootstrapError(f"n_resamples must be >= 10 for a percentile interval, got {n_resamples}")
    if not 0.0 < confidence < 1.0:
        raise BootstrapError(f"confidence must be in (0, 1), got {confidence}")
    weights = segment_weights(n_segments, int(n_resamples), seed)
    reps: list[np.ndarray] = []
    failed = 0
    for w in weights:
        try:
            reps.append(np.asarray(estimate(w), dtype=float))
        except ValueError:
            failed += 1
    if len(reps) < max(2, min_valid_fraction * len(weights)):
        raise BootstrapError(
            f"only {len(reps)} of {len(weights)} bootstrap replicates could be estimated "
            f"({failed} failed): the data are too sparse for a confidence interval"
        )
    arr = np.vstack(reps)
    tail = (1.0 - confidence) / 2.0 * 100.0
    low, high = np.percentile(arr, [tail, 100.0 - tail], axis=0)
    return BootstrapResult(low=low, high=high, replicates=arr, n_failed=failed, confidence=confidence)
