"""From resampled signals to the primary table (no Kedro, no I/O).

Dtypes of the primary columns (:data:`onroad.schema.PRIMARY_COLUMNS`): ``drive`` string,
``gear`` nullable Int64, ``neutral``/``brake``/``gap`` bool (False when unknown),
``suspension_level``/``drive_mode``/``spoiler_level`` string (missing = <NA>), every other
column float64 in the unit of its name.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.units import KMH_PER_MPS, rpm_to_radps
from onroad.schema import (
    AMBIENT_FROM_DRIVES_YML,
    BOOLEAN_SIGNALS,
    CAN_SIGNALS,
    CANONICAL_TO_PRIMARY,
    ENUM_SIGNALS,
    HELD_SIGNALS,
    IMU_SIGNALS,
    PRIMARY_COLUMNS,
    TEXT_SIGNALS,
)
from onroad.signals.derivatives import acceleration_mps2
from onroad.pipelines.ingestion.steering import centred_steering
from onroad.signals.resample import ResampledDrive

HELD: frozenset[str] = frozenset((*HELD_SIGNALS, *ENUM_SIGNALS, *BOOLEAN_SIGNALS))
META_FILLABLE: tuple[str, ...] = (*TEXT_SIGNALS, *AMBIENT_FROM_DRIVES_YML)
"""Signals that drives.yml may supply when a recording lacks them (text signals under their
canonical name, ambient temperature/pressure under their primary column name)."""


def _text(values: np.ndarray) -> pd.Series:
    def fmt(x: Any) -> Any:
        if x is None or (isinstance(x, float) and np.isnan(x)):
            return None
        if isinstance(x, (float, np.floating)) and float(x).is_integer():
            return str(int(x))
        return str(x)

    return pd.Series([fmt(x) for x in values], dtype="string")


def resampled_frame(drive: str, res: ResampledDrive, gap_signals: list[str]) -> pd.DataFrame:
    """Wide 10 Hz frame of one drive with primary column names (signals absent = missing).

    ``gap`` is True where any present signal of ``gap_signals`` is inside a dropout.
    """
    n = res.grid_s.size
    cols: dict[str, Any] = {"drive": pd.Series([drive] * n, dtype="string"),
                            "time_s": res.grid_s}
    for name in (*CAN_SIGNALS, *IMU_SIGNALS):
        col = CANONICAL_TO_PRIMARY[name]
        v = res.values.get(name)
        if name in TEXT_SIGNALS:
            cols[col] = _text(v) if v is not None else pd.Series([None] * n, dtype="string")
        elif name == "gear_selected":
            g = np.full(n, np.nan) if v is None else np.asarray(v, dtype=float)
            cols[col] = pd.array(np.where(np.isfinite(g), np.rint(g), np.nan), dtype="Float64"
                                 ).astype("Int64")
        elif name in BOOLEAN_SIGNALS:
            b = np.zeros(n) if v is None else np.nan_to_num(np.asarray(v, dtype=float))
            cols[col] = b > 0.5
        else:
            cols[col] = np.full(n, np.nan) if v is None else np.asarray(v, dtype=float)
    gap = np.zeros(n, dtype=bool)
    for name in gap_signals:
        if name in res.gaps:
            gap |= res.gaps[name]
    cols["gap"] = gap
    return pd.DataFrame(cols)


def fill_from_meta(frame: pd.DataFrame, meta: Mapping[str, Any] | None) -> tuple[pd.DataFrame, list[str]]:
    """Constant drives.yml values for signals the recording lacks entirely (a logged signal
    wins): ``suspension_level``, ``drive_mode``, ``spoiler_level`` (drives.yml key = canonical
    name) and ``ambient_temperature`` / ``ambient_pressure`` (drives.yml keys
    ``ambient_temperature_c`` / ``ambient_pressure_kpa``, deg C / kPa). Returns the frame and
    the canonical names filled."""
    filled: list[str] = []
    if not meta:
        return frame, filled
    out = frame
    for name in META_FILLABLE:
        col = CANONICAL_TO_PRIMARY[name]
        if name in AMBIENT_FROM_DRIVES_YML:
            value = meta.get(AMBIENT_FROM_DRIVES_YML[name])
            if value is not None and out[col].isna().all():
                out = out.assign(**{col: np.full(len(out), float(value))})
                filled.append(name)
            continue
        value = meta.get(name)
        if value is not None and out[col].isna().all():
            out = out.assign(**{col: pd.Series([str(value)] * len(out), dtype="string",
                                               index=out.index)})
            filled.append(name)
    return out, filled


def derive_columns(frame: pd.DataFrame, vehicle: Mapping[str, Any],
                   acceleration_spec: Mapping[str, Any], steering_offset_deg: float = np.nan,
                   steering_smoothing_s: float = 0.5) -> tuple[pd.DataFrame, list[str]]:
    """Derived signals of one drive (schema ``DERIVED_COLUMNS``) and the fallbacks used.

    * a vehicle with one gear and no logged ``gear_selected`` gets gear 1;
    * no logged ``engine_rpm``: motor speed = v / r * ratio (1/min), where the gear is known;
    * ``gear_ratio``: ratio of the gear in use, NaN in neutral or for an unknown gear;
    * ``acceleration_mps2`` = d(v)/dt (km/h -> m/s^2) with ``acceleration_spec``;
    * ``motor_speed_radps``, ``mechanical_power_w`` = T * omega (W, positive when driving),
      ``battery_power_w`` = U * I (W, positive when discharging);
    * ``aux_power_w`` + vehicle.yml's ``unlogged_auxiliary_power_w`` where the auxiliary power
      is logged (:func:`with_unlogged_auxiliary_load`);
    * ``steering_angle_centred_deg`` = angle - ``steering_offset_deg``, smoothed over
      ``steering_smoothing_s`` (:func:`~onroad.pipelines.ingestion.steering.centred_steering`;
      NaN when the angle is not logged or the offset is unknown).

    Rows with ``gap`` get NaN in every numeric column (gear <NA>, booleans False).
    """
    derived: list[str] = []
    out = frame.copy()
    ratios = np.asarray(vehicle["gear_ratios"], dtype=float)
    n_gears = ratios.size
    if out["gear"].isna().all() and n_gears == 1:
        out["gear"] = pd.array(np.ones(len(out), dtype=np.int64), dtype="Int64")
        derived.append("gear_selected")
    gear = out["gear"].to_numpy(dtype=float, na_value=np.nan)
    valid = np.isfinite(gear) & (gear >= 1) & (gear <= n_gears) & ~out["neutral"].to_numpy()
    ratio = np.full(len(out), np.nan)
    ratio[valid] = ratios[gear[valid].astype(int) - 1]
    out["gear_ratio"] = ratio
    speed_kmh = out["vehicle_speed_kmh"].to_numpy(dtype=float)
    if out["motor_speed_rpm"].isna().all() and np.isfinite(speed_kmh).any():
        wheel_radps = speed_kmh / KMH_PER_MPS / float(vehicle["wheel_radius_m"])
        motor_rpm = wheel_radps * ratio * 60.0 / (2.0 * np.pi)
        if np.isfinite(motor_rpm).any():
            out["motor_speed_rpm"] = motor_rpm
            derived.append("engine_rpm")
    t = out["time_s"].to_numpy(dtype=float)
    out["acceleration_mps2"] = acceleration_mps2(t, speed_kmh, acceleration_spec)
    radps = rpm_to_radps(out["motor_speed_rpm"].to_numpy(dtype=float))
    out["motor_speed_radps"] = radps
    out["mechanical_power_w"] = out["motor_torque_nm"].to_numpy(dtype=float) * radps
    out["battery_power_w"] = (out["battery_voltage_v"].to_numpy(dtype=float)
                              * out["battery_current_a"].to_numpy(dtype=float))
    out["aux_power_w"] = with_unlogged_auxiliary_load(
        out["aux_power_w"].to_numpy(dtype=float), vehicle.get("unlogged_auxiliary_power_w"))
    out["steering_angle_centred_deg"] = centred_steering(
        out["steering_wheel_angle_deg"].to_numpy(dtype=float), steering_offset_deg,
        steering_smoothing_s)
    gap = out["gap"].to_numpy(dtype=bool)
    if gap.any():
        for col in out.columns:
            if col in ("drive", "time_s", "gap") or col in (CANONICAL_TO_PRIMARY[s] for s in TEXT_SIGNALS):
                continue
            if col == "gear":
                out.loc[gap, col] = pd.NA
            elif out[col].dtype == bool:
                out.loc[gap, col] = False
            else:
                out.loc[gap, col] = np.nan
    return out[list(PRIMARY_COLUMNS)], derived


def with_unlogged_auxiliary_load(aux_power_w: np.ndarray, unlogged_w: float | None
                                 ) -> np.ndarray:
    """The auxiliary power drawn from the HV bus, W: the logged one plus the mean load it leaves
    out (vehicle.yml ``unlogged_auxiliary_power_w``, W; ``None`` = 0). Samples where the
    auxiliary power is not logged (NaN) stay NaN: the consumers treat those as not logged."""
    aux = np.asarray(aux_power_w, dtype=float)
    return aux + float(unlogged_w) if unlogged_w else aux.copy()


def empty_primary() -> pd.DataFrame:
    """A primary table with no rows and the right dtypes."""
    cols: dict[str, Any] = {}
    for c in PRIMARY_COLUMNS:
        if c in ("drive", *(CANONICAL_TO_PRIMARY[s] for s in TEXT_SIGNALS)):
            cols[c] = pd.Series([], dtype="string")
        elif c == "gear":
            cols[c] = pd.Series([], dtype="Int64")
        elif c in ("neutral", "brake", "gap"):
            cols[c] = pd.Series([], dtype=bool)
        else:
            cols[c] = pd.Series([], dtype=float)
    return pd.DataFrame(cols)
