"""The replayed drive's own wind: the drag change it makes on every interval of the drive.

The road load a drive is replayed with is taken at reference conditions back to the drive's
ambient (:mod:`onroad.simulation.conditions`). It is a road load *without wind*: where the
estimate had a wind source, GTR 15's w1 and the crosswind's drag rise were removed from its f0
(docs/road_load_reference_conditions.md). A replayed drive had its own wind, and on the road it
costs energy. With u the along-road headwind and c the crosswind (m/s), the drag along the car
at ground speed v (m/s) changes by (:func:`onroad.physics.wind_correction.wind_drag_change_n`)::

    ΔF = 3.6²·f2·(2·v·u + u² + (k + ½)·c²)        (f2 in N/(km/h)², k the yaw drag, 1/rad²)

Over a round trip the linear term cancels; u² and the crosswind term do not: on a day of
w = 4 m/s, a road of every direction gets E[u²] = E[c²] = w²/2 and a saloon with k = 3
(f2 ≈ 0.025) about 3.6²·0.025·4·8 ≈ 10 N, 3 % of its road load at 60 km/h.

Where u and c come from, per drive (``replay.wind.source``):

* ``anemometer``: the on-board anemometer's relative air (``relative_air_speed_kmh``,
  ``relative_air_angle_deg``) on the intervals that log it;
* ``drives_yml``: the drive's stationary wind (drives.yml ``wind_speed_mps``, ``wind_from_deg``)
  projected on the heading of the GNSS track (its displacement over ``heading_window_m`` of
  road); where the heading is unknown (no fix, standstill, no ``wind_from_deg``) its expectation
  over road directions, E[u] = 0 and E[u²] = E[c²] = w²/2 (ASSUMED, as the road-load chains do
  for runs without a heading);
* ``auto``: the anemometer where it covers at least half of the drive's intervals, else
  drives.yml, else none; ``none``: no wind (the replay before this step).

The project's conf sets ``none`` (docs/cycle_simulation.md): on the stored campaigns the added
wind moved the replay by −0.1…+0.1 % except on one, where it pushed the drivetrain-loss fit's
drag separation past its jackknife check and every drive came out 2-7 % high. Of the sources,
``drives_yml`` is the one to use: an on-board anemometer's speed gain g reads a headwind
(g − 1)·v, which adds 2·(g − 1)·f2·v² to every interval (−2 % of the aerodynamic work for
g = 0.99) unless the anemometer is calibrated.

Plain numerics; nothing here knows about Kedro.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.geodesy import bearing_deg, displacement_m
from onroad.physics.units import KMH_PER_MPS
from onroad.physics.wind_correction import (
    along_road_headwind_mps,
    crosswind_mps,
    relative_air_crosswind_kmh,
    relative_air_headwind_kmh,
)

WIND_SOURCES = ("auto", "anemometer", "drives_yml", "none")
"""``replay.wind.source``."""


@dataclass(frozen=True)
class IntervalWind:
    """The wind on a drive's intervals: ``headwind_mps`` u (along the vehicle, + against it),
    ``crosswind_sq_mps2`` c² ((m/s)²; its expectation where the direction is unknown),
    ``yaw_drag_per_rad2`` k and ``source`` (anemometer | drives_yml | drives_yml, road
    direction unknown | none)."""

    headwind_mps: np.ndarray
    crosswind_sq_mps2: np.ndarray
    headwind_sq_mps2: np.ndarray
    yaw_drag_per_rad2: float
    source: str

    def drag_change_n(self, f2_n_per_kmh2: np.ndarray | float, speed_kmh: np.ndarray) -> np.ndarray:
        """ΔF per interval, N, for the road load's f2 (N/(km/h)²) at ground speed ``speed_kmh``:
        3.6²·f2·(2·v·u + E[u²] + (k + ½)·E[c²]) with v in m/s (module docstring)."""
        v_mps = np.asarray(speed_kmh, dtype=float) / KMH_PER_MPS
        rise = (2.0 * v_mps * self.headwind_mps + self.headwind_sq_mps2
                + (self.yaw_drag_per_rad2 + 0.5) * self.crosswind_sq_mps2)
        return KMH_PER_MPS**2 * np.asarray(f2_n_per_kmh2, dtype=float) * rise


def wind_options(replay: Mapping[str, Any], vehicle: Mapping[str, Any]) -> dict[str, Any]:
    """``replay.wind`` (``source`` none when absent) with its yaw drag k resolved: vehicle.yml
    ``yaw_drag_per_rad2`` (a wind-tunnel value) wins over the conf's ASSUMED one."""
    wind = dict(replay.get("wind") or {"source": "none"})
    if vehicle.get("yaw_drag_per_rad2") is not None:
        wind["yaw_drag_per_rad2"] = float(vehicle["yaw_drag_per_rad2"])
    return wind


def no_wind(n: int) -> IntervalWind:
    """The calm of ``n`` intervals (``source`` none)."""
    z = np.zeros(n)
    return IntervalWind(z, z, z, 0.0, "none")


