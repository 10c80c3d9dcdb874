"""Positions on the road: the GNSS geometry the road-load steps share.

Over the few kilometres of a test stretch an equirectangular projection (a local flat earth at
the mean latitude) is exact to about 1e-4, which is far below the GNSS noise; every step that
turns latitude/longitude into distances or headings uses these functions.
"""

from __future__ import annotations

import numpy as np

EARTH_RADIUS_M = 6_371_000.0
"""Mean earth radius, m."""


def displacement_m(lat0_deg, lon0_deg, lat1_deg, lon1_deg) -> tuple[np.ndarray, np.ndarray]:
    """East and north components, m, of the displacement from (lat0, lon0) to (lat1, lon1)
    (degrees; scalars or arrays), projected at their mean latitude."""
    lat0, lat1 = np.asarray(lat0_deg, dtype=float), np.asarray(lat1_deg, dtype=float)
    lon0, lon1 = np.asarray(lon0_deg, dtype=float), np.asarray(lon1_deg, dtype=float)
    east = EARTH_RADIUS_M * np.radians(lon1 - lon0) * np.cos(np.radians(0.5 * (lat0 + lat1)))
    north = EARTH_RADIUS_M * np.radians(lat1 - lat0)
    return east, north


def bearing_deg(east_m, north_m) -> np.ndarray:
    """Bearing of a displacement, degrees clockwise from north in [0, 360)."""
    return np.degrees(np.arctan2(east_m, north_m)) % 360.0


def distance_m(lat0_deg, lon0_deg, lat1_deg, lon1_deg) -> np.ndarray:
    """Distance in m between two positions (degrees; scalars or arrays)."""
    return np.hypot(*displacement_m(lat0_deg, lon0_deg, lat1_deg, lon1_deg))
