"""Road-load pipelines, shared selection and preprocessing: the data that flows through both
chains (:class:`RlcData`), the errors, the selection masks and segments, smoothing and trimming.

The data that flows through both chains is :class:`RlcData`: the selected samples (one row per
primary-table sample inside a segment, ordered by segment and time), the filter funnel so far,
notes/warnings for the results, and after the transformation step the per-segment
*contributions* ``(segment, group, speed_kmh, force_n)`` from which the velocity-domain points
are aggregated. Keeping contributions per segment lets the bootstrap resample whole segments
without rerunning the chain. Every stage returns a new object; none mutates its input (the
sweep engine reuses a stage's output for many branches).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.estimation import InsufficientDataError
from onroad.rlc.warm_up import warm_up_mask
from onroad.schema import SAMPLE_RATE_HZ
from onroad.signals.filters import normalise_spec
from onroad.signals.segment_smoothing import smooth_by_segment

log = logging.getLogger(__name__)

MaskNote = str | Callable[[np.ndarray], str]
"""A selection step's funnel note: fixed, or computed from the samples that survive the step."""


FUNNEL_COLUMNS = ("step", "kdd_step", "n_segments", "n_samples", "duration_s", "note")


COMPARISON_COLUMNS = ("case", "method", "reference", "rmse_n")


MODEL_KEYS = (
    "case", "method", "f0_n", "f1_n_per_kmh", "f2_n_per_kmh2", "v_min_kmh", "v_max_kmh",
    "n_segments", "ci90",
)


class RoadLoadError(ValueError):
    """Base class of the road-load pipelines' input and data errors."""


class NoSegmentsError(RoadLoadError, InsufficientDataError):
    """A selection or filter step removed every remaining segment (the case is not
    estimated)."""


class CaseNotFoundError(RoadLoadError, InsufficientDataError):
    """The case asks for a suspension level / drive mode that no drive has (the case does not
    exist in this campaign)."""

    absent_by_default = True


class SignalUnavailableError(RoadLoadError, InsufficientDataError):
    """A required signal is missing (or NaN) on every selected drive."""


class InsufficientPointsError(RoadLoadError, InsufficientDataError):
    """Too few velocity-domain points for the quadratic fit."""


class RoadLoadParameterError(RoadLoadError):
    """A stage parameter is missing or out of range."""


@dataclass(frozen=True)
class RlcData:
    """What flows between the stages of a road-load chain.

    Attributes:
        case, method: the namespace's case name and ``"coastdown"`` / ``"constant_speed"``.
        samples: selected samples ordered by ``segment`` then ``time_s``; units in column names.
        raw: the segments as first selected (before smoothing and filters), for Figure 5.1.
        sample_rate_hz: sample rate of ``samples`` estimated from ``time_s``.
        funnel: one record per selection/filter step (see :data:`FUNNEL_COLUMNS`).
        notes: warnings that belong in the results (fallbacks, skipped corrections).
        contributions: after the transformation step, ``segment, group, speed_kmh, force_n``.
        bin_width_kmh: speed-bin width of the coastdown transformation (None for constant speed).
    """

    case: str
    method: str
    samples: pd.DataFrame
    raw: pd.DataFrame
    sample_rate_hz: float
    funnel: tuple[dict[str, Any], ...] = ()
    notes: tuple[str, ...] = ()
    contributions: pd.DataFrame | None = None
    bin_width_kmh: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def n_segments(self) -> int:
        return int(self.samples["segment"].nunique()) if len(self.samples) else 0


def declared_cases(parameters: Mapping[str, Any], section: str) -> list[str]:
    """The cases of ``section`` in already-loaded ``parameters``, by the rule of
    :func:`onroad.project_config.cases` (mappings whose key does not start with ``_``); lets a
    ``create_pipeline`` load the configuration once instead of once per section."""
    block = parameters.get(section) or {}
    return [k for k, v in block.items() if isinstance(v, Mapping) and not str(k).startswith("_")]


