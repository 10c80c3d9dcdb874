"""Statistical precision of a coastdown case by the coastdown-time method of GTR 15 Annex 4
§4.3.1 (results contract ``08_reporting/road_load/coastdown_<case>_precision.csv``).

The runs are the case's coastdown segments after the chain's filters (``coast_filtered``). Each
run's direction comes from its GNSS track: the circular mean of the bearings between
consecutive fixes (``heading``), and its start and end positions (``alternation``: consecutive
runs over the same stretch in opposite directions); runs are paired within a drive
(:func:`onroad.physics.coastdown_precision.pair_opposite_runs`: the next later run of the
drive in the opposite direction that spans at least one reference speed in common with it;
optionally over the same stretch of road). At each reference speed the
coastdown time of a run is the flat-road equivalent of :mod:`.transform` (the plain Δt_j with a
raw speed signal), the pair's time is their harmonic mean, and p_j = h·σ_j/(√n·Δt_pj) must not
exceed 3 % with at least three pairs; ``pairs_needed`` says how many more pairs would reach it at
the same scatter. Without GNSS positions no run can be paired: every speed has ``n_pairs`` 0.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.geodesy import bearing_deg, displacement_m
from onroad.physics.coastdown_precision import (
    DELTA_V_KMH,
    MAX_PRECISION_PCT,
    MIN_PAIRS,
    PRECISION_COLUMNS,
    coastdown_precision,
    pair_coastdown_times,
    pair_opposite_runs,
)
from onroad.pipelines.rlc_coastdown.transform import coastdown_time_table, reference_speeds_kmh
from onroad.rlc import RlcData, with_optional_columns, OPTIONAL_COLUMNS


def _track_heading_deg(lat: np.ndarray, lon: np.ndarray) -> float:
    """Circular mean of the bearings between consecutive GNSS fixes, weighted by the step length
    (deg clockwise from north); NaN with fewer than two distinct fixes."""
    ok = np.isfinite(lat) & np.isfinite(lon)
    lat, lon = lat[ok], lon[ok]
    if lat.size < 2:
        return float("nan")
    east, north = displacement_m(lat[:-1], lon[:-1], lat[1:], lon[1:])
    if not np.any(np.hypot(east, north) > 0):
        return float("nan")
    return float(bearing_deg(east.sum(), north.sum()))


def run_table(samples: pd.DataFrame) -> pd.DataFrame:
    """One row per run (segment): ``drive, segment, start_time_s, heading_deg, start_lat_deg,
    start_lon_deg, end_lat_deg, end_lon_deg`` (NaN without GNSS)."""
    s = with_optional_columns(samples, OPTIONAL_COLUMNS)
    rows = []
    for seg, g in s.groupby("segment", sort=True):
        lat, lon = g["latitude_deg"].to_numpy(float), g["longitude_deg"].to_numpy(float)
        ok = np.flatnonzero(np.isfinite(lat) & np.isfinite(lon))
        first, last = (ok[0], ok[-1]) if ok.size else (None, None)
        rows.append({
            "drive": str(g["drive"].iloc[0]), "segment": seg,
            "start_time_s": float(g["time_s"].iloc[0]),
            "heading_deg": _track_heading_deg(lat, lon),
            "start_lat_deg": lat[first] if first is not None else np.nan,
            "start_lon_deg": lon[first] if first is not None else np.nan,
            "end_lat_deg": lat[last] if last is not None else np.nan,
            "end_lon_deg": lon[last] if last is not None else np.nan,
        })
    return pd.DataFrame(rows, columns=["drive", "segment", "start_time_s", "heading_deg",
                                       "start_lat_deg", "start_lon_deg", "end_lat_deg",
                                       "end_lon_deg"])


def _complete(table: pd.DataFrame, speeds: list[float]) -> pd.DataFrame:
    """Every reference speed as a row; a speed no pair reaches has ``n_pairs`` 0."""
    out = table.set_index("reference_speed_kmh").reindex(pd.Index(speeds, name="reference_speed_kmh"))
    out["n_pairs"] = out["n_pairs"].fillna(0).astype(int)
    out["passes"] = out["passes"].fillna(False).astype(bool)
    out["pairs_needed"] = out["pairs_needed"].astype("Int64")
    return out.reset_index()[PRECISION_COLUMNS]


def coastdown_precision_table(data: RlcData, params: Mapping[str, Any]) -> pd.DataFrame:
    """The precision table of one coastdown case (module docstring; ``params``: the
    ``coastdown_precision`` block: ``reference_speeds_kmh``, ``delta_v_kmh``,
    ``max_precision_pct``, ``min_pairs``, ``min_heading_difference_deg``,
    ``max_midpoint_distance_m``, ``max_gap_s``). Columns :data:`PRECISION_COLUMNS`."""
    speeds = reference_speeds_kmh(params)
    dv = float(params.get("delta_v_kmh", DELTA_V_KMH))
    times = coastdown_time_table(data.samples, speeds, dv, data.sample_rate_hz)
    spanned = times.groupby("segment")["speed_kmh"].agg(v_min_kmh="min", v_max_kmh="max")
    runs = run_table(data.samples).join(spanned, on="segment", how="inner")
    far = params.get("max_midpoint_distance_m")
    pairs = pair_opposite_runs(
        runs, float(params.get("min_heading_difference_deg", 135.0)),
        None if far is None else float(far), params.get("max_gap_s"), min_speed_overlap_kmh=0.0)
    drive_of = run_table(data.samples).set_index("segment")["drive"]
    run_times = pd.DataFrame({"drive": times["segment"].map(drive_of).to_numpy(),
                              "segment": times["segment"].to_numpy(),
                              "reference_speed_kmh": times["speed_kmh"].to_numpy(float),
                              "coastdown_time_s": times["coastdown_time_s"].to_numpy(float)})
    if pairs.empty or run_times.empty:
        table = pd.DataFrame(columns=PRECISION_COLUMNS)
    else:
        table = coastdown_precision(pair_coastdown_times(run_times, pairs),
                                    float(params.get("max_precision_pct", MAX_PRECISION_PCT)),
                                    int(params.get("min_pairs", MIN_PAIRS)))
        table = table[table["reference_speed_kmh"].isin(speeds)]
    return _complete(table, speeds)


def merge_level_precision(velocity_bins: Any, params: Mapping[str, Any],
                          **level_runs: Any) -> pd.DataFrame:
    """The precision table of a compound case: at each reference speed the precision of the
    level the drive mode uses at that speed (``velocity_bins.extra["levels_by_speed"]``),
    computed from that level's runs (its ``coast_filtered``). Empty when the compound case is
    not estimated; speeds of a level without runs are left out."""
    from onroad.cases import FIXED_LEVEL
    from onroad.estimation import is_missing

    if is_missing(velocity_bins) or not isinstance(velocity_bins, RlcData):
        return pd.DataFrame(columns=PRECISION_COLUMNS)
    parts = []
    for band in velocity_bins.extra.get("levels_by_speed") or []:
        runs = level_runs.get(band["level"] or FIXED_LEVEL)
        if runs is None or is_missing(runs):
            continue
        table = coastdown_precision_table(runs, params)
        hi = np.inf if band["to_kmh"] is None else band["to_kmh"]
        v = table["reference_speed_kmh"].astype(float)
        parts.append(table.loc[(v >= band["from_kmh"]) & (v < hi)])
    if not parts:
        return pd.DataFrame(columns=PRECISION_COLUMNS)
    out = pd.concat(parts, ignore_index=True).sort_values("reference_speed_kmh")
    out["pairs_needed"] = out["pairs_needed"].astype("Int64")
    return out.reset_index(drop=True)[PRECISION_COLUMNS]
