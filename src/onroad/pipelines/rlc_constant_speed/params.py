"""Typed parameter blocks of the ``rlc_constant_speed`` stages
(``conf/base/parameters_rlc_constant_speed.yml``); see :mod:`onroad.stage_params`. Units are in
the field names; each value's meaning is documented in the conf file and the stage docstring.
"""

from __future__ import annotations

from onroad.rlc.params import SHARED_BLOCKS, SelectSegments
from onroad.stage_params import StageParams


class SelectConstantSpeedSegments(SelectSegments):
    """``select_constant_speed_segments``: speed band (km/h) held for ``min_duration_s``, mean
    speed above ``min_mean_speed_kmh``."""

    speed_band_kmh: float | None = None
    min_mean_speed_kmh: float | None = None
    min_duration_s: float | None = None


class CorrectPitch(StageParams):
    """``correct_pitch``: climbing force from the grade; drives without a grade source."""

    enabled: bool | None = None
    fallback: bool | None = None
    pitch_bias: str | None = None
    pitch_bias_fit: str | None = None
    pitch_bias_min_road_m: float | None = None
    altitude_window_m: float | None = None
    without_grade_source: str | None = None


class ComputeTractionForce(StageParams):
    """``compute_traction_force``: inertia term, torque zero, ASSUMED drivetrain loss, the torque
    signal's gain (``none`` | ``calibration``) and the CAN speed's scale against the GNSS speed
    that splits it from the wheel-speed bias (``{min_speed_kmh, min_samples, max_deviation}``)."""

    inertia_correction: bool | None = None
    torque_zero: str | None = None
    torque_gain: str | None = None
    gearbox_efficiency: float | None = None
    gearbox_drag_torque_nm: float | None = None
    wheel_speed_scale: dict[str, float] | None = None


class AggregateSegments(StageParams):
    """``aggregate_segments``: speed signal; opposite-direction pairing (km/h, deg)."""

    speed_signal: str | None = None
    pair_opposite_directions: bool | None = None
    pair_speed_tolerance_kmh: float | None = None
    pair_min_heading_difference_deg: float | None = None


STAGE_PARAMS = {
    **SHARED_BLOCKS,
    "select_constant_speed_segments": SelectConstantSpeedSegments,
    "correct_pitch": CorrectPitch,
    "compute_traction_force": ComputeTractionForce,
    "aggregate_segments": AggregateSegments,
}
"""Block name -> its model."""
