"""The steps of the selection stage ``select_gear_samples`` of the efficiency-map chain.

One map case (gear x direction): check its parameters and the table, leave out drives whose
battery sign is flipped, order the table and apply the campaign's power calibration, then keep
the samples in the gear with the direction's torque, inside the SOC window, away from gear
changes and torque transients, in contiguous segments. Each step names the case in its messages
and raises a :class:`NoSamplesError` when nothing is left (the case is then *not estimated*).
Plain numerics on tables, no Kedro.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.pipelines.efficiency_map.calibration import (
    apply_power_calibration,
    estimate_power_calibration,
)
from onroad.pipelines.efficiency_map.campaign_calibration import (
    calibration_block,
    shared_calibration,
    without_flipped_drives,
)
from onroad.pipelines.efficiency_map.selection import (
    gear_of,
    near_shift,
    sorted_by_drive_time,
    transient,
)
from onroad.pipelines.efficiency_map.state import (
    DIRECTIONS,
    EfficiencyMapError,
    MissingGearError,
    NoSamplesError,
    require,
)
from onroad.signals.segments import label_segments

logger = logging.getLogger(__name__)

COLUMN_GROUPS: dict[str, tuple[str, ...]] = {
    "mechanical": ("motor_speed_rpm", "motor_torque_nm"),
    "electrical": ("battery_current_a", "battery_voltage_v", "aux_power_w"),
}
COLUMN_GROUPS["all"] = COLUMN_GROUPS["mechanical"] + COLUMN_GROUPS["electrical"]
"""Column groups of the time-domain smoothing (seed Table 4.5 "columns to smooth")."""

SAMPLE_COLUMNS = ("drive", "time_s", "gear", "soc_pct", *COLUMN_GROUPS["all"])
"""Columns of ``drives_primary`` a map case reads."""


@dataclass(frozen=True)
class Case:
    """The case (gear x direction) a selection is for; names it in messages and warnings."""

    gear: int
    direction: str

    @property
    def name(self) -> str:
        return f"gear{self.gear}_{self.direction}"

    def warn(self, note: str) -> None:
        logger.warning("efficiency_map gear%d_%s: %s", self.gear, self.direction, note)


def selection_case(primary: pd.DataFrame, params: dict[str, Any],
                    vehicle: dict[str, Any]) -> Case:
    """Check the parameters, the vehicle's gears and the table's columns; the case."""
    require(params, ("gear", "direction", "soc_min_pct", "soc_max_pct"), "select_gear_samples")
    case = Case(int(params["gear"]), str(params["direction"]))
    if case.direction not in DIRECTIONS:
        raise EfficiencyMapError(
            f"efficiency_map.select_gear_samples.direction must be one of {DIRECTIONS}, "
            f"got {case.direction!r}"
        )
    n_gears = int(vehicle.get("n_gears", len(vehicle.get("gear_ratios", []))))
    if not 1 <= case.gear <= n_gears:
        msg = f"case {case.name}: vehicle {vehicle.get('name', '?')!r} has {n_gears} gear(s)"
        raise MissingGearError(msg, advice="Check gear_ratios in vehicle.yml.")
    missing = [c for c in SAMPLE_COLUMNS if c not in primary.columns]
    if missing:
        raise EfficiencyMapError(f"drives_primary lacks columns {missing}")
    return case


def without_flipped_drives_noted(primary: pd.DataFrame, params: dict[str, Any],
                                 case: Case) -> tuple[pd.DataFrame, tuple[str, ...]]:
    """Leave out the drives whose battery current has the wrong sign; the note saying so."""
    primary, flipped = without_flipped_drives(primary, params)
    notes: tuple[str, ...] = ()
    if flipped:
        notes = (f"drives {', '.join(flipped)} left out: their battery current has the wrong "
                 "sign (add `scale: -1` to hv_battery_current for them)",)
        case.warn(notes[0])
    return primary, notes


def calibrated(primary: pd.DataFrame, params: dict[str, Any], vehicle: dict[str, Any],
                case: Case, record: Mapping[str, Any] | None
                ) -> tuple[pd.DataFrame, np.ndarray, Any]:
    """Sort by drive and time, find each sample's gear, apply the power calibration (the
    campaign's ``record`` unless the case overrides its parameters; then the case's own
    estimate): ``(primary, gear, calibration)``."""
    primary = sorted_by_drive_time(primary)
    gear = gear_of(primary, vehicle)
    calibration = shared_calibration(record, params)
    if calibration is None:
        calibration = estimate_power_calibration(primary, vehicle, gear, calibration_block(params))
    primary = apply_power_calibration(primary, calibration)
    if calibration.status == "not_estimated":
        case.warn(calibration.note())
    return primary, gear, calibration


def operating_mask(primary: pd.DataFrame, gear: np.ndarray, params: dict[str, Any],
                    case: Case) -> np.ndarray:
    """Samples in the gear, not in neutral or a dropout, at ``>= min_motor_speed_rpm`` with
    the direction's torque (``|T| >= min_torque_nm``, N m) and a finite battery current and
    voltage."""
    speed_rpm = primary["motor_speed_rpm"].to_numpy(dtype=float)
    torque_nm = primary["motor_torque_nm"].to_numpy(dtype=float)
    t_min_nm = float(params.get("min_torque_nm", 0.0))
    in_gear = gear == case.gear
    if not in_gear.any():
        raise NoSamplesError(
            f"case {case.name}: drives_primary has no sample in gear "
            f"{case.gear} (gears seen: {sorted(set(gear[np.isfinite(gear)].astype(int)))}); "
            "drive that gear to get its map"
        )
    ok = in_gear & ~primary["neutral"].fillna(False).to_numpy(dtype=bool)
    ok &= ~primary["gap"].fillna(False).to_numpy(dtype=bool)
    ok &= speed_rpm >= float(params.get("min_motor_speed_rpm", 0.0))
    ok &= (torque_nm >= t_min_nm) if case.direction == "motoring" else (torque_nm <= -t_min_nm)
    for c in ("battery_current_a", "battery_voltage_v"):
        ok &= np.isfinite(primary[c].to_numpy(dtype=float))
    if not ok.any():
        raise NoSamplesError(
            f"case {case.name}: {int(in_gear.sum())} samples in gear "
            f"{case.gear}, none with {case.direction} torque (|T| >= {t_min_nm} N m) at "
            f">= {params.get('min_motor_speed_rpm', 0)} 1/min"
        )
    return ok


def soc_window(primary: pd.DataFrame, ok: np.ndarray, params: dict[str, Any],
                case: Case) -> tuple[np.ndarray, tuple[str, ...]]:
    """``ok`` samples with ``soc_min_pct <= SOC <= soc_max_pct`` (%; not applied on drives
    without a logged SOC, with a note saying so)."""
    soc = primary["soc_pct"].to_numpy(dtype=float)
    notes: tuple[str, ...] = ()
    lo, hi = float(params["soc_min_pct"]), float(params["soc_max_pct"])
    soc_logged = pd.Series(np.isfinite(soc)).groupby(primary["drive"].to_numpy()).transform(
        "any").to_numpy(bool)
    if not soc_logged.all():  # hv_battery_soc not logged on some drives: no window there
        unlogged = sorted({str(d) for d in primary.loc[~soc_logged, "drive"].unique()})
        notes = (f"hv_battery_soc not logged on {', '.join(unlogged)}: the SOC window "
                 f"{lo:g}..{hi:g} % is not applied there",)
        case.warn(notes[-1])
        soc = np.where(soc_logged, soc, 0.5 * (lo + hi))
    in_soc = ok & (soc >= lo) & (soc <= hi)
    if not in_soc.any():
        seen = soc[ok & np.isfinite(soc)]
        rng = f"{seen.min():.1f}..{seen.max():.1f} %" if seen.size else "no SOC values"
        raise NoSamplesError(
            f"case {case.name}: the SOC window soc_min_pct={lo} .. "
            f"soc_max_pct={hi} removes all {int(ok.sum())} samples (their SOC: {rng}); widen "
            "the window in parameters_efficiency_map.yml"
        )
    return in_soc, notes


def segment_samples(primary: pd.DataFrame, gear: np.ndarray, in_soc: np.ndarray,
                     params: dict[str, Any], case: Case) -> pd.DataFrame:
    """Drop samples near a gear change or in a torque transient; the contiguous runs of
    ``>= min_segment_samples`` become ``segment`` s; the selected samples' table."""
    keep = in_soc & ~near_shift(primary, gear, float(params.get("exclude_around_shift_s", 0.0)))
    keep &= ~transient(primary, params.get("max_torque_rate_nm_per_s"))
    seg = label_segments(primary, keep, min_samples=int(params.get("min_segment_samples", 1)))
    rows = seg.to_numpy() >= 0
    if not rows.any():
        raise NoSamplesError(
            f"case {case.name}: no contiguous run of "
            f">= {params.get('min_segment_samples')} samples away from gear changes"
        )
    samples = primary.loc[rows, list(SAMPLE_COLUMNS)].copy()
    samples["segment"] = seg.to_numpy()[rows]
    samples["aux_power_w"] = samples["aux_power_w"].astype(float)
    return samples.reset_index(drop=True)
