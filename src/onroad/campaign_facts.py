"""What a campaign has: suspension levels, drive modes, gears and directions, read from the
primary table. These facts decide which cases can be estimated and which estimates the
consumers (cycle simulation, replay) pick; they are the ``campaign_cases`` dataset.

Plain module: no Kedro import.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.cases import FIXED_LEVEL, FIXED_MODE
from onroad.schema import SAMPLE_RATE_HZ

KEY_SIGNALS = ("vehicle_speed_kmh", "motor_speed_rpm", "motor_torque_nm", "gear", "neutral",
               "brake", "steering_wheel_angle_deg", "battery_current_a", "battery_voltage_v",
               "soc_pct", "aux_power_w", "suspension_level", "drive_mode", "speed_gnss_kmh",
               "pitch_deg", "altitude_m")


FLAT_KEYS = ("road_grade", "grade")
"""drives.yml keys that may declare a drive flat (value ``flat``)."""


def flat_drives(drives_meta: Mapping[str, Any] | None) -> set[str]:
    """Drives that drives.yml declares flat (``road_grade: flat``: a test track, an airfield):
    a grade source of their own (zero grade), for drives without IMU pitch or GNSS altitude."""
    out = set()
    for drive, meta in (drives_meta or {}).items():
        if isinstance(meta, Mapping) and any(str(meta.get(k, "")).lower() == "flat"
                                             for k in FLAT_KEYS):
            out.add(str(drive))
    return out


def station_winds(drives_meta: Mapping[str, Any] | None) -> dict[str, dict[str, float | None]]:
    """Per drive the stationary anemometer's wind that drives.yml states: ``wind_speed_mps``
    (m/s) and ``wind_from_deg`` (deg, where the wind comes from; None when not stated). Drives
    without a finite ``wind_speed_mps`` are left out."""
    out: dict[str, dict[str, float | None]] = {}
    for drive, meta in (drives_meta or {}).items():
        if not isinstance(meta, Mapping):
            continue
        try:
            speed = float(meta.get("wind_speed_mps"))
        except (TypeError, ValueError):
            continue
        if not np.isfinite(speed):
            continue
        try:
            frm = float(meta["wind_from_deg"]) if meta.get("wind_from_deg") is not None else None
        except (TypeError, ValueError):
            frm = None
        out[str(drive)] = {"wind_speed_mps": speed, "wind_from_deg": frm}
    return out


def value_mask(primary: pd.DataFrame, column: str, value: str | None) -> np.ndarray:
    """Samples whose ``column`` (``suspension_level`` / ``drive_mode``) is ``value``; with
    ``value`` None the samples of the drives that never have one (not logged, not in
    drives.yml): the ``fixed_level`` / ``fixed_mode`` cases. A sample without a value in a
    drive that has one elsewhere (before the first 1 Hz message) belongs to neither."""
    if column not in primary.columns:
        return np.full(len(primary), value is None)
    values = primary[column]
    if value is not None:
        return (values.astype("string") == value).fillna(False).to_numpy(bool).copy()
    has = values.notna().groupby(primary["drive"].to_numpy()).transform("any")
    return ~has.to_numpy(bool).copy()


def keyed_values(primary: pd.DataFrame, column: str, unknown: str) -> np.ndarray:
    """``column`` as strings, ``unknown`` on the drives that never have a value, None on the
    samples without a value in drives that have one elsewhere."""
    values = primary[column].astype("object").where(primary[column].notna(), None).to_numpy()
    out = values.copy()
    out[value_mask(primary, column, None)] = unknown
    return out


def moving_mask(primary: pd.DataFrame, moving_speed_kmh: float) -> np.ndarray:
    """Samples above ``moving_speed_kmh`` (km/h, CAN speed) outside signal gaps."""
    moving = (primary["vehicle_speed_kmh"] > moving_speed_kmh).fillna(False).to_numpy(bool).copy()
    if "gap" in primary.columns:
        moving &= ~primary["gap"].astype("boolean").fillna(False).to_numpy(bool)
    return moving


def held_gear(gear: pd.Series, moving: np.ndarray, neutral: pd.Series | None,
              hold_share: float) -> int | None:
    """The gear a drive mode holds: the gear of at least ``hold_share`` (0..1) of the moving,
    in-gear samples (e.g. range mode in gear 2), else None."""
    g = pd.to_numeric(gear, errors="coerce")
    ok = moving & g.notna().to_numpy(bool)
    if neutral is not None:
        ok &= ~neutral.astype("boolean").fillna(False).to_numpy(bool)
    shares = g[ok].value_counts(normalize=True)
    if len(shares) and float(shares.iloc[0]) >= hold_share:
        return int(shares.index[0])
    return None


def levels_by_speed(speed_kmh: np.ndarray, levels: pd.Series, bin_kmh: float,
                    min_samples: int, min_band_kmh: float,
                    switch_speed_kmh: float | None = None) -> list[dict[str, Any]]:
    """The suspension level a drive mode uses at each speed, as bands
    ``[{"from_kmh", "to_kmh", "level"}]`` (km/h; the first band starts at 0, the last is open:
    ``to_kmh`` None; ``level`` None where the level is not known).

    The ``bin_kmh`` speed bins are taken in order of speed and pooled with the next ones until
    they hold ``min_samples`` samples (a sparse speed range, e.g. one short drive above 80 km/h,
    is decided by all its samples, not by the few bins that reach ``min_samples`` alone; the
    remainder at the top joins the last pool); in each pool the most frequent logged level
    wins; bands narrower than ``min_band_kmh`` (the flicker of a hysteresis) join the band
    before them. With two bands, a known ``switch_speed_kmh`` (vehicle.yml
    ``levelling_switch_speed_kmh``) replaces the estimated boundary."""
    v = np.asarray(speed_kmh, float)
    lv = pd.Series(levels).astype("object").where(pd.Series(levels).notna(), None).to_numpy()
    ok = np.isfinite(v)
    if not ok.any():
        return []
    bins = np.floor(v[ok] / bin_kmh).astype(int)
    frame = pd.DataFrame({"bin": bins, "level": pd.Series(lv[ok]).fillna("\x00")})
    counts = frame.groupby(["bin", "level"]).size().unstack(fill_value=0).sort_index()
    if counts.to_numpy().sum() < min_samples:
        return []
    full = _pooled_dominant(counts, min_samples)
    bands: list[dict[str, Any]] = []
    for b, level in full.items():
        level = None if level == "\x00" else str(level)
        if bands and bands[-1]["level"] == level:
            bands[-1]["to_kmh"] = (b + 1) * bin_kmh
        else:
            bands.append({"from_kmh": b * bin_kmh, "to_kmh": (b + 1) * bin_kmh, "level": level})
    merged: list[dict[str, Any]] = []
    for band in bands:
        narrow = band["to_kmh"] - band["from_kmh"] < min_band_kmh
        if merged and (narrow or merged[-1]["level"] == band["level"]):
            merged[-1]["to_kmh"] = band["to_kmh"]
        else:
            merged.append(dict(band))
    merged[0]["from_kmh"] = 0.0
    merged[-1]["to_kmh"] = None
    if switch_speed_kmh is not None and len(merged) == 2:
        merged[0]["to_kmh"] = merged[1]["from_kmh"] = float(switch_speed_kmh)
    return [{"from_kmh": float(b["from_kmh"]),
             "to_kmh": None if b["to_kmh"] is None else float(b["to_kmh"]),
             "level": b["level"]} for b in merged]


def levelling_samples(part: pd.DataFrame, which: str, min_samples: int) -> pd.DataFrame:
    """The samples ``levels_by_speed`` reads: ``decelerating`` (the CAN speed falls to the next
    sample of the drive) or ``all``. Auto-levelling has a hysteresis (lowered above one speed,
    raised below a lower one): while decelerating the vehicle holds the level a coastdown
    measured, so the compounds built from coastdown bins use that boundary; with fewer than
    ``min_samples`` decelerating samples every sample is used."""
    if which not in ("decelerating", "all"):
        raise ValueError("campaign_cases.levels_by_speed.samples must be decelerating or all, "
                         f"got {which!r} (conf/base/parameters_campaign_cases.yml)")
    if which == "all" or part.empty:
        return part
    ordered = part.sort_values(["drive", "time_s"], kind="stable")
    falling = ordered.groupby("drive", sort=False)["vehicle_speed_kmh"].diff(-1).to_numpy() > 0
    return ordered[falling] if falling.sum() >= min_samples else part


def _pooled_dominant(counts: pd.DataFrame, min_samples: int) -> pd.Series:
    """Per speed bin from the lowest to the highest with data (``counts``: samples per bin and
    level, bins sorted): the most frequent level of its pool, the bins pooled in order until
    they hold ``min_samples`` samples (the remainder joins the last pool)."""
    pools: list[list[int]] = [[]]
    total = 0
    for b, n in counts.sum(axis=1).items():
        pools[-1].append(int(b))
        total += int(n)
        if total >= min_samples:
            pools.append([])
            total = 0
    if not pools[-1]:
        pools.pop()
    elif len(pools) > 1:
        pools[-2].extend(pools.pop())
    out: dict[int, Any] = {}
    for pool in pools:
        level = counts.loc[pool].sum(axis=0).idxmax()
        out.update({b: level for b in range(pool[0], pool[-1] + 1)})
    return pd.Series(out).sort_index()


def auto_levelling_drives(samples: pd.DataFrame) -> list[str]:
    """The drives whose logged suspension level changes while moving (the vehicle levels by
    itself, e.g. lower at motorway speed); a drive that keeps one level was set by hand."""
    levels = samples["suspension_level"]
    n = levels.dropna().groupby(samples["drive"].astype(str).to_numpy()[levels.notna().to_numpy()]).nunique()
    return sorted(str(d) for d, k in n.items() if k >= 2)


def _durations(primary: pd.DataFrame, column: str, moving: np.ndarray, unknown: str,
               rate_hz: float, min_duration_s: float) -> dict[str, dict[str, Any]]:
    """Moving time and drives per value of ``column`` (``unknown`` for NaN); values driven for
    less than ``min_duration_s`` (s; e.g. the first samples of a drive before a 1 Hz message
    arrives) are left out."""
    values = keyed_values(primary, column, unknown)
    keep = moving & pd.notna(values)
    frame = pd.DataFrame({"key": values[keep],
                          "drive": primary["drive"].astype(str).to_numpy()[keep]})
    out = {}
    for key, g in frame.groupby("key", sort=True):
        if len(g) / rate_hz < min_duration_s:
            continue
        out[str(key)] = {"duration_s": float(len(g) / rate_hz),
                         "drives": sorted(g["drive"].unique().tolist())}
    return out


def campaign_facts(primary: pd.DataFrame, vehicle: Mapping[str, Any],
                   params: Mapping[str, Any]) -> dict[str, Any]:
    """The ``campaign_cases`` facts of a primary table (see the module docstring).

    ``regen_power_p995_w`` is the 99.5th percentile of the regenerative mechanical power at the
    motor while moving (W): the campaign's estimate of the recuperation limit when vehicle.yml
    gives none.

    ``params``: ``moving_speed_kmh`` (km/h), ``min_duration_s`` (s of driving for a level or
    mode to count), ``hold_share`` (0..1), ``levels_by_speed``
    {``bin_kmh``, ``min_samples``, ``min_band_kmh``}.
    """
    rate = SAMPLE_RATE_HZ
    moving = moving_mask(primary, float(params["moving_speed_kmh"]))
    lb = dict(params.get("levels_by_speed") or {})
    switch = vehicle.get("levelling_switch_speed_kmh")
    min_s = float(params.get("min_duration_s", 0.0))
    levels = _durations(primary, "suspension_level", moving, FIXED_LEVEL, rate, min_s)
    modes = _durations(primary, "drive_mode", moving, FIXED_MODE, rate, min_s)
    mode_values = keyed_values(primary, "drive_mode", FIXED_MODE)
    for mode, facts in modes.items():
        sel = moving & (mode_values == mode)
        part = primary.loc[sel]
        known = part["suspension_level"].dropna()
        facts["dominant_level"] = str(known.mode().iloc[0]) if len(known) else None
        facts["levels"] = sorted(str(x) for x in known.unique())
        auto = auto_levelling_drives(part)
        facts["auto_levelling"] = bool(auto)
        if auto:
            part = part[part["drive"].astype(str).isin(auto)]
            band_part = levelling_samples(part, str(lb.get("samples", "decelerating")),
                                          int(lb.get("min_samples", 20)))
            facts["levels_by_speed"] = levels_by_speed(
                band_part["vehicle_speed_kmh"].to_numpy(float), band_part["suspension_level"],
                float(lb.get("bin_kmh", 1.0)), int(lb.get("min_samples", 20)),
                float(lb.get("min_band_kmh", 5.0)),
                None if switch is None else float(switch))
        else:
            facts["levels_by_speed"] = [{"from_kmh": 0.0, "to_kmh": None,
                                         "level": facts["dominant_level"]}]
        facts["holds_gear"] = held_gear(part["gear"], np.ones(len(part), bool), part["neutral"],
                                        float(params["hold_share"]))
    gears: dict[str, dict[str, float]] = {}
    g = pd.to_numeric(primary["gear"], errors="coerce").astype(float)
    n_gears = int(vehicle.get("n_gears") or len(vehicle.get("gear_ratios") or [1]))
    if n_gears == 1:
        g = g.fillna(1)
    torque = primary["motor_torque_nm"].to_numpy(float)
    for gear in range(1, n_gears + 1):
        in_gear = moving & (g == gear).to_numpy(bool)
        gears[str(gear)] = {"motoring_s": float((in_gear & (torque > 0)).sum() / rate),
                            "regen_s": float((in_gear & (torque < 0)).sum() / rate)}
    regen = -primary["mechanical_power_w"].to_numpy(float) if "mechanical_power_w" in primary \
        else np.full(len(primary), np.nan)
    regen = regen[moving & np.isfinite(regen) & (regen > 0)]
    drives = sorted(primary["drive"].astype(str).unique().tolist())
    logged = {c: float(primary.groupby("drive")[c].apply(lambda x: x.notna().any()).mean())
              for c in KEY_SIGNALS if c in primary.columns}
    return {"n_drives": len(drives), "drives": drives, "n_gears": n_gears,
            "suspension_levels": levels, "drive_modes": modes, "gears": gears,
            "regen_power_p995_w": float(np.quantile(regen, 0.995)) if regen.size >= 100 else None,
            "signals_logged_share": logged}