def track_heading_deg(latitude_deg: np.ndarray, longitude_deg: np.ndarray,
                      distance_m: np.ndarray, window_m: float) -> np.ndarray:
    """Per sample the bearing (deg clockwise from north) of the GNSS track's displacement from
    ``window_m``/2 of road before the sample to ``window_m``/2 after it (``distance_m`` the
    travelled distance, non-decreasing); NaN without fixes there or where the track moves less
    than half the window (standstill, a fix dropout)."""
    lat, lon = np.asarray(latitude_deg, float), np.asarray(longitude_deg, float)
    s = np.asarray(distance_m, float)
    out = np.full(s.size, np.nan)
    ok = np.isfinite(lat) & np.isfinite(lon) & np.isfinite(s)
    if ok.sum() < 2:
        return out
    s_ok, la, lo = s[ok], lat[ok], lon[ok]
    i0 = np.clip(np.searchsorted(s_ok, s - 0.5 * window_m, side="left"), 0, s_ok.size - 1)
    i1 = np.clip(np.searchsorted(s_ok, s + 0.5 * window_m, side="right") - 1, 0, s_ok.size - 1)
    east, north = displacement_m(la[i0], lo[i0], la[i1], lo[i1])
    moved = np.hypot(east, north) >= 0.5 * window_m
    out[moved] = bearing_deg(east[moved], north[moved])
    return out


def _column(d: pd.DataFrame, name: str) -> np.ndarray:
    return d[name].to_numpy(float) if name in d else np.full(len(d), np.nan)


def _anemometer(d: pd.DataFrame, start: np.ndarray, speed_kmh: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, float]:
    """u (m/s) and c² ((m/s)²) of the on-board anemometer at the interval starts (0 where it
    has no value) and the share of intervals it covers."""
    vr = _column(d, "relative_air_speed_kmh")[start]
    yaw = _column(d, "relative_air_angle_deg")[start]
    u = relative_air_headwind_kmh(vr, yaw, speed_kmh) / KMH_PER_MPS
    c = relative_air_crosswind_kmh(vr, yaw) / KMH_PER_MPS
    ok = np.isfinite(u) & np.isfinite(c)
    share = float(ok.mean()) if ok.size else 0.0
    return np.where(ok, u, 0.0), np.where(ok, c * c, 0.0), share


def _station(d: pd.DataFrame, start: np.ndarray, distance_m: np.ndarray,
             speed_mps: float, from_deg: float | None, window_m: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """u, E[u²] and E[c²] of the stationary wind on the intervals: projected on the track's
    heading where it is known, its expectation over directions elsewhere; and whether any
    interval had a heading."""
    n = start.size
    heading = np.full(n, np.nan)
    if from_deg is not None and np.isfinite(from_deg):
        heading = track_heading_deg(_column(d, "latitude_deg"), _column(d, "longitude_deg"),
                                    distance_m, window_m)[start]
    known = np.isfinite(heading)
    u = np.where(known, along_road_headwind_mps(speed_mps, from_deg, heading), 0.0)
    c = np.where(known, crosswind_mps(speed_mps, from_deg, heading), 0.0)
    half = 0.5 * speed_mps**2
    return u, np.where(known, u * u, half), np.where(known, c * c, half), bool(known.any())


def interval_wind(d: pd.DataFrame, start: np.ndarray, speed_kmh: np.ndarray,
                  distance_m: np.ndarray, station: Mapping[str, Any] | None,
                  options: Mapping[str, Any] | None) -> IntervalWind:
    """The wind on the intervals ``start`` of one drive's samples ``d`` (sorted by time).

    Args:
        d: the drive's primary rows (``relative_air_speed_kmh`` / ``relative_air_angle_deg``
            km/h / deg, ``latitude_deg`` / ``longitude_deg`` where logged).
        start: index in ``d`` of each interval's first sample.
        speed_kmh: ground speed per interval, km/h.
        distance_m: travelled distance per sample of ``d``, m (for the track heading).
        station: the drive's drives.yml ``wind_speed_mps`` (m/s) and ``wind_from_deg`` (deg,
            where the wind comes from), or None.
        options: ``replay.wind``: ``source`` (:data:`WIND_SOURCES`), ``yaw_drag_per_rad2`` (k,
            1/rad²), ``heading_window_m`` (m), ``min_anemometer_share``.
    """
    opts = dict(options or {})
    source = str(opts.get("source", "none"))
    if source not in WIND_SOURCES:
        raise ValueError(f"replay.wind.source must be one of {', '.join(WIND_SOURCES)}, got "
                         f"{source!r}")
    k = float(opts.get("yaw_drag_per_rad2") or 0.0)
    if source == "none" or start.size == 0:
        return no_wind(start.size)
    if source in ("auto", "anemometer"):
        u, c2, share = _anemometer(d, start, speed_kmh)
        if share > 0 and (source == "anemometer"
                          or share >= float(opts.get("min_anemometer_share", 0.5))):
            return IntervalWind(u, c2, u * u, k, "anemometer")
        if source == "anemometer":
            return no_wind(start.size)
    w = (station or {}).get("wind_speed_mps")
    if w is None or not np.isfinite(float(w)):
        return no_wind(start.size)
    frm = (station or {}).get("wind_from_deg")
    frm = float(frm) if frm is not None else None
    u, u2, c2, known = _station(d, start, distance_m, float(w), frm,
                                float(opts.get("heading_window_m", 50.0)))
    label = "drives_yml" if known else "drives_yml, road direction unknown"
    return IntervalWind(u, c2, u2, k, label)