def require(params: Mapping[str, Any], key: str, stage: str) -> Any:
    """``params[key]`` or a :class:`RoadLoadParameterError` naming the stage's conf block."""
    if key not in params:
        raise RoadLoadParameterError(
            f"parameter {key!r} is missing from the {stage!r} block (conf/base/parameters_rlc_*.yml)"
        )
    return params[key]


def estimate_sample_rate_hz(frame: pd.DataFrame) -> float:
    """Sample rate from the median time step within drives (the primary table is 10 Hz; a
    1 Hz table must not be mistaken for 10 Hz)."""
    if len(frame) < 2:
        return SAMPLE_RATE_HZ
    t = frame["time_s"].to_numpy(dtype=float)
    d = frame["drive"].to_numpy()
    dt = np.diff(t)[(d[1:] == d[:-1])]
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(1.0 / np.median(dt)) if dt.size else SAMPLE_RATE_HZ


def funnel_row(data_or_frame: RlcData | pd.DataFrame, step: str, kdd_step: str, rate_hz: float,
               note: str = "") -> dict[str, Any]:
    frame = data_or_frame.samples if isinstance(data_or_frame, RlcData) else data_or_frame
    n_seg = int(frame["segment"].nunique()) if len(frame) else 0
    return {"step": step, "kdd_step": kdd_step, "n_segments": n_seg, "n_samples": int(len(frame)),
            "duration_s": float(len(frame) / rate_hz), "note": note}


def check_survivors(case: str, method: str, funnel: list[dict[str, Any]] | tuple) -> None:
    """Raise :class:`NoSegmentsError` naming the step that removed the last segment."""
    last = funnel[-1]
    if last["n_segments"] > 0:
        return
    before = funnel[-2]["n_segments"] if len(funnel) > 1 else 0
    trail = ", ".join(f"{r['step']}: {r['n_segments']}" for r in funnel)
    raise NoSegmentsError(
        f"{method} case {case!r}: step {last['step']!r} removed the last "
        f"{before} segment(s) (segments after each step: {trail}).",
        funnel=funnel,
        advice=ADVICE.get(last["step"], f"Relax {last['step']} in conf/base/parameters_rlc_"
                                          f"{method}.yml or record more {method} runs."),
    )


ADVICE = {
    "neutral": "Record coastdowns in neutral (N) with gear_selected_neutral logged and mapped.",
    "speed_above_threshold": "Record coastdowns from higher speeds.",
    "steering_within_limit": "Coast on a straight road, or raise max_steering_angle_deg.",
    "no_brake": "Coast without touching the brake pedal.",
    "suspension_level": "Record coastdowns at this suspension level.",
    "drive_mode": "Record coastdowns in this drive mode.",
    "min_segment_length": "Record longer uninterrupted runs.",
    "constant_speed": "Drive steady speeds (cruise control) for at least min_duration_s.",
    "correct_pitch": "Record the constant-speed drives with an IMU (pitch) or GNSS altitude, or "
                     "drive them on a flat test track declared road_grade: flat in drives.yml.",
}
"""What to record next, by the funnel step that removed the last segment."""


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


NOT_LOGGED = "none"
"""``suspension_level`` / ``drive_mode`` selector value for the samples where it is unknown."""
STEERING_CENTRED = "steering_angle_centred_deg"
STEERING_RAW = "steering_wheel_angle_deg"


def _describe_selector(col: str, wanted: Any) -> str:
    return f"no known {col}" if wanted == NOT_LOGGED else f"{col} = {wanted}"


def selector_mask(primary: pd.DataFrame, col: str, wanted: Any) -> np.ndarray | None:
    """Samples matching a case's ``suspension_level`` / ``drive_mode``: a value, ``"none"``
    (the drives that log no value at all and have none in drives.yml) or ``None`` / ``"any"``
    (no filter: returns None)."""
    from onroad.campaign_facts import value_mask

    if wanted in (None, "any"):
        return None
    return value_mask(primary, col, None if wanted == NOT_LOGGED else str(wanted))


