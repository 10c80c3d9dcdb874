"""Typed parameter blocks of the ``rlc_coastdown`` stages (``conf/base/parameters_rlc_coastdown.yml``).

One pydantic model per block of ``rlc_coastdown.defaults`` (validated per case after the
expansion of :mod:`onroad.case_parameters`): an unknown key is an error naming the key and the
conf file (:mod:`onroad.stage_params`). Units are in the field names; each value's meaning is
documented next to it in the conf file and in the stage's docstring.
"""

from __future__ import annotations

from onroad.rlc.params import SHARED_BLOCKS, SelectSegments
from onroad.stage_params import StageParams


class SelectCoastSegments(SelectSegments):
    """``select_coast_segments``: neutral runs above ``min_speed_kmh`` at least
    ``min_segment_s`` long."""

    min_speed_kmh: float | None = None
    min_segment_s: float | None = None
    leg_standstill_kmh: float | None = None


class ChooseSpeedSignal(StageParams):
    """``choose_speed_signal``: CAN or GNSS, raw or pitch-corrected; fallbacks; IMU bias."""

    speed_signal: str | None = None
    fallback: bool | None = None
    pitch_bias: str | None = None
    pitch_bias_fit: str | None = None
    pitch_bias_min_road_m: float | None = None
    altitude_window_m: float | None = None


class FilterByDerivative(StageParams):
    """``filter_by_derivative``: plausible coasting dv/dt, km/h per second."""

    derivative_min_kmh_per_s: float | None = None
    derivative_max_kmh_per_s: float | None = None


class BinBySpeed(StageParams):
    """``bin_by_speed``: the transform, bin width (km/h), coverage (0..1), GTR 15 reference
    speeds and interval half-width (km/h)."""

    transform: str | None = None
    bin_width_kmh: float | None = None
    min_bin_coverage: float | None = None
    reference_speeds_kmh: dict[str, float] | list[float] | None = None
    delta_v_kmh: float | None = None


class ComputeForce(StageParams):
    """``compute_force``: the rotating-mass source."""

    rotating_mass: str | None = None


class NormaliseFit(StageParams):
    """``normalise_conditions.fit``: the fit that splits rolling and aerodynamic force."""

    speed_range_kmh: list[float] | None = None
    nonnegative: bool | None = None
    min_points: int | None = None


class NormaliseConditions(StageParams):
    """``normalise_conditions``: each segment's force to the case's mean temperature and
    pressure (K0 in 1/K), refits."""

    enabled: bool | None = None
    k0_per_k: float | None = None
    fit: NormaliseFit | None = None
    iterations: int | None = None


class RemoveAlongRoadWind(StageParams):
    """``remove_along_road_wind``: the wind source of each run's linear wind drag and the plain
    fit that gives f2."""

    source: str | None = None
    fit: NormaliseFit | None = None


class BalanceDirections(StageParams):
    """``balance_directions``: the direction-antisymmetric term per drive (grade offset N, wind
    slope N/(km/h)), its data requirements (counts, km/h, t-value, share)."""

    terms: str | None = None
    min_contributions_per_direction: int | None = None
    min_speed_span_kmh: float | None = None
    speed_term_min_t: float | None = None
    min_heading_share: float | None = None


class CoastdownPrecision(StageParams):
    """``coastdown_precision`` (GTR 15 Annex 4 4.3.1.4.2)."""

    reference_speeds_kmh: dict[str, float] | list[float] | None = None
    delta_v_kmh: float | None = None
    max_precision_pct: float | None = None
    min_pairs: int | None = None
    min_heading_difference_deg: float | None = None
    max_midpoint_distance_m: float | None = None
    max_gap_s: float | None = None


class MergeCases(StageParams):
    """``merge_cases`` (compound cases): the case and its drive mode (set by the registry)."""

    case: str | None = None
    drive_mode: str | None = None


class ScreenUngradedDrives(StageParams):
    """``screen_ungraded_drives``: drives without a grade source against the graded drives."""

    enabled: bool | None = None
    max_grade_variation_pct: float | None = None
    max_grade_offset_pct: float | None = None
    min_common_bins: int | None = None
    min_contributions_per_direction: int | None = None
    min_heading_share: float | None = None


STAGE_PARAMS = {
    **SHARED_BLOCKS,
    "select_coast_segments": SelectCoastSegments,
    "choose_speed_signal": ChooseSpeedSignal,
    "filter_by_derivative": FilterByDerivative,
    "bin_by_speed": BinBySpeed,
    "compute_force": ComputeForce,
    "normalise_conditions": NormaliseConditions,
    "remove_along_road_wind": RemoveAlongRoadWind,
    "screen_ungraded_drives": ScreenUngradedDrives,
    "balance_directions": BalanceDirections,
    "coastdown_precision": CoastdownPrecision,
    "merge_cases": MergeCases,
}
"""Block name -> its model."""
