"""The data carried through the efficiency-map chain, and the pipeline's errors."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import pandas as pd

from onroad.estimation import InsufficientDataError

DIRECTIONS = ("motoring", "regen")
MAP_COLUMNS = ("motor_speed_rpm", "motor_torque_nm", "efficiency", "n_samples", "std")
"""Columns of the map table (results contract: ``06_models/efficiency_map/gear<N>_<dir>.csv``)."""
COMPARISON_COLUMNS = ("gear", "direction", "mae_pct_points", "rmse_pct_points", "n_points")
"""Columns of ``08_reporting/efficiency_map_comparison.csv`` (results contract)."""


class EfficiencyMapError(ValueError):
    """Bad input or parameters for the efficiency-map pipeline (base class)."""


def require(params: Mapping[str, Any], keys: tuple[str, ...], stage: str) -> None:
    """Raise :class:`EfficiencyMapError` naming the stage's ``keys`` missing from ``params``."""
    missing = [k for k in keys if k not in params]
    if missing:
        raise EfficiencyMapError(
            f"efficiency_map.{stage}: parameters {missing} missing "
            "(conf/base/parameters_efficiency_map.yml)"
        )


class NoSamplesError(EfficiencyMapError, InsufficientDataError):
    """A selection or filter left no samples (named: which filter, which parameter): the case
    is not estimated."""


class BatterySignError(EfficiencyMapError, InsufficientDataError):
    """Battery power has the wrong sign convention in every drive (drives where only some do
    are left out of the map and named)."""


class MissingGearError(EfficiencyMapError, InsufficientDataError):
    """A case asks for a gear the vehicle does not have."""

    absent_by_default = True


@dataclass(frozen=True)
class MapState:
    """What one efficiency-map case carries from stage to stage.

    Attributes:
        gear: gear number (1 = first gear, as ``vehicle.gear_ratios[0]``).
        direction: ``"motoring"`` (torque > 0) or ``"regen"`` (torque < 0).
        samples: the selected 10 Hz samples; columns grow through the stages: ``segment``
            (contiguous run id), then ``mechanical_power_w``/``electrical_power_w``/
            ``efficiency`` (0..1, eq. 2.13), ``speed_norm``/``torque_norm`` (dimensionless),
            ``efficiency_smoothed`` (after the 2-D smoothing).
        speed_scale_rpm, torque_scale_nm: the normalisation (speed_norm = rpm / scale, ...).
        grid: the high-fidelity map table (:data:`MAP_COLUMNS`, covered cells only).
        log: ``(stage, n_samples_after)`` per stage, for reports and error messages.
        notes: what the results rest on (drives left out, filters skipped, the calibration).
        calibration: the :class:`~onroad.pipelines.efficiency_map.calibration.PowerCalibration`
            applied to the logged torque and speed before the selection (None: none).
    """

    gear: int
    direction: str
    samples: pd.DataFrame
    speed_scale_rpm: float | None = None
    torque_scale_nm: float | None = None
    grid: pd.DataFrame | None = None
    log: tuple[tuple[str, int], ...] = field(default_factory=tuple)
    notes: tuple[str, ...] = ()
    calibration: Any = None

    @property
    def case(self) -> str:
        return f"gear{self.gear}_{self.direction}"

    def evolve(self, stage: str, **changes: Any) -> MapState:
        """A copy with ``changes``, logging the sample count after ``stage``."""
        new = replace(self, **changes)
        return replace(new, log=(*self.log, (stage, len(new.samples))))


def empty_map_table() -> pd.DataFrame:
    """A map table with the contract's columns and no rows (a case not estimated)."""
    return pd.DataFrame({c: pd.Series(dtype=float) for c in MAP_COLUMNS})
