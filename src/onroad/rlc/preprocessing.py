"""Road-load pipelines, shared preprocessing of the selected segments: time-domain smoothing
(seed section 2.6.1) and trimming of the segment ends.

Smoothing specs are written in samples of the 10 Hz primary table and rescaled to the data's
actual rate so a window keeps its length in seconds and an EMA its time constant
(:func:`rate_scaled_spec`); segment ends can be padded by point reflection so the filter's
start-up does not bend them (:func:`odd_extension_smooth`). Trimming cuts a time (s) from both
ends of every segment and drops segments shorter than a minimum duration (s), recording the
step in the funnel.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from onroad.rlc.data import (
    RlcData,
    RoadLoadParameterError,
    check_survivors,
    funnel_row,
    require,
)
from onroad.schema import SAMPLE_RATE_HZ
from onroad.signals.filters import normalise_spec
from onroad.signals.segment_smoothing import smooth_by_segment


def rate_scaled_spec(spec: Mapping[str, Any] | None, rate_hz: float) -> dict[str, Any]:
    """A smoothing spec written for the 10 Hz primary table, converted to ``rate_hz``.

    Windows (samples at 10 Hz) keep their length in seconds; an EMA keeps its time constant
    (``alpha' = 1 - (1 - alpha) ** (10 Hz / rate)``). So MA80 means 8 s at any rate.
    """
    spec = normalise_spec(spec)
    factor = rate_hz / SAMPLE_RATE_HZ
    if abs(factor - 1.0) < 1e-6 or spec["method"] == "none":
        return spec
    out = dict(spec)
    if spec["method"] == "moving_average":
        out["window"] = max(1, int(round(spec["window"] * factor)))
    elif spec["method"] == "ema":
        out["alpha"] = float(min(1.0, 1.0 - (1.0 - float(spec["alpha"])) ** (1.0 / factor)))
    elif spec["method"] == "savgol":
        w = max(int(round(spec["window"] * factor)), int(spec["polyorder"]) + 1)
        out["window"] = w
    return out


def odd_extension_smooth(x: np.ndarray, spec: Mapping[str, Any], pad: int) -> np.ndarray:
    """Smooth one segment after extending it by ``pad`` samples at both ends with its point
    reflection (``2 x0 - x[k]``): a ramp continues as a ramp, so a causal EMA enters the segment
    already in its steady state and a centred window does not shrink at the ends. Without it the
    EMA's start-up bends the first seconds of every coastdown (slope error ~exp(-t/tau))."""
    from onroad.signals.filters import smooth

    n = x.size
    pad = int(min(pad, n - 1))
    if pad <= 0:
        return smooth(x, spec)
    left = 2.0 * x[0] - x[pad:0:-1]
    right = 2.0 * x[-1] - x[-2:-pad - 2:-1]
    return smooth(np.concatenate((left, x, right)), spec)[pad:pad + n]


def smooth_stage(data: RlcData, params: dict, columns: tuple[str, ...]) -> RlcData:
    """Time-domain smoothing of ``columns`` within each segment (seed section 2.6.1).

    ``params["spec"]`` is a smoothing spec of :mod:`onroad.signals.filters` in samples of the
    10 Hz primary table, rescaled to the data's actual rate (:func:`rate_scaled_spec`);
    ``params["edge_pad_s"]`` (s, default 0) pads each segment end by point reflection
    (:func:`odd_extension_smooth`) so the filter's start-up does not distort the ends.
    """
    spec = rate_scaled_spec(require(params, "spec", "smooth"), data.sample_rate_hz)
    pad = int(round(float(params.get("edge_pad_s", 0.0) or 0.0) * data.sample_rate_hz))
    cols = [c for c in columns if c in data.samples.columns]
    if spec["method"] == "none":
        return data
    if pad <= 0:
        return replace(data, samples=smooth_by_segment(data.samples, cols, spec, by="segment"))
    out = {}
    idx = data.samples.groupby("segment", sort=False).indices
    for col in cols:
        x = data.samples[col].to_numpy(dtype=float)
        y = np.empty_like(x)
        for rows in idx.values():
            seg = x[rows]
            ok = np.isfinite(seg)
            if ok.all():
                y[rows] = odd_extension_smooth(seg, spec, pad)
            elif ok.any():  # smooth the finite part, keep the NaNs
                part = seg.copy()
                part[ok] = odd_extension_smooth(seg[ok], spec, pad)
                y[rows] = part
            else:
                y[rows] = seg
        out[col] = y
    return replace(data, samples=data.samples.assign(**out))


def trim_stage(data: RlcData, params: dict, kdd_step: str = "preprocessing") -> RlcData:
    """Cut ``trim_s`` seconds from both ends of every segment (transients, filter start-up),
    then drop segments shorter than ``min_duration_s``. Lengths are times, not sample counts."""
    trim_s = float(require(params, "trim_s", "trim_segments") or 0.0)
    min_dur = float(params.get("min_duration_s", 0.0) or 0.0)
    if trim_s < 0 or min_dur < 0:
        raise RoadLoadParameterError(f"trim_s ({trim_s}) and min_duration_s ({min_dur}) must be >= 0")
    s = data.samples
    t = s["time_s"].to_numpy(dtype=float)
    g = s.groupby("segment", sort=False)["time_s"]
    t0 = g.transform("min").to_numpy(dtype=float)
    t1 = g.transform("max").to_numpy(dtype=float)
    keep = (t - t0 >= trim_s - 1e-9) & (t1 - t >= trim_s - 1e-9)
    kept = s.loc[keep]
    if min_dur > 0 and len(kept):
        gk = kept.groupby("segment", sort=False)["time_s"]
        dur = (gk.transform("max") - gk.transform("min")).to_numpy(dtype=float) + 1.0 / data.sample_rate_hz
        kept = kept.loc[dur >= min_dur - 1e-9]
    row = funnel_row(kept, "trim_segments", kdd_step, data.sample_rate_hz,
                     f"trim {trim_s:g} s per end, min duration {min_dur:g} s")
    funnel = (*data.funnel, row)
    check_survivors(data.case, data.method, funnel)
    return replace(data, samples=kept, funnel=funnel)


__all__ = [
    "rate_scaled_spec",
    "odd_extension_smooth",
    "smooth_stage",
    "trim_stage",
]
