"""Road-load pipelines, the shared data and its bookkeeping: the data that flows through both
chains (:class:`RlcData`), the errors, the parameter helpers and the filter funnel.

The data that flows through both chains is :class:`RlcData`: the selected samples (one row per
primary-table sample inside a segment, ordered by segment and time), the filter funnel so far,
notes/warnings for the results, and after the transformation step the per-segment
*contributions* ``(segment, group, speed_kmh, force_n)`` from which the velocity-domain points
are aggregated. Keeping contributions per segment lets the bootstrap resample whole segments
without rerunning the chain. Every stage returns a new object; none mutates its input (the
sweep engine reuses a stage's output for many branches).

The funnel records, per selection/filter step, the segments and samples left and their
duration (s); :func:`check_survivors` stops a case at the step that removed its last segment,
with :data:`ADVICE` on what to record next. The selection steps are in
:mod:`onroad.rlc.selection`, smoothing and trimming in :mod:`onroad.rlc.preprocessing`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from onroad.estimation import InsufficientDataError
from onroad.schema import SAMPLE_RATE_HZ

log = logging.getLogger(__name__)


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
    "lateral_acceleration_within_limit": "Coast on a straight road, log the steering angle, or "
                                         "raise max_lateral_acceleration_mps2.",
    "no_brake": "Coast without touching the brake pedal.",
    "suspension_level": "Record coastdowns at this suspension level.",
    "drive_mode": "Record coastdowns in this drive mode.",
    "min_segment_length": "Record longer uninterrupted runs.",
    "constant_speed": "Drive steady speeds (cruise control) for at least min_duration_s.",
    "correct_pitch": "Record the constant-speed drives with an IMU (pitch) or GNSS altitude, or "
                     "drive them on a flat test track declared road_grade: flat in drives.yml.",
}
"""What to record next, by the funnel step that removed the last segment."""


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
    "ADVICE",
]
