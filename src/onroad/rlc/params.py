"""Typed parameter blocks shared by both road-load chains (coastdown and constant speed):
segment selection common keys, smoothing, trimming, the fit, the bootstrap and the
reference conditions. See :mod:`onroad.stage_params`."""

from __future__ import annotations

from typing import Any

from onroad.stage_params import StageParams


class SelectSegments(StageParams):
    """Keys every segment selection has (the filters of ``base_masks``)."""

    max_steering_angle_deg: float | None = None
    max_lateral_acceleration_mps2: float | None = None
    lateral_acceleration_drives: str | None = None
    curvature_window_m: float | None = None
    max_excursion_s: float | None = None
    exclude_brake: bool | None = None
    suspension_level: str | None = None
    drive_mode: str | None = None
    case: str | None = None
    pooled: bool | None = None
    min_time_since_drive_start_s: float | None = None


class Smooth(StageParams):
    """``smooth``: the filter ``spec`` (method and its settings, per 10 Hz sample) and the
    point-reflection padding of each segment end, s."""

    spec: dict[str, Any] | None = None
    edge_pad_s: float | None = None


class TrimSegments(StageParams):
    """``trim_segments``: seconds cut from both ends, shortest segment kept, s."""

    trim_s: float | None = None
    min_duration_s: float | None = None


class FitPrior(StageParams):
    """``fit_road_load.prior`` (:mod:`onroad.fitting.robust_quadratic`)."""

    f2: str | None = None
    f2_rel_std: float | None = None
    air_density_kg_m3: float | None = None
    f1_n_per_kmh: float | None = None
    f1_std_n_per_kmh: float | None = None


class FitRoadLoad(StageParams):
    """``fit_road_load``: speed range (km/h), outlier cut (std), weighting, bounds, minimum
    points, the robust fit and its priors."""

    speed_range_kmh: list[float] | None = None
    outlier_threshold_std: float | None = None
    weighting: str | None = None
    nonnegative: bool | None = None
    min_points: int | None = None
    robust: str | None = None
    huber_k: float | None = None
    prior: FitPrior | None = None


class EstimateUncertainty(StageParams):
    """``estimate_uncertainty``: bootstrap replicates, confidence (0..1), random seed."""

    n_resamples: int | None = None
    confidence: float | None = None
    seed: int | None = None


class Plausibility(StageParams):
    """``reference_conditions.plausibility``: the EPA Test Car List comparison."""

    standard: str | None = None
    window_fraction: float | None = None
    window_lb: float | None = None
    speeds_kmh: list[float] | None = None
    vehicle_types: list[str] | None = None
    min_comparable: int | None = None


class ReferenceConditions(StageParams):
    """``reference_conditions``: standard, rolling-resistance temperature factor K0 (1/K),
    wind source, the crosswind drag rise (on/off, the assumed yaw sensitivity k, 1/rad²),
    plausibility."""

    standard: str | None = None
    k0_per_k: float | None = None
    wind_source: str | None = None
    wind_without_heading: str | None = None
    crosswind_correction: bool | None = None
    yaw_drag_per_rad2: float | None = None
    plausibility: Plausibility | None = None


SHARED_BLOCKS = {
    "smooth": Smooth,
    "trim_segments": TrimSegments,
    "fit_road_load": FitRoadLoad,
    "estimate_uncertainty": EstimateUncertainty,
    "reference_conditions": ReferenceConditions,
}
"""The blocks both road-load chains have."""