def check_levels(primary: pd.DataFrame, params: Mapping[str, Any], case: str, method: str) -> None:
    """A case whose suspension level / drive mode no drive has is not estimated
    (:class:`CaseNotFoundError`, naming the values the drives do have)."""
    for col in ("suspension_level", "drive_mode"):
        wanted = params.get(col)
        mask = selector_mask(primary, col, wanted)
        if mask is None or mask.any():
            continue
        present = sorted({str(x) for x in primary[col].dropna().unique()}) if col in primary else []
        if wanted == NOT_LOGGED:
            msg = (f"{method} case {case!r} covers drives without a known {col}, but every drive "
                   f"has one ({', '.join(present)})")
            advice = f"See the cases of those {col} values."
        else:
            msg = (f"{method} case {case!r}: no drive has {col} = {wanted!r} (values in this "
                   f"campaign: {', '.join(present) or 'none logged'})")
            advice = f"Record {method} runs at {col} {wanted} to estimate this case."
        raise CaseNotFoundError(msg, advice=advice)


def logged_by_drive(primary: pd.DataFrame, column: str) -> np.ndarray:
    """Per sample: True when the sample's drive has the signal at all (any finite value)."""
    if column not in primary.columns:
        return np.zeros(len(primary), dtype=bool)
    finite = primary[column].notna()
    return finite.groupby(primary["drive"]).transform("any").to_numpy(bool)


def unlogged_note(primary: pd.DataFrame, logged: np.ndarray, signal: str) -> str:
    drives = sorted({str(d) for d in primary.loc[~logged, "drive"].unique()})
    if not drives:
        return ""
    shown = ", ".join(drives[:6]) + (f" and {len(drives) - 6} more" if len(drives) > 6 else "")
    return f"; {signal} not logged on {shown}: not filtered there"


def steering_mask(primary: pd.DataFrame, params: Mapping[str, Any], stage: str,
                  rate_hz: float) -> tuple[np.ndarray, str]:
    """|steering angle| within ``max_steering_angle_deg`` (deg), on the zero-offset-corrected,
    lightly smoothed angle of the ingestion (``steering_angle_centred_deg``; the raw angle when
    that column is absent). Excursions no longer than ``max_excursion_s`` (s) between two
    in-limit stretches of a drive are bridged (a driver's correction does not split a run).
    Drives that do not log the angle are not filtered, and the note says so."""
    from onroad.signals.segments import bridge_short_gaps

    limit = float(require(params, "max_steering_angle_deg", stage))
    column = STEERING_CENTRED if STEERING_CENTRED in primary.columns else STEERING_RAW
    logged = logged_by_drive(primary, column)
    if not logged.any():
        return np.ones(len(primary), dtype=bool), "steering angle not logged: filter skipped"
    angle = primary[column].to_numpy(float)
    with np.errstate(invalid="ignore"):
        ok = (np.abs(angle) <= limit) | ~logged
    bridge_s = float(params.get("max_excursion_s", 0.0) or 0.0)
    n_bridge = int(round(bridge_s * rate_hz))
    ok = bridge_short_gaps(ok, primary["drive"].to_numpy(), n_bridge)
    centred = "zero-offset corrected" if column == STEERING_CENTRED else "raw"
    note = (f"|steering| <= {limit:g} deg ({centred}), excursions <= {bridge_s:g} s bridged"
            + unlogged_note(primary, logged, "steering angle"))
    return ok, note


def brake_mask(primary: pd.DataFrame) -> tuple[np.ndarray, str]:
    """Brake not pressed; drives that do not log the brake are not filtered (noted)."""
    logged = logged_by_drive(primary, "brake")
    if not logged.any():
        return np.ones(len(primary), dtype=bool), "brake not logged: filter skipped"
    pressed = primary["brake"].astype("boolean").fillna(True).to_numpy(bool)
    return ~pressed | ~logged, "brake not pressed" + unlogged_note(primary, logged, "brake")


