"""Charging stops in a drive's log: standstills during which a charger fed the battery.

A logger on the OBD port often keeps recording while the car charges (a wallbox at home, a
fast charger on a trip). At standstill the battery can take energy only from a charger
(regeneration needs turning wheels), so a standstill whose battery power ``U * I`` stays below
``-min_power_w`` for at least ``min_duration_s`` is a charging stop. Its energy is neither
driving nor auxiliary consumption: a replay that integrates the battery power over the whole
log credits the drive with the charged energy (a 5 min stop at 11 kW is 0.9 kWh, the energy of
~6 km of driving). The replay therefore leaves the whole standstill out of both the measured
and the simulated energy and reports it per drive (:data:`CHARGING_COLUMNS`).

Plain numerics on the primary table (``drive``, ``time_s`` s, ``vehicle_speed_kmh`` km/h,
``battery_power_w`` W positive when discharging); no Kedro.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.simulation.powertrain import J_PER_KWH

CHARGING_COLUMNS = ("charging_s", "charging_kwh", "charging_max_kw")
"""Per drive: time of the standstills left out (those with a charger), s; energy the battery
took there, kWh (> 0); the largest charging power, kW (> 0)."""


@dataclass(frozen=True)
class ChargingRule:
    """When a standstill is a charging stop (conf ``replay.charging``)."""

    enabled: bool = True
    max_speed_kmh: float = 0.5
    """Standstill: CAN speed at or below this, km/h."""
    min_power_w: float = 500.0
    """Charging: battery power below minus this, W. The auxiliaries draw and never feed; a
    solar roof gives ~0.2 kW, the slowest mains charger ~1.4 kW (~1 kW net of the auxiliaries)."""
    min_duration_s: float = 10.0
    """A standstill with less charging time than this is not a charging stop, s."""

    @classmethod
    def from_params(cls, params: Mapping[str, Any] | None) -> ChargingRule:
        p = dict(params or {})
        unknown = set(p) - {"enabled", "max_speed_kmh", "min_power_w", "min_duration_s"}
        if unknown:
            raise ValueError(f"replay.charging: unknown keys {sorted(unknown)}; use enabled, "
                             "max_speed_kmh, min_power_w, min_duration_s")
        rule = cls(enabled=bool(p.get("enabled", True)),
                   max_speed_kmh=float(p.get("max_speed_kmh", cls.max_speed_kmh)),
                   min_power_w=float(p.get("min_power_w", cls.min_power_w)),
                   min_duration_s=float(p.get("min_duration_s", cls.min_duration_s)))
        if rule.max_speed_kmh < 0 or rule.min_power_w <= 0 or rule.min_duration_s < 0:
            raise ValueError("replay.charging: max_speed_kmh must be >= 0 km/h, min_power_w > 0 W "
                             f"and min_duration_s >= 0 s (got {rule.max_speed_kmh}, "
                             f"{rule.min_power_w}, {rule.min_duration_s})")
        return rule


def _sample_dt_s(drive: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Duration each sample stands for, s: the time to the next sample of its drive (the last
    sample of a drive: its drive's median step). ``drive``, ``t`` sorted by drive and time."""
    dt = np.diff(t, append=np.nan)
    last = np.append(drive[1:] != drive[:-1], True)
    dt[last] = np.nan
    med = pd.Series(dt).groupby(drive).transform("median").to_numpy(float)
    dt = np.where(np.isfinite(dt) & (dt > 0), dt, med)
    return np.nan_to_num(dt, nan=0.0)


def find_charging_stops(primary: pd.DataFrame, params: Mapping[str, Any] | None = None
                        ) -> tuple[np.ndarray, pd.DataFrame]:
    """The charging stops of ``primary`` (module docstring; ``params``: conf
    ``replay.charging``, :class:`ChargingRule`), in one pass over the table sorted by drive and
    time. A sample without speed ends a standstill.

    Returns:
        (per row of ``primary``: True on every sample of a standstill that is a charging stop;
        per drive with such a stop, index ``drive``: :data:`CHARGING_COLUMNS`).
    """
    rule = ChargingRule.from_params(params)
    n = len(primary)
    none = pd.DataFrame(columns=list(CHARGING_COLUMNS), index=pd.Index([], name="drive"))
    if not rule.enabled or n == 0 or "battery_power_w" not in primary:
        return np.zeros(n, dtype=bool), none
    drive_all = primary["drive"].astype(str).to_numpy()
    order = np.lexsort((primary["time_s"].to_numpy(float), drive_all))
    drive = drive_all[order]
    dt = _sample_dt_s(drive, primary["time_s"].to_numpy(float)[order])
    v = primary["vehicle_speed_kmh"].to_numpy(float)[order]
    p = primary["battery_power_w"].to_numpy(float)[order]
    still = np.isfinite(v) & (v <= rule.max_speed_kmh)
    new_run = np.concatenate(([True], (drive[1:] != drive[:-1]) | (still[1:] != still[:-1])))
    run = np.cumsum(new_run)
    charging_s = np.bincount(run, weights=dt * (still & (p < -rule.min_power_w)))
    stop = still & (charging_s[run] >= max(rule.min_duration_s, 1e-9))
    mask = np.zeros(n, dtype=bool)
    mask[order] = stop
    if not stop.any():
        return mask, none
    p_w = np.nan_to_num(p[stop])
    g = pd.DataFrame({"drive": drive[stop], "dt": dt[stop], "p": p_w,
                      "e": -p_w * dt[stop] / J_PER_KWH}).groupby("drive")
    summary = pd.DataFrame({"charging_s": g["dt"].sum(), "charging_kwh": g["e"].sum(),
                            "charging_max_kw": -g["p"].min() / 1000.0})
    return mask, summary[list(CHARGING_COLUMNS)]

