"""Lateral acceleration from the GNSS track, for drives that log no steering angle.

Cornering costs force: the tyres' lateral force ``m a_lat`` comes with slip, and the slip with a
drag of about ``(m a_lat)^2 / C_alpha`` (``C_alpha`` the vehicle's cornering stiffness, N/rad):
~2 N at 0.3 m/s^2 on a 2.5 t car, ~30 N at 1.2 m/s^2 (150 km/h through a 1.5 km radius). The
road-load selections leave curves out by the steering angle; a log without it still has the
path when it has GNSS positions: the curvature ``kappa`` (1/m) of the track and the speed give
``a_lat = v^2 kappa``. The curvature is the Menger curvature of three track points half a
``window_m`` apart (the circle through them), which averages the position noise over that much
road. Plain numerics, no Kedro.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from onroad.physics.geodesy import EARTH_RADIUS_M


def local_xy_m(latitude_deg: np.ndarray, longitude_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """East and north offsets, m, of the positions from their first finite one (equirectangular:
    exact to 1e-4 over the tens of km of one drive)."""
    lat = np.asarray(latitude_deg, dtype=float)
    lon = np.asarray(longitude_deg, dtype=float)
    ok = np.isfinite(lat) & np.isfinite(lon)
    if not ok.any():
        return np.full(lat.shape, np.nan), np.full(lat.shape, np.nan)
    lat0, lon0 = lat[ok][0], lon[ok][0]
    east = EARTH_RADIUS_M * np.cos(np.radians(lat0)) * np.radians(lon - lon0)
    north = EARTH_RADIUS_M * np.radians(lat - lat0)
    return east, north


def track_curvature_per_m(east_m: np.ndarray, north_m: np.ndarray, window_m: float) -> np.ndarray:
    """Unsigned curvature of a track, 1/m, at every point: the Menger curvature
    ``4 A / (a b c)`` of the triangle of the points ``window_m / 2`` of track before and after
    it (A its area, a, b, c its sides). NaN at a non-finite position and within half a window
    of the track's ends."""
    x, y = np.asarray(east_m, dtype=float), np.asarray(north_m, dtype=float)
    out = np.full(x.shape, np.nan)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3 or not window_m > 0:
        return out
    xi, yi = x[ok], y[ok]
    s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(xi), np.diff(yi)))))
    half = 0.5 * float(window_m)
    lo = np.searchsorted(s, s - half, side="right") - 1
    hi = np.searchsorted(s, s + half, side="left")
    inner = (lo >= 0) & (hi < s.size) & (s - half >= 0) & (s + half <= s[-1])
    lo, hi = np.clip(lo, 0, s.size - 1), np.clip(hi, 0, s.size - 1)
    ax, ay, bx, by = xi[lo] - xi, yi[lo] - yi, xi[hi] - xi, yi[hi] - yi
    area2 = np.abs(ax * by - ay * bx)  # twice the triangle's area
    a, b, c = np.hypot(ax, ay), np.hypot(bx, by), np.hypot(xi[hi] - xi[lo], yi[hi] - yi[lo])
    with np.errstate(invalid="ignore", divide="ignore"):
        kappa = np.where(a * b * c > 0, 2.0 * area2 / (a * b * c), np.nan)
    out[np.flatnonzero(ok)] = np.where(inner, kappa, np.nan)
    return out


def lateral_acceleration_mps2(primary: pd.DataFrame, window_m: float) -> np.ndarray:
    """Per sample of ``primary`` (columns ``drive``, ``vehicle_speed_kmh``, ``latitude_deg``,
    ``longitude_deg``; sorted by time within a drive) the lateral acceleration of its path,
    m/s^2: ``(v / 3.6)^2 * kappa`` with the track curvature over ``window_m`` of road
    (:func:`track_curvature_per_m`). NaN without positions."""
    out = np.full(len(primary), np.nan)
    if not {"latitude_deg", "longitude_deg"} <= set(primary.columns):
        return out
    v_mps = primary["vehicle_speed_kmh"].to_numpy(dtype=float) / 3.6
    for idx in primary.groupby(primary["drive"].to_numpy(), sort=False).indices.values():
        east, north = local_xy_m(primary["latitude_deg"].to_numpy(float)[idx],
                                 primary["longitude_deg"].to_numpy(float)[idx])
        out[idx] = v_mps[idx] ** 2 * track_curvature_per_m(east, north, window_m)
    return out