def base_masks(primary: pd.DataFrame, params: Mapping[str, Any], stage: str,
               rate_hz: float = SAMPLE_RATE_HZ) -> list[tuple[str, np.ndarray, MaskNote]]:
    """The selection steps both methods share, in order: steering limit, no brake, suspension
    level, drive mode, warm-up (each as a sample mask with its funnel note; the caller adds its
    own first steps). A filter whose signal is not logged is skipped, and its note says so."""
    steer, note = steering_mask(primary, params, stage, rate_hz)
    out = [("steering_within_limit", steer, note)]
    if params.get("exclude_brake", True):
        out.append(("no_brake", *brake_mask(primary)))
    for col in ("suspension_level", "drive_mode"):
        wanted = params.get(col)
        mask = selector_mask(primary, col, wanted)
        if mask is not None:
            out.append((col, mask, _describe_selector(col, wanted)))
    out.append(("warmed_up", *warm_up_mask(primary, params)))
    return out


def run_masks(primary: pd.DataFrame, masks: list[tuple[str, np.ndarray, MaskNote]], rate_hz: float,
              case: str, method: str, kdd_step: str = "selection") -> tuple[np.ndarray, list[dict]]:
    """Apply cumulative sample masks; record segments/samples after each. A step's note is a
    string, or a function of the samples that survived the step (the funnel note of
    ``warmed_up`` reports when they were recorded). Returns the final mask and the funnel rows;
    raises :class:`NoSegmentsError` at the step that empties it."""
    from onroad.signals.segments import label_segments

    cum = np.ones(len(primary), dtype=bool)
    rows: list[dict] = []
    for name, mask, note in masks:
        cum = cum & mask
        labels = label_segments(primary, cum, min_samples=1)
        n_seg = int(labels.max() + 1) if len(labels) else 0
        if callable(note):  # a note that reports on what survived the step
            note = note(cum)
        rows.append({"step": name, "kdd_step": kdd_step, "n_segments": n_seg,
                     "n_samples": int(cum.sum()), "duration_s": float(cum.sum() / rate_hz),
                     "note": note})
        check_survivors(case, method, rows)
    return cum, rows


def take_segments(primary: pd.DataFrame, mask: np.ndarray, min_samples: int,
                  columns: Mapping[str, str],
                  optional: Mapping[str, str] | None = None) -> pd.DataFrame:
    """The rows of ``mask``'s runs of at least ``min_samples`` samples with a ``segment`` id,
    ``columns`` renamed (primary name -> working name), ordered by segment and time.
    ``optional`` columns are taken when the table has them and are NaN otherwise."""
    from onroad.signals.segments import label_segments

    labels = label_segments(primary, mask, min_samples=max(1, int(min_samples))).to_numpy()
    keep = labels >= 0
    out = select_columns(primary, keep, columns, optional)
    out.insert(0, "segment", labels[keep])
    return out


def select_columns(primary: pd.DataFrame, rows: np.ndarray, columns: Mapping[str, str],
                   optional: Mapping[str, str] | None = None) -> pd.DataFrame:
    """``primary``'s ``rows`` (boolean mask) with ``columns`` and the ``optional`` columns it
    has, renamed (primary name -> working name); absent optional columns are NaN."""
    names = {**dict(columns), **{k: v for k, v in (optional or {}).items() if k in primary.columns}}
    out = primary.loc[rows, list(names)].rename(columns=names).reset_index(drop=True)
    absent = {v: np.nan for k, v in (optional or {}).items() if k not in primary.columns}
    return out.assign(**absent) if absent else out


__all__ = [
    "FUNNEL_COLUMNS",
    "COMPARISON_COLUMNS",
    "MODEL_KEYS",
    "RoadLoadError",
    "NoSegmentsError",
    "CaseNotFoundError",
    "SignalUnavailableError",
    "InsufficientPointsError",
    "RoadLoadParameterError",
    "RlcData",
    "declared_cases",
    "require",
    "estimate_sample_rate_hz",
    "funnel_row",
    "check_survivors",
    "rate_scaled_spec",
    "odd_extension_smooth",
    "smooth_stage",
    "trim_stage",
    "check_levels",
    "selector_mask",
    "steering_mask",
    "logged_by_drive",
    "unlogged_note",
    "brake_mask",
    "base_masks",
    "NOT_LOGGED",
    "ADVICE",
    "run_masks",
    "take_segments",
    "select_columns",
]
