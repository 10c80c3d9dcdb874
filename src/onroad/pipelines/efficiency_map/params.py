"""Typed parameter blocks of the ``efficiency_map`` stages (``conf/base/parameters_efficiency_map.yml``).

One pydantic model per block of ``efficiency_map.defaults`` (and per case after the expansion of
:mod:`onroad.case_parameters`): a key the model does not know is an error naming the key
and the conf file (:mod:`onroad.stage_params`). Units are in the field names; the meaning of
each value is documented next to it in the conf file and in the stage's docstring.
"""

from __future__ import annotations

from typing import Any

from onroad.stage_params import StageParams


class PowerCalibration(StageParams):
    """``power_calibration`` block."""

    method: str | None = None
    cell_speed_rpm: float | None = None
    cell_torque_nm: float | None = None
    min_cell_samples: int | None = None
    min_shared_cells: int | None = None
    fallback: str | None = None
    min_direction_samples: int | None = None
    estimate_lags: bool | None = None
    max_abs_lag_s: float | None = None
    max_scale_deviation: float | None = None
    outlier_mad: float | None = None
    exclude_around_shift_s: float | None = None
    min_abs_torque_nm: float | None = None
    min_motor_speed_rpm: float | None = None


class SignCheck(StageParams):
    """``sign_check`` block."""

    min_abs_power_w: float | None = None
    min_samples: int | None = None
    min_agreement: float | None = None


class SelectGearSamples(StageParams):
    """``select_gear_samples``."""

    gear: int | None = None
    direction: str | None = None
    soc_min_pct: float | None = None
    soc_max_pct: float | None = None
    min_torque_nm: float | None = None
    min_motor_speed_rpm: float | None = None
    exclude_around_shift_s: float | None = None
    max_torque_rate_nm_per_s: float | None = None
    min_segment_samples: int | None = None
    power_calibration: PowerCalibration | None = None
    sign_check: SignCheck | None = None


class Smooth(StageParams):
    """``smooth``."""

    spec: dict[str, Any] | None = None
    columns: str | None = None


class ComputeEfficiency(StageParams):
    """``compute_efficiency``."""

    aux_power_missing: str | None = None


class LimitEfficiency(StageParams):
    """``limit_efficiency``."""

    eta_min: Any = None
    eta_max: Any = None


class NormaliseOperatingPoints(StageParams):
    """``normalise_operating_points``."""

    scale: str | None = None
    positions: str | None = None
    position_lag_samples: int | None = None


class SmoothOperatingPlane(StageParams):
    """``smooth_operating_plane``."""

    quantity: str | None = None
    spec: dict[str, Any] | None = None


class BuildHighFidelityGrid(StageParams):
    """``build_high_fidelity_grid``."""

    speed_step_rpm: float | None = None
    torque_step_nm: float | None = None
    speed_range_rpm: Any = None
    torque_range_nm: Any = None
    min_samples_per_cell: int | None = None
    max_efficiency_se: float | None = None
    node_estimate: str | None = None
    plane_min_spread_steps: float | None = None


class CompareWithReference(StageParams):
    """``compare_with_reference``."""

    max_distance_norm: Any = None
    min_samples: int | None = None
    aggregate: str | None = None
    max_extrapolation: float | None = None


class CoverageMap(StageParams):
    """``coverage_map``."""

    speed_step_rpm: float | None = None
    torque_step_nm: float | None = None
    min_samples_per_cell: int | None = None
    reach_quantiles: list[Any] | None = None
    envelope_quantile: float | None = None


class Figures(StageParams):
    """``figures``."""

    max_points: int | None = None


STAGE_PARAMS = {
    "select_gear_samples": SelectGearSamples,
    "smooth": Smooth,
    "compute_efficiency": ComputeEfficiency,
    "limit_efficiency": LimitEfficiency,
    "normalise_operating_points": NormaliseOperatingPoints,
    "smooth_operating_plane": SmoothOperatingPlane,
    "build_high_fidelity_grid": BuildHighFidelityGrid,
    "compare_with_reference": CompareWithReference,
    "coverage_map": CoverageMap,
    "figures": Figures,
}
"""Block name -> its model."""
