"""Road-load pipelines: the test conditions of the samples a fit used (ambient temperature and
pressure, wind, mass), the inputs of the corrections to reference conditions
(:mod:`onroad.physics.reference_conditions`).

Both chains carry the optional primary columns :data:`OPTIONAL_COLUMNS` (NaN when a drive logs
none) from selection to the fit. After the fit:

* :func:`segment_conditions` sums them per segment (one row per coastdown run or cruise
  segment: drive, samples, mean temperature/pressure and the share of samples that have them,
  the along-vehicle headwind of an on-board anemometer, the heading of the GNSS track);
* :func:`used_samples` gives the samples each segment contributed to the fitted points (the
  contributions of the points the fit kept: inside the speed range, not outliers);
* :func:`ambient_means` weights the segments by that duration: the duration-weighted mean over
  the samples the fit used;
* :func:`wind_estimate` derives the wind speed v_w of GTR 15 §4.5.3.1.1 (the lower of the two
  directions' mean along-road wind) from the on-board anemometer or from the stationary
  anemometer values of drives.yml (``wind_speed_mps``, ``wind_from_deg``) projected on each
  run's heading, and the mean square crosswind E[c²] of the same runs (for the crosswind drag
  rise, :func:`onroad.physics.wind_correction.crosswind_drag_rise_n`).

Plain pandas; nothing here knows about Kedro.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.campaign_facts import station_winds
from onroad.physics.wind_correction import (
    along_road_headwind_mps,
    crosswind_mps,
    relative_air_crosswind_kmh,
    relative_air_headwind_kmh,
    stationary_wind_speed_mps,
)
from onroad.physics.geodesy import bearing_deg, displacement_m
from onroad.physics.units import KMH_PER_MPS

OPTIONAL_COLUMNS: dict[str, str] = {
    "ambient_temperature_c": "ambient_temperature_c",
    "ambient_pressure_kpa": "ambient_pressure_kpa",
    "relative_air_speed_kmh": "relative_air_speed_kmh",
    "relative_air_angle_deg": "relative_air_angle_deg",
    "latitude_deg": "latitude_deg",
    "longitude_deg": "longitude_deg",
}
"""Primary columns both chains carry when present (primary name -> working name); absent
columns become NaN, so a table without them still runs."""
WIND_SOURCES = ("auto", "anemometer", "drives_yml", "none")
MIN_HEADING_DISPLACEMENT_M = 20.0
"""A segment whose GNSS track moves less than this has no heading."""


def with_optional_columns(frame: pd.DataFrame, columns: Mapping[str, str]) -> pd.DataFrame:
    """``frame`` with every column of ``columns`` (working names) present, NaN where absent."""
    missing = {out: np.nan for out in columns.values() if out not in frame.columns}
    return frame.assign(**missing) if missing else frame


def _segment_heading_deg(g) -> pd.Series:
    """Bearing of each segment's displacement from its first to its last GNSS fix (deg
    clockwise from north); NaN without positions or when it moves less than 20 m."""
    lat, lon = g["latitude_deg"], g["longitude_deg"]
    east, north = displacement_m(lat.first(), lon.first(), lat.last(), lon.last())
    heading = pd.Series(bearing_deg(east, north), index=lat.first().index)
    return heading.where(np.hypot(east, north) >= MIN_HEADING_DISPLACEMENT_M)


def segment_conditions(samples: pd.DataFrame) -> pd.DataFrame:
    """Per segment (index ``segment``): ``drive``, ``n_samples``, ``temperature_c`` /
    ``pressure_kpa`` (mean over the samples that have a value, °C / kPa) with
    ``temperature_share`` / ``pressure_share`` (share of samples with a value), ``headwind_kmh``
    (mean on-board anemometer headwind v_r·cos(Y) − v, km/h) with ``headwind_share``,
    ``crosswind_sq_kmh2`` (mean square of its crosswind v_r·sin(Y), (km/h)²) and
    ``heading_deg`` (GNSS track). ``samples`` is an :class:`RlcData`'s samples (working names:
    ``speed_can_kmh``, ``speed_gnss_kmh`` and :data:`OPTIONAL_COLUMNS`)."""
    s = with_optional_columns(samples, OPTIONAL_COLUMNS)
    can = s["speed_can_kmh"].to_numpy(float)
    gnss = s["speed_gnss_kmh"].to_numpy(float) if "speed_gnss_kmh" in s else np.full(len(s), np.nan)
    ground = np.where(np.isfinite(gnss), gnss, can)
    frame = pd.DataFrame({
        "segment": s["segment"].to_numpy(), "drive": s["drive"].astype(str).to_numpy(),
        "temperature_c": s["ambient_temperature_c"].to_numpy(float),
        "pressure_kpa": s["ambient_pressure_kpa"].to_numpy(float),
        "headwind_kmh": relative_air_headwind_kmh(s["relative_air_speed_kmh"],
                                                  s["relative_air_angle_deg"], ground),
        "crosswind_sq_kmh2": relative_air_crosswind_kmh(s["relative_air_speed_kmh"],
                                                        s["relative_air_angle_deg"]) ** 2,
        "latitude_deg": s["latitude_deg"].to_numpy(float),
        "longitude_deg": s["longitude_deg"].to_numpy(float),
    })
    g = frame.groupby("segment", sort=True)
    out = g.agg(drive=("drive", "first"), n_samples=("drive", "size"),
                temperature_c=("temperature_c", "mean"), pressure_kpa=("pressure_kpa", "mean"),
                headwind_kmh=("headwind_kmh", "mean"),
                crosswind_sq_kmh2=("crosswind_sq_kmh2", "mean"))
    counts = g[["temperature_c", "pressure_kpa", "headwind_kmh"]].count()
    for col, share in (("temperature_c", "temperature_share"), ("pressure_kpa", "pressure_share"),
                       ("headwind_kmh", "headwind_share")):
        out[share] = counts[col] / out["n_samples"]
    out["heading_deg"] = _segment_heading_deg(g)
    return out


def used_samples(contributions: pd.DataFrame, used_groups) -> pd.Series:
    """Samples per segment in the contributions whose ``group`` is in ``used_groups`` (the
    points the fit kept): the duration each segment contributes to the fit, in samples."""
    c = contributions.loc[contributions["group"].isin(list(used_groups))]
    n = c["n_samples"] if "n_samples" in c else pd.Series(1.0, index=c.index)
    return n.astype(float).groupby(c["segment"]).sum()


def _weighted(conditions: pd.DataFrame, weights: pd.Series, value: str, share: str) -> tuple[float, float]:
    """(mean of ``value`` weighted by used samples × share, covered share of the used samples)."""
    w = weights.reindex(conditions.index).fillna(0.0).to_numpy(float)
    sh = conditions[share].fillna(0.0).to_numpy(float)
    x = conditions[value].to_numpy(float)
    ok = np.isfinite(x) & (sh > 0)
    cover = float(np.sum(w * sh) / np.sum(w)) if np.sum(w) > 0 else 0.0
    ww = (w * sh)[ok]
    if ww.sum() <= 0:
        return float("nan"), 0.0
    return float(np.sum(ww * x[ok]) / ww.sum()), cover


def ambient_means(conditions: pd.DataFrame, weights: pd.Series, rate_hz: float) -> dict[str, Any]:
    """Duration-weighted mean ambient temperature (°C) and pressure (kPa) over the samples the
    fit used, with the share of that duration that had a value (``*_coverage``, 0..1) and the
    used duration ``duration_s`` (s). A mean is None when no used sample has the value."""
    t, t_cov = _weighted(conditions, weights, "temperature_c", "temperature_share")
    p, p_cov = _weighted(conditions, weights, "pressure_kpa", "pressure_share")
    return {
        "ambient_temperature_c": t if np.isfinite(t) else None, "temperature_coverage": t_cov,
        "ambient_pressure_kpa": p if np.isfinite(p) else None, "pressure_coverage": p_cov,
        "duration_s": float(weights.sum() / rate_hz),
    }


def coverage_notes(means: Mapping[str, Any]) -> list[str]:
    """A note for every ambient input known on only part of the fit's duration."""
    notes = []
    for key, label in (("temperature_coverage", "ambient temperature"),
                       ("pressure_coverage", "ambient pressure")):
        cover = float(means.get(key) or 0.0)
        if 0.0 < cover < 0.999:
            notes.append(f"{label} known on {cover:.0%} of the fit's {means['duration_s']:.0f} s: "
                         "its mean over those samples is used")
    return notes


