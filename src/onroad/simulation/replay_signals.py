"""The logged signals of one drive as values on its replay intervals.

A replay interval runs from a valid sample to the next one (both outside any gap); ``start``
indexes the intervals' first samples in the drive's rows ``d`` sorted by time. Continuous
signals give the mean of the interval's two ends, flags, levels and the gear the value at its
first end. The steps of :func:`onroad.simulation.replay_intervals.prepare_drive`; plain numerics.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd


def interval_values(x: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Mean of the two ends of each interval, in the unit of ``x``."""
    return 0.5 * (x[start] + x[start + 1])


def standstill_power_w(d: pd.DataFrame, valid: np.ndarray, max_abs_torque_nm: float,
                       min_samples: int) -> float:
    """Median battery power at standstill (speed 0, |motor torque| <= ``max_abs_torque_nm``)
    over the valid samples of one drive, W; NaN with fewer than ``min_samples`` such samples.
    At standstill the battery feeds only the auxiliaries (heating included) and the drivetrain's
    standby."""
    still = valid & (d["vehicle_speed_kmh"].to_numpy(float) <= 0.0)
    if "motor_torque_nm" in d:
        still &= np.abs(np.nan_to_num(d["motor_torque_nm"].to_numpy(float))) <= max_abs_torque_nm
    p = d["battery_power_w"].to_numpy(float)[still]
    p = p[np.isfinite(p)]
    return float(np.median(p)) if p.size >= min_samples else float("nan")


def aux_power_on_intervals(
    d: pd.DataFrame,
    valid: np.ndarray,
    start: np.ndarray,
    options: Mapping[str, Any],
    aux_default_w: float,
    idle_power_w: float,
) -> tuple[np.ndarray, bool, str]:
    """Auxiliary power per interval, W, whether it is logged, and its source: the logged
    ``aux_power_w`` (``logged``, when finite on most valid samples; a missing sample is filled
    as below), else the battery power at standstill minus the standby power ``idle_power_w``
    (``standstill``, :func:`standstill_power_w` with ``idle_max_abs_torque_nm`` and
    ``aux_standstill_min_samples``), else ``aux_default_w`` (``conf``)."""
    aux_raw = d["aux_power_w"].to_numpy(float) if "aux_power_w" in d else np.full(len(d), np.nan)
    aux_logged = bool(np.isfinite(aux_raw[valid]).mean() > 0.5) if valid.any() else False
    fill_w, aux_source = aux_default_w, "logged" if aux_logged else "conf"
    if not aux_logged:
        still = standstill_power_w(d, valid, float(options.get("idle_max_abs_torque_nm", 2.0)),
                                   int(options.get("aux_standstill_min_samples", 50)))
        if np.isfinite(still):
            fill_w, aux_source = max(still - idle_power_w, 0.0), "standstill"
    aux = interval_values(np.where(np.isfinite(aux_raw), aux_raw, fill_w), start)
    return aux, aux_logged, aux_source


def suspension_levels(d: pd.DataFrame, start: np.ndarray) -> np.ndarray:
    """The logged suspension level per interval (strings, ``""`` where not logged)."""
    if "suspension_level" in d:
        return d["suspension_level"].astype("string").fillna("").to_numpy(dtype=object)[start]
    return np.full(start.size, "", dtype=object)


def logged_flags(
    d: pd.DataFrame, start: np.ndarray, options: Mapping[str, Any]
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The logged ``neutral`` and ``brake`` flags per interval; None where the column is missing
    or the conf does not use it (``use_measured_neutral``, ``use_measured_brake``)."""
    neutral = _flag(d, "neutral", start, options.get("use_measured_neutral", True))
    braking = _flag(d, "brake", start, options.get("use_measured_brake", True))
    return neutral, braking


def _flag(d: pd.DataFrame, column: str, start: np.ndarray, use: Any) -> np.ndarray | None:
    if not (use and column in d):
        return None
    return d[column].fillna(False).to_numpy(bool)[start]


def logged_gear(d: pd.DataFrame, start: np.ndarray, n_gears: int) -> np.ndarray:
    """The logged gear per interval (gaps in the signal filled from the neighbours), clipped to
    1 … ``n_gears``; gear 1 throughout where no gear is logged."""
    g_raw = pd.to_numeric(d["gear"], errors="coerce").ffill().bfill() if "gear" in d else None
    if g_raw is None or g_raw.isna().all():
        return np.ones(start.size, dtype=np.int64)
    return np.clip(g_raw.fillna(1).to_numpy(float)[start].astype(np.int64), 1, n_gears)


def logged_motor(
    d: pd.DataFrame, start: np.ndarray, neutral: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """The logged motor speed, 1/min, and torque, N m, per interval (missing samples as 0); the
    torque is 0 in neutral (decoupled: the logged torque is sensor offset and noise). A drive
    that logs no torque at all keeps NaN: the estimates that read the logged torque (lift-off
    recuperation, blending, drivetrain loss, the replay's attribution) then leave it out
    instead of taking it for a motor that never pulls."""
    rpm_m = interval_values(np.nan_to_num(d["motor_speed_rpm"].to_numpy(float)), start)
    torque = d["motor_torque_nm"].to_numpy(float)
    logged = bool(np.isfinite(torque).any())
    trq_m = interval_values(np.nan_to_num(torque) if logged else torque, start)
    if neutral is not None and logged:
        trq_m = np.where(neutral, 0.0, trq_m)
    return rpm_m, trq_m


def logged_pedal(d: pd.DataFrame, start: np.ndarray) -> np.ndarray | None:
    """The logged accelerator pedal per interval, %; None where it is never logged."""
    if "accelerator_pedal_pct" in d and d["accelerator_pedal_pct"].notna().any():
        return d["accelerator_pedal_pct"].to_numpy(float)[start]
    return None
