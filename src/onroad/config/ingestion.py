"""Parameter blocks of the ingestion pipeline (``conf/base/parameters_ingestion.yml``).

Each node validates its block with one of these models, so a typo or an out-of-range value is a
:class:`~onroad.config.errors.ConfigError` naming ``parameters_ingestion.yml`` and the key.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, field_validator, model_validator

from onroad.config.errors import validate_model
from onroad.schema import CAN_SIGNALS, IMU_SIGNALS
from onroad.signals.derivatives import normalise_derivative_spec

_SOURCE = "conf/base/parameters_ingestion.yml"


class _Block(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RecordingParams(_Block):
    """``ingestion.recordings``: what an unreadable recording does (which suffixes count as
    recordings is the ``suffixes`` argument of the ``raw_can_recordings`` catalog entry).

    Attributes:
        on_unreadable: ``skip`` (leave the drive out: ``excluded`` in the ingestion report with
            the error paragraph, and go on) or ``raise`` (stop at the first unreadable drive).
        max_time_jump_s: samples separated from the bulk of a drive's timestamps by more than
            this are impossible timestamps (a logger clock reset to 1970, a corrupt record):
            they are dropped and counted (the drive becomes ``partial``), s.
    """

    on_unreadable: Literal["skip", "raise"] = "skip"
    max_time_jump_s: PositiveFloat = 3600.0


class ImuParams(_Block):
    """``ingestion.imu``: required columns of ``imu/<drive>.csv``."""

    required_columns: list[str] = ["time", *IMU_SIGNALS]

    @field_validator("required_columns")
    @classmethod
    def _need_time_speed(cls, v: list[str]) -> list[str]:
        for c in ("time", "speed_gnss"):
            if c not in v:
                raise ValueError(f"must include {c!r} (needed to align the clocks)")
        return v


class ClockParams(_Block):
    """``ingestion.clock``: the CAN<->IMU cross-correlation (see :mod:`onroad.signals.clock`).

    Attributes:
        max_offset_s: search window ±, s.
        grid_step_s: correlation lattice step, s.
        min_correlation: refuse to align below this Pearson r.
        min_speed_std_kmh: refuse when the speed varies less than this, km/h.
        min_overlap_s: refuse when the recordings overlap less than this, s.

    The CAN speed latency is a property of the vehicle: ``can_speed_latency_s`` in
    ``vehicle.yml`` (default 0 s), no longer a parameter here.
    """

    max_offset_s: PositiveFloat = 10.0
    grid_step_s: PositiveFloat = Field(default=0.02, le=0.5)
    min_correlation: float = Field(default=0.9, gt=0.0, le=1.0)
    min_speed_std_kmh: float = Field(default=1.0, ge=0.0)
    min_overlap_s: float = Field(default=30.0, ge=0.0)

    @model_validator(mode="before")
    @classmethod
    def _latency_moved(cls, data: Any) -> Any:
        if isinstance(data, dict) and "can_speed_latency_s" in data:
            raise ValueError(
                "can_speed_latency_s is no longer a parameter: it is a property of the vehicle "
                "and moved to the campaign's vehicle.yml (`can_speed_latency_s: 0.03`, s; "
                "default 0); remove it from ingestion.clock"
            )
        return data


class ResampleParams(_Block):
    """``ingestion.resample``: the 10 Hz time base (see :mod:`onroad.signals.resample`).

    Attributes:
        max_gap_s: shortest spacing that counts as a dropout, s.
        gap_period_factor: a spacing above this many median periods is a dropout too.
        downsample: ``mean`` (cell average for signals faster than 10 Hz) or ``interpolate``.
        gap_signals: canonical signals whose dropouts set the ``gap`` flag of a row.
        duplicate_tolerance_s: timestamps closer than this are duplicates, s.
    """

    max_gap_s: PositiveFloat = 0.5
    gap_period_factor: float = Field(default=2.5, ge=1.0)
    downsample: Literal["mean", "interpolate"] = "mean"
    gap_signals: list[str] = ["vehicle_speed", "engine_rpm", "rear_motor_torque",
                              "hv_battery_current", "hv_battery_voltage"]
    duplicate_tolerance_s: float = Field(default=1e-6, ge=0.0)

    @field_validator("gap_signals")
    @classmethod
    def _canonical(cls, v: list[str]) -> list[str]:
        bad = [s for s in v if s not in (*CAN_SIGNALS, *IMU_SIGNALS)]
        if bad:
            raise ValueError(f"unknown canonical signal(s) {bad}")
        return v


class SteeringParams(_Block):
    """``ingestion.derive.steering``: the steering angle's zero offset and the centred angle
    (:mod:`onroad.pipelines.ingestion.steering`).

    Attributes:
        min_speed_kmh: only samples at or above this speed count as possibly straight driving
            (at speed the angle stays near the straight-ahead position), km/h.
        window_deg: samples farther than this from the median angle (curves, manoeuvres) are
            left out of the offset estimate, deg.
        bandwidth_deg: width of the Gaussian kernel of the mode search (the driver's
            corrections on a straight road are about this large), deg.
        min_straight_s: fewer samples than this (in s of 10 Hz data) and the drive's offset is
            not estimated from the drive itself (the campaign's median offset is used), s.
        smoothing_s: length of the centred moving average applied to the centred angle, s.
        scope: ``campaign`` (the sensor's zero is one property of the campaign: the median of
            the drives' estimates, each drive's own estimate being noisy by the driver's slow
            corrections, ~0.1-0.3 deg) or ``drive`` (each drive its own estimate).
        max_drive_deviation_deg: with ``scope: campaign``, a drive whose own estimate is
            farther than this from the campaign's keeps its own (the sensor was re-zeroed or
            re-mounted), deg.
    """

    min_speed_kmh: float = Field(default=30.0, ge=0.0)
    window_deg: PositiveFloat = 10.0
    bandwidth_deg: PositiveFloat = 0.5
    min_straight_s: float = Field(default=20.0, ge=0.0)
    smoothing_s: float = Field(default=0.5, ge=0.0, le=10.0)
    scope: Literal["campaign", "drive"] = "campaign"
    max_drive_deviation_deg: PositiveFloat = 1.0


class UnitCheckParams(_Block):
    """``ingestion.derive.unit_checks``: the logged signals checked against each other for the
    classic unit mix-ups (:mod:`onroad.pipelines.ingestion.unit_checks`).

    Attributes:
        enabled: run the checks (false: every drive passes unchecked).
        min_speed_kmh: samples of the speed ratios: the CAN speed or its reference (the speed
            from motor speed, gear ratio and wheel radius; the GNSS speed) above this, km/h.
        min_samples: fewer samples (10 Hz) than this and a ratio is not checked.
        consistent_within: a ratio within this of 1 is consistent (dynamic tyre radius,
            speedometer offset, slip), fraction.
        mixup_within: a ratio within this (relative) of a unit factor (mph, m/s, knots, rad/s)
            names that mix-up, fraction.
        min_acceleration_mps2: samples of the sign checks: the car speeding up by more than
            this (above ``min_speed_kmh``): the motor drives, the battery discharges, m/s^2.
        min_traction_power_w: samples of the battery-size check: mechanical power above this
            (driving hard enough that unlogged loads weigh little), W.
        power_ratio_range: the battery power net of the logged auxiliaries over the mechanical
            power while driving (the drive unit's input over its output: 1.05-1.3 at these
            loads, 1.03-1.30 on the generated campaigns) outside this range is reported; a
            speed in mph under a motor speed derived from it reads 1.6 times high (1.75-2.1).
        aux_power_range_w: what an EV's HV auxiliaries draw, W (the DC/DC's 12 V load alone
            is ~150-600 W; heating and air-conditioning add up to ~10 kW): a logged auxiliary
            power that is positive but whose 95th percentile stays below the low end is a kW
            signal read as W, a drive median above the high end a W signal scaled as kW.
        min_drives_to_propagate: a finding is carried over to the drives of the same source
            (CAN, decoded tables: one map each) a check could not run on when at least this
            many of them ran it and all found the same.
    """

    enabled: bool = True
    min_speed_kmh: float = Field(default=20.0, gt=0.0)
    min_samples: int = Field(default=100, ge=10)
    consistent_within: float = Field(default=0.10, gt=0.0, lt=0.3)
    mixup_within: float = Field(default=0.05, gt=0.0, lt=0.2)
    min_acceleration_mps2: float = Field(default=1.0, gt=0.0)
    min_traction_power_w: float = Field(default=20000.0, gt=0.0)
    power_ratio_range: tuple[float, float] = (0.9, 1.6)
    aux_power_range_w: tuple[float, float] = (20.0, 20000.0)
    min_drives_to_propagate: int = Field(default=2, ge=1)

    @field_validator("power_ratio_range")
    @classmethod
    def _range(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0.0 < v[0] < 1.0 < v[1]:
            raise ValueError("expected [low, high] with 0 < low < 1 < high")
        return v

    @field_validator("aux_power_range_w")
    @classmethod
    def _aux_range(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0.0 < v[0] < v[1]:
            raise ValueError("expected [low, high] in W with 0 < low < high")
        return v


class DeriveParams(_Block):
    """``ingestion.derive``: derived signals.

    Attributes:
        acceleration: derivative spec for acceleration from speed
            (:mod:`onroad.signals.derivatives`).
        steering: the steering zero offset and the centred angle (:class:`SteeringParams`).
        unit_checks: the signals against each other (:class:`UnitCheckParams`).
    """

    acceleration: dict[str, Any] = {"method": "savgol", "window": 11, "polyorder": 2}
    steering: SteeringParams = SteeringParams()
    unit_checks: UnitCheckParams = UnitCheckParams()

    @field_validator("acceleration")
    @classmethod
    def _spec(cls, v: dict[str, Any]) -> dict[str, Any]:
        return normalise_derivative_spec(v)


class IngestionParams(_Block):
    """The whole ``ingestion`` block."""

    recordings: RecordingParams = RecordingParams()
    imu: ImuParams = ImuParams()
    clock: ClockParams = ClockParams()
    resample: ResampleParams = ResampleParams()
    derive: DeriveParams = DeriveParams()


def params_block(model: type[_Block], data: Any, key: str) -> Any:
    """Validate one ``ingestion.<key>`` block (a dict from Kedro, or already a model)."""
    if isinstance(data, model):
        return data
    return validate_model(model, data or {}, f"{_SOURCE} (key ingestion.{key})")
