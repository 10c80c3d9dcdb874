"""Out-and-back pairing of constant-speed segments: each segment's GNSS heading, and groups
that pair a segment with an opposite-direction one of the same drive at the same speed (the
wind's first-order effect changes sign with the direction, so the pair's mean cancels it)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from onroad.physics.geodesy import bearing_deg, displacement_m


def segment_heading_deg(samples: pd.DataFrame) -> pd.Series:
    """Heading of each segment's displacement from its first to its last GNSS fix, degrees
    clockwise from north (NaN without GNSS position)."""
    g = samples.groupby("segment", sort=True)
    lat, lon = g["latitude_deg"], g["longitude_deg"]
    east, north = displacement_m(lat.first(), lon.first(), lat.last(), lon.last())
    return pd.Series(bearing_deg(east, north), index=lat.first().index)


def pair_opposite_segments(contrib: pd.DataFrame, heading_deg: pd.Series, drive: pd.Series,
                           tolerance_kmh: float, min_angle_deg: float = 135.0) -> np.ndarray:
    """Group ids that pair each segment with an opposite-direction segment of the same drive at
    the same speed (within ``tolerance_kmh``; headings at least ``min_angle_deg`` apart), as a
    coastdown pair in WLTP is run in both directions: the wind's (and a residual slope's) effect
    changes sign with the direction, so the pair's mean cancels it to first order. Greedy by
    speed; unpaired segments keep their own group."""
    seg = contrib["segment"].to_numpy()
    v = contrib["speed_kmh"].to_numpy(float)
    h = heading_deg.reindex(seg).to_numpy(float)
    d = drive.reindex(seg).astype(str).to_numpy()
    group = seg.copy()
    used = np.zeros(seg.size, dtype=bool)
    for i in np.argsort(v):
        if used[i] or not np.isfinite(h[i]):
            continue
        diff = np.abs((h - h[i] + 180.0) % 360.0 - 180.0)
        cand = np.flatnonzero(~used & (d == d[i]) & (np.abs(v - v[i]) <= tolerance_kmh)
                              & (diff >= min_angle_deg))
        cand = cand[cand != i]
        if cand.size:
            j = cand[np.argmin(np.abs(v[cand] - v[i]))]
            used[i] = used[j] = True
            group[j] = group[i]
    return group
