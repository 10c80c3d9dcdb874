"""``drives.yml``: per-drive metadata (optional; raw-data contract).

``drive_017: {drive_mode: sport, suspension_level: low, purpose: gear_strategy, start: ...,
ambient_temperature_c: 18.5, ambient_pressure_kpa: 98.7, wind_speed_mps: 2.1, wind_from_deg: 250}``.
Enumeration values must be the canonical names of :data:`onroad.schema.ENUM_SIGNALS`. Values
here fill in what a recording lacks; a logged signal wins. The weather keys are checked for
their unit (a temperature in kelvin, a pressure in hPa or Pa is refused with a hint).
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, RootModel, field_validator

from onroad.config.errors import ConfigError, as_mapping, validate_model
from onroad.schema import ENUM_SIGNALS

AIR_TEMPERATURE_RANGE_C = (-60.0, 60.0)
"""Air temperatures a drive can have, deg C (drives.yml and the logged signal are checked)."""
AIR_PRESSURE_RANGE_KPA = (50.0, 120.0)
"""Air pressures a drive can have, kPa (~5500 m above sea level to below it)."""


def air_temperature_hint(value_c: float) -> str:
    """What a temperature outside :data:`AIR_TEMPERATURE_RANGE_C` probably is ('' if unclear)."""
    return " (it looks like kelvin: subtract 273.15)" if 200.0 <= value_c <= 340.0 else ""


def air_pressure_hint(value_kpa: float) -> str:
    """What a pressure outside :data:`AIR_PRESSURE_RANGE_KPA` probably is ('' if unclear)."""
    return (" (it looks like hPa/mbar: divide by 10)" if 500.0 <= value_kpa <= 1200.0 else
            " (it looks like Pa: divide by 1000)" if 50000.0 <= value_kpa <= 120000.0 else
            " (it looks like bar: multiply by 100)" if 0.5 <= value_kpa <= 1.2 else "")


DriveModeName = Literal[ENUM_SIGNALS["drive_mode"]]  # type: ignore[valid-type]
SuspensionLevelName = Literal[ENUM_SIGNALS["suspension_level"]]  # type: ignore[valid-type]


class DriveMeta(BaseModel):
    """Metadata of one drive.

    Attributes:
        drive_mode: canonical drive mode, or None.
        suspension_level: canonical suspension level, or None.
        spoiler_level: spoiler position (name or integer), or None.
        purpose: a note for people (the pipelines never select by it).
        start: drive start (naive datetimes are taken as UTC); needed by decoded tables whose
            time origin is ``drive_start``.
        ambient_temperature_c: air temperature during the drive, deg C; fills the primary
            column ``ambient_temperature_c`` when the drive does not log it.
        ambient_pressure_kpa: air pressure during the drive, kPa; fills
            ``ambient_pressure_kpa`` when not logged.
        wind_speed_mps: mean wind speed of a stationary anemometer, m/s.
        wind_from_deg: direction the wind comes from, deg clockwise from north (0..360).
    Other keys are kept as notes.
    """

    model_config = ConfigDict(extra="allow", frozen=True)

    drive_mode: DriveModeName | None = None
    suspension_level: SuspensionLevelName | None = None
    spoiler_level: str | int | None = None
    purpose: str | None = None
    start: datetime | None = None
    ambient_temperature_c: float | None = None
    ambient_pressure_kpa: float | None = None
    wind_speed_mps: float | None = Field(default=None, ge=0.0, le=60.0)
    wind_from_deg: float | None = Field(default=None, ge=0.0, le=360.0)

    @field_validator("ambient_temperature_c")
    @classmethod
    def _celsius(cls, v: float | None) -> float | None:
        lo, hi = AIR_TEMPERATURE_RANGE_C
        if v is not None and not lo <= v <= hi:
            raise ValueError(f"must be an air temperature in deg C between {lo:g} and {hi:g}"
                             f"{air_temperature_hint(v)}")
        return v

    @field_validator("ambient_pressure_kpa")
    @classmethod
    def _kilopascal(cls, v: float | None) -> float | None:
        lo, hi = AIR_PRESSURE_RANGE_KPA
        if v is not None and not lo <= v <= hi:
            raise ValueError(f"must be an air pressure in kPa between {lo:g} and {hi:g}"
                             f"{air_pressure_hint(v)}")
        return v
    @field_validator("start")
    @classmethod
    def _utc(cls, v: datetime | None) -> datetime | None:
        if v is not None and v.tzinfo is None:
            return v.replace(tzinfo=timezone.utc)
        return v

    @property
    def start_unix_s(self) -> float | None:
        """``start`` as Unix epoch seconds, or None."""
        return None if self.start is None else self.start.timestamp()

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict (``start`` as ISO text and ``start_unix_s``); None values dropped."""
        out = {k: v for k, v in self.model_dump().items() if v is not None}
        if self.start is not None:
            out["start"] = self.start.isoformat()
            out["start_unix_s"] = self.start_unix_s
        return out


class DrivesFile(RootModel[dict[str, DriveMeta]]):
    """The whole ``drives.yml``: drive name -> :class:`DriveMeta`."""

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return {str(k): v.to_dict() for k, v in self.root.items()}


def parse_drives(data: Any, source: str | Path = "drives.yml") -> DrivesFile:
    """Validate a loaded ``drives.yml`` (``None``/absent -> no drives); errors name the drive
    and the field, e.g. ``drive_017.drive_mode``."""
    if data is None:
        return DrivesFile({})
    data = as_mapping(data, source)
    bad = [k for k, v in data.items() if v is not None and not isinstance(v, dict)]
    if bad:
        raise ConfigError(
            source,
            [f"drive {k!r} must map to a mapping like {{drive_mode: sport}}, got {data[k]!r}"
             for k in bad],
            "Write one `drive_name: {key: value, ...}` line per drive.",
        )
    clean = {str(k): (v or {}) for k, v in data.items()}
    return validate_model(DrivesFile, clean, source)
