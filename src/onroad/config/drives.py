"""``drives.yml``: per-drive metadata (optional; raw-data contract).

``drive_017: {drive_mode: sport, suspension_level: low, purpose: gear_strategy, start: ...}``.
Enumeration values must be the canonical names of :data:`onroad.schema.ENUM_SIGNALS`. Values
here fill in what a recording lacks; a logged signal wins.
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, RootModel, field_validator

from onroad.config.errors import ConfigError, as_mapping, validate_model
from onroad.schema import ENUM_SIGNALS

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
    Other keys are kept as notes.
    """

    model_config = ConfigDict(extra="allow", frozen=True)

    drive_mode: DriveModeName | None = None
    suspension_level: SuspensionLevelName | None = None
    spoiler_level: str | int | None = None
    purpose: str | None = None
    start: datetime | None = None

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
