"""IMU pitch mounting bias from the altitude profile the pitch implies (plain numerics).

An IMU pitch reads the road grade plus the sensor's mounting bias ``b`` and the body pitch of
the sprung mass, ``k a`` (``a`` the longitudinal acceleration). Integrated over the driven
distance ``s`` within a segment ``j``, the pitch predicts the road's altitude:

    h(s) = h_j + integral of tan(pitch) ds - b s - k integral of a ds      (b in rad, k in rad per m/s^2)

with ``h_j`` the (unknown) altitude at the segment's start. :func:`fit_pitch_offset_to_altitude`
fits ``b`` (and ``k``) common to a drive, with one ``h_j`` per segment, to the logged GNSS
altitude by least squares.

Why not compare the pitch with the slope of the altitude: an altitude slope needs a road
window (~200 m) to beat the GNSS noise, and over that window it is the road's *mean* grade,
while the pitch reads the grade where the vehicle is. On a road whose grade changes within the
window, and on segments shorter than it (a short coast on a hill, where the slope degenerates
to one chord over the segment while the pitch is averaged over time, slow parts weighing
more), the difference does not average out: on a hilly coastdown drive of the generated taycan
campaign seed 5 (three coasts of 8-11 s) the slope comparison put the bias 0.23 deg off (~100 N
of climbing force on 2.5 t), the profile 0.02 deg. The profile compares like with like at every
sample and needs no window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid

from onroad.physics.longitudinal import driven_distance_m


@dataclass(frozen=True)
class PitchOffset:
    """Fitted pitch offset of one drive: ``bias_deg`` (deg), ``gain_deg_per_mps2`` (deg of body
    pitch per m/s^2 of acceleration; 0 when not fitted), ``road_m`` (m of road behind the fit)
    and ``n_samples``."""

    bias_deg: float
    gain_deg_per_mps2: float
    road_m: float
    n_samples: int


def _filled(x: np.ndarray) -> np.ndarray | None:
    """``x`` with NaNs linearly interpolated over the sample index; None with < 2 finite."""
    ok = np.isfinite(x)
    if ok.sum() < 2:
        return None
    if ok.all():
        return x
    i = np.arange(x.size)
    return np.interp(i, i[ok], x[ok])


def fit_pitch_offset_to_altitude(
    time_s: np.ndarray,
    speed_kmh: np.ndarray,
    pitch_deg: np.ndarray,
    altitude_m: np.ndarray,
    acceleration_mps2: np.ndarray,
    segment: np.ndarray,
    with_gain: bool = False,
    min_road_m: float = 200.0,
) -> PitchOffset | None:
    """Mounting bias (and with ``with_gain`` the body-pitch gain) of one drive's IMU pitch from
    the GNSS altitude (see the module docstring). Rows are one drive's samples ordered by
    segment and time (``segment`` labels contiguous runs; ``speed_kmh`` the speed the distance
    is integrated from, km/h). A segment needs three finite altitudes and two finite pitches;
    None when the usable segments cover less than ``min_road_m`` of road (m): over a shorter
    stretch the GNSS altitude noise does not determine the bias."""
    if min_road_m <= 0:
        raise ValueError(f"min_road_m must be a positive distance in m, got {min_road_m}")
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_kmh, dtype=float)
    p = np.asarray(pitch_deg, dtype=float)
    h = np.asarray(altitude_m, dtype=float)
    a = np.nan_to_num(np.asarray(acceleration_mps2, dtype=float))
    seg = np.asarray(segment)
    ys, xs, road, n = [], [], 0.0, 0
    for s in np.unique(seg):
        j = np.flatnonzero(seg == s)
        pj = _filled(p[j])
        ok = np.isfinite(h[j])
        if pj is None or ok.sum() < 3:
            continue
        d = driven_distance_m(t[j], v[j])
        y = (cumulative_trapezoid(np.tan(np.radians(pj)), d, initial=0.0) - h[j])[ok]
        x = np.column_stack((d, cumulative_trapezoid(a[j], d, initial=0.0)))[ok]
        ys.append(y - y.mean())
        xs.append(x - x.mean(axis=0))
        road += float(d[-1])
        n += int(ok.sum())
    if not ys or road < min_road_m:
        return None
    y, x = np.concatenate(ys), np.concatenate(xs)
    if not with_gain:
        x = x[:, :1]
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    gain = float(np.degrees(coef[1])) if with_gain else 0.0
    return PitchOffset(float(np.degrees(coef[0])), gain, road, n)


__all__ = ["PitchOffset", "fit_pitch_offset_to_altitude"]