def _direction_groups(heading: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """0/1 per segment: within 90° of the heading of the most-weighted segment, or not."""
    ref = heading[int(np.argmax(weights))]
    diff = np.abs((heading - ref + 180.0) % 360.0 - 180.0)
    return (diff >= 90.0).astype(int)


def _station_wind(conditions: pd.DataFrame, drives_meta: Mapping[str, Any] | None,
                  key: str) -> pd.Series:
    """Per segment its drive's drives.yml value ``key`` (``wind_speed_mps`` m/s or
    ``wind_from_deg`` deg; :func:`onroad.campaign_facts.station_winds`), NaN where the drive
    has none."""
    winds = station_winds(drives_meta)
    return conditions["drive"].map(lambda d: winds.get(str(d), {}).get(key)).astype(float)


def _segment_wind(conditions: pd.DataFrame, drives_meta: Mapping[str, Any] | None,
                  source: str) -> tuple[np.ndarray, np.ndarray]:
    """Per segment the along-road headwind u (m/s) and the mean square crosswind E[c²] ((m/s)²):
    the on-board anemometer's (segments it covers for at least half their samples), or
    drives.yml's stationary wind of the drive projected on the segment's GNSS heading. NaN
    where the source has none."""
    if source == "anemometer":
        covered = conditions["headwind_share"] >= 0.5
        u = (conditions["headwind_kmh"] / KMH_PER_MPS).where(covered)
        c2 = (conditions["crosswind_sq_kmh2"] / KMH_PER_MPS**2).where(covered)
        return u.to_numpy(float), c2.to_numpy(float)
    speed = _station_wind(conditions, drives_meta, "wind_speed_mps")
    frm = _station_wind(conditions, drives_meta, "wind_from_deg")
    heading = conditions["heading_deg"]
    u = np.asarray(along_road_headwind_mps(speed, frm, heading), dtype=float)
    c = np.asarray(crosswind_mps(speed, frm, heading), dtype=float)
    return u, c * c


def station_headwind_mps(conditions: pd.DataFrame,
                         drives_meta: Mapping[str, Any] | None) -> pd.Series:
    """Per segment (index of ``conditions``) the along-road headwind u, m/s, of its drive's
    drives.yml station wind (``wind_speed_mps``, ``wind_from_deg``) projected on the segment's
    GNSS heading; NaN without a heading or a wind."""
    u, _ = _segment_wind(conditions, drives_meta, "drives_yml")
    return pd.Series(u, index=conditions.index, dtype=float)


def _has_drives_yml_wind(conditions: pd.DataFrame, weights: pd.Series,
                         drives_meta: Mapping[str, Any] | None) -> bool:
    """Whether the drive of any segment the fit used has a drives.yml wind speed."""
    used = weights.reindex(conditions.index).fillna(0) > 0
    return bool(_station_wind(conditions, drives_meta, "wind_speed_mps")[used].notna().any())


WITHOUT_HEADING = ("expectation", "none")
"""``reference_conditions.wind_without_heading``: what a drives.yml wind does on runs without a
GNSS heading (its expectation over road directions, or nothing)."""


def _expected_over_directions(conditions: pd.DataFrame, w: pd.Series,
                              drives_meta: Mapping[str, Any] | None, label: str) -> dict[str, Any]:
    """The station wind on runs whose direction is unknown: over a road direction uniform
    relative to the wind, ``E[u²] = E[c²] = w²/2`` (w the drive's wind speed, m/s). Returns the
    :func:`wind_estimate` fields (``wind_speed_mps`` = sqrt(E[u²]) for w1), or {} when no used
    run's drive has a wind speed."""
    speed = _station_wind(conditions, drives_meta, "wind_speed_mps")
    ok = (w > 0) & speed.notna()
    if not ok.any():
        return {}
    # over every used run (a run whose drive has no wind counts zero, as _crosswind_over_used)
    half_sq = float(np.sum(w[ok] * 0.5 * speed[ok] ** 2) / w[w > 0].sum())
    share = float(w[ok].sum() / w[w > 0].sum())
    return {"wind_speed_mps": float(np.sqrt(half_sq)), "crosswind_sq_mps2": half_sq,
            "wind_source": f"{label}, road direction unknown",
            "notes": [f"wind ({label}): the used runs have no GNSS heading, so the road's direction "
                      "relative to the wind is unknown; ASSUMED its expectation over directions, "
                      f"E[u²] = E[c²] = w²/2 = {half_sq:.2f} (m/s)², for w1 and the crosswind "
                      "(a road heading the wind is off by up to w²/2 either way)"]
            + ([f"wind ({label}): the wind is known on {100 * share:.0f} % of the used runs' "
                "duration; it is removed for that share only (the other runs keep theirs in f0)"]
               if share < 1.0 - 1e-9 else [])}


def _crosswind_over_used(conditions: pd.DataFrame, w: pd.Series,
                         drives_meta: Mapping[str, Any] | None, chosen: str, c2: np.ndarray,
                         without_heading: str) -> tuple[float, float]:
    """E[c²] ((m/s)²) over *all* the runs the fit used, duration-weighted, and the share of
    their duration whose wind is known. The fit's f0 holds the mean drag rise of every used
    run, so a run without a wind value counts with none removed (not with the others' wind):
    runs the anemometer covers count its c², drives.yml runs with a GNSS heading their projected
    c² and those without one its expectation w²/2 (``without_heading: expectation``), runs
    without any wind source zero."""
    weights = w.to_numpy(float)
    used = weights > 0
    known = np.asarray(c2, dtype=float)
    if chosen == "drives_yml" and without_heading == "expectation":
        speed = _station_wind(conditions, drives_meta, "wind_speed_mps").to_numpy(float)
        fill = used & ~np.isfinite(known) & np.isfinite(speed)
        known = np.where(fill, 0.5 * speed**2, known)
    have = used & np.isfinite(known)
    total = float(weights[used].sum())
    if total <= 0:
        return float("nan"), 0.0
    return (float(np.sum(weights[have] * known[have]) / total),
            float(weights[have].sum() / total))


def _with_crosswind(out: dict[str, Any], conditions: pd.DataFrame, w: pd.Series,
                    drives_meta: Mapping[str, Any] | None, chosen: str, c2: np.ndarray,
                    without_heading: str, label: str) -> dict[str, Any]:
    """``out`` with ``crosswind_sq_mps2`` over every used run (:func:`_crosswind_over_used`)
    and a note when the wind is known on part of them only."""
    out["crosswind_sq_mps2"], share = _crosswind_over_used(conditions, w, drives_meta, chosen,
                                                           c2, without_heading)
    if share < 1.0 - 1e-9:
        out["notes"].append(
            f"wind ({label}): the wind is known on {100 * share:.0f} % of the used runs' duration; "
            "the crosswind drag rise is removed for that share only (the other runs keep theirs "
            "in f0)")
    return out


def wind_estimate(conditions: pd.DataFrame, weights: pd.Series,
                  drives_meta: Mapping[str, Any] | None, source: str = "auto",
                  without_heading: str = "expectation") -> dict[str, Any]:
    """The wind speed v_w (m/s) for the GTR 15 §4.5.3.1.1 correction, or None with the reason.

    ``source``: ``anemometer`` (on-board ``relative_air_speed/angle``), ``drives_yml``
    (stationary ``wind_speed_mps`` + ``wind_from_deg`` projected on each run's GNSS heading),
    ``auto`` (the anemometer when the used segments have it, else drives.yml), ``none``. The used
    segments are split into two directions by heading; v_w is the lower of the two
    directions' duration-weighted mean along-road wind speeds (magnitudes). ``crosswind_sq_mps2``
    is the duration-weighted mean square crosswind E[c²] over every used run, (m/s)², a run
    without a wind value counting zero (:func:`_crosswind_over_used`; None without a wind
    source). Runs without a GNSS heading under a drives.yml wind: with
    ``without_heading: expectation`` the wind's expectation over road directions
    (:func:`_expected_over_directions`, ASSUMED and noted), with ``none`` no wind correction.
    Returns ``{"wind_speed_mps", "wind_source", "headwind_by_direction_mps",
    "crosswind_sq_mps2", "notes"}``.
    """
    if source not in WIND_SOURCES or without_heading not in WITHOUT_HEADING:
        from onroad.rlc.data import RoadLoadParameterError

        raise RoadLoadParameterError(
            f"reference_conditions.wind_source must be one of {WIND_SOURCES} (got {source!r}) and "
            f"wind_without_heading one of {WITHOUT_HEADING} (got {without_heading!r})")
    out: dict[str, Any] = {"wind_speed_mps": None, "wind_source": None,
                           "headwind_by_direction_mps": None, "crosswind_sq_mps2": None,
                           "notes": []}
    if source == "none":
        return out
    w = weights.reindex(conditions.index).fillna(0.0)
    anemo = float((w * conditions["headwind_share"].fillna(0)).sum() / max(w.sum(), 1e-12))
    chosen = source
    if source == "auto":
        chosen = ("anemometer" if anemo >= 0.5 else
                  "drives_yml" if _has_drives_yml_wind(conditions, w, drives_meta) else "")
        if not chosen:
            return out
    label = {"anemometer": "on-board anemometer",
             "drives_yml": "drives.yml (stationary anemometer)"}[chosen]
    u, c2 = _segment_wind(conditions, drives_meta, chosen)
    heading = conditions["heading_deg"].to_numpy(float)
    used = w.to_numpy(float) > 0
    ok = used & np.isfinite(u) & np.isfinite(heading)
    if not ok.any():
        expected = (_expected_over_directions(conditions, w, drives_meta, label)
                    if chosen == "drives_yml" and without_heading == "expectation"
                    and not np.isfinite(heading[used]).any() else {})
        if expected:
            return {**out, **expected}
        if chosen == "anemometer" and np.isfinite(c2[used]).any():
            out["wind_source"] = label
            out["notes"].append(f"wind ({label}): no used run has a GNSS heading to tell the two "
                                "directions apart, so w1 does not apply; the crosswind is the "
                                "anemometer's")
            return _with_crosswind(out, conditions, w, drives_meta, chosen, c2, without_heading,
                                   label)
        why = ("no used run has the anemometer signals" if chosen == "anemometer"
               else "drives.yml needs wind_speed_mps and wind_from_deg, and the runs a GNSS "
                    "heading, to resolve the along-road wind and the crosswind")
        out["notes"].append(f"wind ({label}): {why}")
        return out
    ww = w.to_numpy(float)[ok]
    out = _with_crosswind(out, conditions, w, drives_meta, chosen, c2, without_heading, label)
    groups = _direction_groups(heading[ok], ww)
    means = [float(np.sum(ww[groups == k] * u[ok][groups == k]) / np.sum(ww[groups == k]))
             for k in (0, 1) if np.any(groups == k)]
    out["headwind_by_direction_mps"] = means
    out["wind_source"] = label
    if len(means) < 2:
        out["notes"].append(f"wind ({label}): every used run goes in one direction, so the wind "
                            "does not cancel between opposite runs and w1 does not apply")
        return out
    out["wind_speed_mps"] = stationary_wind_speed_mps(means[0], means[1])
    return out


__all__ = [
    "OPTIONAL_COLUMNS",
    "WIND_SOURCES",
    "WITHOUT_HEADING",
    "with_optional_columns",
    "segment_conditions",
    "used_samples",
    "ambient_means",
    "coverage_notes",
    "wind_estimate",
    "station_headwind_mps",
]
