"""``decoded/columns.yml``: how to read already-decoded tables (raw-data contract).

```yaml
csv: {sep: ";", decimal: ".", encoding: latin-1}
time: {column: "Time [s]", unit: s, origin: drive_start}   # or origin: unix
signals:
  vehicle_speed: {column: "Velocity [km/h]"}
  hv_battery_current: {column: "Battery Current [A]", scale: -1.0}
  dcdc_power_hv: {columns: ["AirCon Power [kW]", "Heating Power CAN [kW]"], scale: 1000.0}
```
A physical value is ``(sum of the columns) * scale + offset`` in the canonical unit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from onroad.config.errors import ConfigError, unknown_keys_message, validate_model
from onroad.schema import CAN_SIGNALS, IMU_SIGNALS

CANONICAL_SIGNALS: tuple[str, ...] = (*CAN_SIGNALS, *IMU_SIGNALS)

TIME_UNIT_TO_S: dict[str, float] = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "min": 60.0,
                                    "h": 3600.0}


class CsvOptions(BaseModel):
    """How to parse the CSV text: separator, decimal mark, encoding, header lines to skip."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    sep: str = ","
    decimal: str = "."
    encoding: str = "utf-8"
    skiprows: int = Field(default=0, ge=0)


class TimeSpec(BaseModel):
    """The time column.

    Attributes:
        column: its header.
        unit: s, ms, us, ns, min, h, or ``datetime`` (text timestamps, naive = UTC).
        origin: ``drive_start`` (relative to drives.yml ``start``), ``unix`` (epoch seconds on
            the logger's clock) or ``relative`` (relative, absolute time unknown).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    column: str = "time"
    unit: Literal["s", "ms", "us", "ns", "min", "h", "datetime"] = "s"
    origin: Literal["drive_start", "unix", "relative"] = "unix"


class ColumnRef(BaseModel):
    """One canonical signal: a column (or the sum of several), then ``* scale + offset``;
    ``values`` maps raw values of an enumeration to canonical names."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    column: str | None = None
    columns: list[str] | None = None
    scale: float = 1.0
    offset: float = 0.0
    values: dict[int | str, str | bool | int | float] | None = None

    @model_validator(mode="after")
    def _one_source(self) -> "ColumnRef":
        if (self.column is None) == (self.columns is None):
            raise ValueError("give exactly one of `column` or `columns`")
        if self.columns is not None and len(self.columns) == 0:
            raise ValueError("`columns` must list at least one column")
        return self

    @property
    def source_columns(self) -> list[str]:
        return [self.column] if self.column is not None else list(self.columns or [])


class ColumnsSpec(BaseModel):
    """The whole ``columns.yml``; without the file, tables must use canonical names and a
    ``time`` column in Unix seconds."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    csv: CsvOptions = CsvOptions()
    time: TimeSpec = TimeSpec()
    signals: dict[str, ColumnRef] = Field(default_factory=dict)

    @field_validator("signals", mode="before")
    @classmethod
    def _shorthand(cls, v: Any) -> Any:
        if isinstance(v, dict):
            return {k: ({"column": c} if isinstance(c, str) else c) for k, c in v.items()}
        return v

    @field_validator("signals")
    @classmethod
    def _canonical(cls, v: dict[str, ColumnRef]) -> dict[str, ColumnRef]:
        unknown = [k for k in v if k not in CANONICAL_SIGNALS]
        if unknown:
            raise ValueError(
                "unknown canonical signal(s) "
                + unknown_keys_message(unknown, CANONICAL_SIGNALS)
                + f"; canonical names are {', '.join(CANONICAL_SIGNALS)}"
            )
        return v


def parse_columns(data: Any, source: str | Path = "columns.yml") -> ColumnsSpec:
    """Validate a loaded ``columns.yml`` (``None`` = the defaults above)."""
    if data is None:
        return ColumnsSpec()
    if not isinstance(data, dict):
        raise ConfigError(source, [f"the top level must be a mapping, got {type(data).__name__}"])
    return validate_model(ColumnsSpec, data, source)
