"""Warm-up of the road-load selections: how long after its drive's start a sample was recorded.

Cold tyres roll with more resistance, and a cold gearbox drags more, so coastdowns or cruises
early in a drive read f0 high. The standards warm the vehicle up before the test (GTR 15
Annex 4, SAE J2263); ISO 28580 conditions passenger-car tyres for 30 min before it measures
rolling resistance. The selection step ``warmed_up`` (:func:`warm_up_mask`) can leave those
samples out, and its funnel note always says when the selected samples were recorded.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd


def time_since_drive_start_s(primary: pd.DataFrame) -> np.ndarray:
    """Per sample: seconds since the first sample of its drive (the tyres' and the gearbox's
    warm-up clock; a drive that starts warm, e.g. after a separate warm-up recording, reads 0
    at its start too)."""
    t = primary["time_s"].astype(float)
    return (t - t.groupby(primary["drive"]).transform("min")).to_numpy(float)


def warm_up_mask(primary: pd.DataFrame, params: Mapping[str, Any]
                 ) -> tuple[np.ndarray, Callable[[np.ndarray], str]]:
    """Samples at least ``min_time_since_drive_start_s`` (s) after their drive's start, and the
    step's funnel note as a function of the samples that survive it (:func:`warm_up_note`).
    0 keeps every sample (the default: campaigns recorded after a warm-up, or too short to
    spare one)."""
    limit = float(params.get("min_time_since_drive_start_s") or 0.0)
    since = time_since_drive_start_s(primary)
    if limit <= 0:
        mask, rule = np.ones(len(primary), dtype=bool), "no warm-up exclusion (min_time_since_drive_start_s: 0)"
    else:
        mask, rule = since >= limit, f">= {limit:g} s after the drive's start"
    return mask, lambda selected: rule + warm_up_note(since, selected)


def warm_up_note(since_s: np.ndarray, selected: np.ndarray) -> str:
    """When the selected samples were recorded: the median and the 10th percentile of their
    time since the drive's start ``since_s`` (s, per sample)."""
    if not selected.any():
        return ""
    p10, p50 = np.percentile(since_s[selected], [10, 50])
    return (f"; the selected samples began a median {p50:.0f} s (10 % before {p10:.0f} s) after "
            "their drive's start: runs before the tyres are warm read f0 high")
