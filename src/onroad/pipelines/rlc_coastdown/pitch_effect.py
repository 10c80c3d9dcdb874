"""Seed Figure 5.3: the velocity-domain points of a coastdown case with and without the pitch
correction, on the same segments (an evaluation node of the coastdown pipeline)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from onroad.pipelines.rlc_coastdown.nodes import (
    bin_by_speed,
    choose_speed_signal,
    compute_force,
    filter_by_derivative,
    trim_segments,
)
from onroad.rlc import NoSegmentsError, RlcData, SignalUnavailableError, aggregate_points

__all__ = ["pitch_correction_effect"]


def pitch_correction_effect(
    smoothed: RlcData, choose: dict, trim: dict, derivative: dict, bins: dict, force: dict,
    vehicle: dict,
) -> pd.DataFrame:
    """Velocity-domain points with and without pitch correction (seed Figure 5.3).

    The chain from ``choose_speed_signal`` to ``compute_force`` runs on the smoothed segments with
    the pitch-corrected variant of the configured speed source; the uncorrected variant then uses
    the *same* segments (those the corrected run kept after ``filter_by_derivative``), so the
    comparison isolates the correction: with the derivative filter applied to raw speeds, downhill
    coastdowns (which speed up) would be dropped and the survivors' spread would look small.
    Columns ``variant`` (uncorrected | pitch_corrected), ``group, speed_kmh, force_n,
    force_std_n`` (NaN for bins with fewer than two segments), ``n_segments``; empty when the
    corrected variant loses every segment."""
    base = str(choose.get("speed_signal", "can_raw")).split("_")[0]
    cols = ["variant", "group", "speed_kmh", "force_n", "force_std_n", "n_segments"]
    try:
        corr = choose_speed_signal(smoothed, {**choose, "speed_signal": f"{base}_pitch_corrected"}, vehicle)
        corr = filter_by_derivative(trim_segments(corr, trim), derivative)
        kept = set(corr.samples["segment"].unique().tolist())
        corr = compute_force(bin_by_speed(corr, bins), force, vehicle)
        raw = choose_speed_signal(smoothed, {**choose, "speed_signal": f"{base}_raw"}, vehicle)
        raw = trim_segments(raw, trim)
        raw = replace(raw, samples=raw.samples.loc[raw.samples["segment"].isin(kept)])
        raw = compute_force(bin_by_speed(raw, bins), force, vehicle)
    except (NoSegmentsError, SignalUnavailableError):
        return pd.DataFrame(columns=cols)
    parts = []
    for variant, d in (("uncorrected", raw), ("pitch_corrected", corr)):
        pts = aggregate_points(d.contributions).assign(variant=variant)
        pts.loc[pts["n_segments"] < 2, "force_std_n"] = np.nan
        parts.append(pts)
    return pd.concat(parts, ignore_index=True)[cols]
