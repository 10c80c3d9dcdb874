"""Parameter blocks of the ingestion pipeline (``conf/base/parameters_ingestion.yml``).

Each node validates its block with one of these models, so a typo or an out-of-range value is a
:class:`~onroad.config.errors.ConfigError` naming ``parameters_ingestion.yml`` and the key.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, field_validator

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
        on_unreadable: ``skip`` (log the error paragraph, report the drive, go on) or ``raise``.
    """

    on_unreadable: Literal["skip", "raise"] = "skip"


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
        can_speed_latency_s: latency of the CAN vehicle speed behind the GNSS speed, s.
    """

    max_offset_s: PositiveFloat = 10.0
    grid_step_s: PositiveFloat = Field(default=0.02, le=0.5)
    min_correlation: float = Field(default=0.9, gt=0.0, le=1.0)
    min_speed_std_kmh: float = Field(default=1.0, ge=0.0)
    min_overlap_s: float = Field(default=30.0, ge=0.0)
    can_speed_latency_s: float = Field(default=0.0, ge=-1.0, le=1.0)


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


class DeriveParams(_Block):
    """``ingestion.derive``: derived signals.

    Attributes:
        acceleration: derivative spec for acceleration from speed
            (:mod:`onroad.signals.derivatives`).
    """

    acceleration: dict[str, Any] = {"method": "savgol", "window": 11, "polyorder": 2}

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
