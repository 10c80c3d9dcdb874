"""Road grade and the pitch correction of the seed study (section 3.3.1, equations 3.2-3.5).

A coasting vehicle on a slope is decelerated by the road load *and* by the climbing force
``F_climb = m g sin(alpha)`` (eq. 3.2). The pitch correction removes the slope's effect from the
speed signal:

* ``a_climb(t) = F_climb(t) / (m + m_rot)``                     (eq. 3.3)
* ``dv(t) = integral of a_climb dt``, zero at each segment start  (eq. 3.4)
* ``v_corr(t) = v(t) + dv(t)``                                  (eq. 3.5)

All of it is done in SI units (m/s, m/s^2, s) and converted to km/h only at the interface, so a
km/h signal cannot be corrected with an m/s increment (the seed tool's bug class).

The grade comes from the IMU pitch (degrees, nose up positive) or, for drives without an IMU
pitch, from the GNSS altitude over the driven distance. A measured pitch also contains the
sensor's mounting bias and the body pitch of the sprung mass (proportional to the longitudinal
acceleration); :func:`fit_pitch_offset` estimates both from the altitude-derived grade so they
can be removed. Plain numerics; nothing here knows about Kedro.
"""

from __future__ import annotations

import logging
from collections.abc import Collection, Mapping
from typing import Any

import numpy as np
import pandas as pd
from scipy.signal import savgol_filter

from onroad.physics.longitudinal import driven_distance_m
from onroad.physics.pitch_offset import fit_pitch_offset_to_altitude
from onroad.physics.units import G_MPS2, KMH_PER_MPS


log = logging.getLogger(__name__)


class PitchCorrectionError(ValueError):
    """A pitch-correction parameter is invalid (names the stage and the parameter)."""


def grade_from_altitude_rad(
    time_s: np.ndarray,
    speed_kmh: np.ndarray,
    altitude_m: np.ndarray,
    window_m: float = 200.0,
    step_m: float = 2.0,
) -> np.ndarray:
    """Road grade angle in rad from GNSS altitude: the slope d(altitude)/d(distance).

    The altitude is resampled onto a uniform distance grid (``step_m``) and differentiated by a
    first-order Savitzky-Golay filter over ``window_m`` of road (a local linear regression, which
    rejects the GNSS altitude noise), then mapped back to the samples. Standstill samples get
    the grade of the road where the vehicle stands. NaN altitudes are interpolated over
    distance; with fewer than two valid altitudes the result is all NaN.
    """
    if window_m <= 0 or step_m <= 0:
        raise ValueError(f"window_m ({window_m}) and step_m ({step_m}) must be positive metres")
    alt = np.asarray(altitude_m, dtype=float)
    dist = driven_distance_m(time_s, speed_kmh)
    ok = np.isfinite(alt)
    if ok.sum() < 2 or dist[-1] <= step_m:
        return np.full(alt.shape, np.nan)
    d_ok, a_ok = dist[ok], alt[ok]
    keep = np.concatenate(([True], np.diff(d_ok) > 0))
    d_ok, a_ok = d_ok[keep], a_ok[keep]
    if d_ok.size < 2:
        return np.full(alt.shape, np.nan)
    grid = np.arange(d_ok[0], d_ok[-1] + step_m, step_m)
    alt_grid = np.interp(grid, d_ok, a_ok)
    win = max(3, int(round(window_m / step_m)) | 1)
    if grid.size < win:
        slope = np.full(grid.shape, np.polyfit(grid, alt_grid, 1)[0]) if grid.size >= 2 else 0.0
    else:
        slope = savgol_filter(alt_grid, window_length=win, polyorder=1, deriv=1, delta=step_m)
    return np.arctan(np.interp(dist, grid, slope))


def fit_pitch_offset(
    pitch_deg: np.ndarray,
    reference_grade_rad: np.ndarray,
    acceleration_mps2: np.ndarray,
    mask: np.ndarray | None = None,
) -> tuple[float, float]:
    """Mounting bias (deg) and body-pitch gain (deg per m/s^2) of an IMU pitch signal.

    Model: ``pitch_deg = degrees(grade) + bias_deg + gain * acceleration_mps2 + noise``, fitted by
    least squares against an independent grade (from GNSS altitude) over the samples in ``mask``
    (e.g. moving, no gap). Returns ``(0.0, 0.0)`` when fewer than 100 usable samples exist.
    """
    p = np.asarray(pitch_deg, dtype=float)
    g = np.degrees(np.asarray(reference_grade_rad, dtype=float))
    a = np.asarray(acceleration_mps2, dtype=float)
    use = np.isfinite(p) & np.isfinite(g) & np.isfinite(a)
    if mask is not None:
        use &= np.asarray(mask, dtype=bool)
    if use.sum() < 100:
        return 0.0, 0.0
    design = np.column_stack((np.ones(use.sum()), a[use]))
    coef, *_ = np.linalg.lstsq(design, p[use] - g[use], rcond=None)
    return float(coef[0]), float(coef[1])


def grade_from_pitch_rad(
    pitch_deg: np.ndarray,
    bias_deg: float = 0.0,
    gain_deg_per_mps2: float = 0.0,
    acceleration_mps2: np.ndarray | float = 0.0,
) -> np.ndarray:
    """Road grade in rad from an IMU pitch in degrees, minus its bias and body pitch."""
    p = np.asarray(pitch_deg, dtype=float)
    a = np.asarray(acceleration_mps2, dtype=float)
    return np.radians(p - bias_deg - gain_deg_per_mps2 * a)


def climbing_acceleration_mps2(grade_rad, mass_kg: float, rotating_mass_kg: float) -> np.ndarray:
    """Deceleration caused by the slope, eq. 3.2/3.3: ``m g sin(alpha) / (m + m_rot)`` in m/s^2
    (positive uphill: it slows the vehicle)."""
    if mass_kg <= 0 or rotating_mass_kg < 0:
        raise ValueError(f"mass_kg ({mass_kg}) must be > 0 and rotating_mass_kg >= 0")
    g = np.asarray(grade_rad, dtype=float)
    return mass_kg * G_MPS2 * np.sin(g) / (mass_kg + rotating_mass_kg)


def pitch_speed_increment_kmh(
    time_s: np.ndarray,
    grade_rad: np.ndarray,
    segment: np.ndarray,
    mass_kg: float,
    rotating_mass_kg: float,
) -> np.ndarray:
    """Speed increment dv(t) in km/h that removes the slope's effect, eq. 3.4.

    ``dv`` is the time integral (trapezoidal, in m/s) of the climbing deceleration within each
    segment, zero at the segment's first sample (integration constant of eq. 3.4), returned in
    km/h. Rows must be ordered by segment and time; ``segment`` labels contiguous runs. NaN
    grades count as zero slope.
    """
    t = np.asarray(time_s, dtype=float)
    seg = np.asarray(segment)
    a = np.nan_to_num(climbing_acceleration_mps2(grade_rad, mass_kg, rotating_mass_kg), nan=0.0)
    if t.size == 0:
        return np.zeros(0)
    inc = np.zeros(t.size)
    inc[1:] = np.diff(t) * 0.5 * (a[1:] + a[:-1])
    starts = np.concatenate(([True], seg[1:] != seg[:-1]))
    inc[starts] = 0.0
    total = np.cumsum(inc)
    base = np.maximum.accumulate(np.where(starts, np.arange(t.size), 0))
    return (total - total[base]) * KMH_PER_MPS


def correct_speed_kmh(
    time_s: np.ndarray,
    speed_kmh: np.ndarray,
    grade_rad: np.ndarray,
    segment: np.ndarray,
    mass_kg: float,
    rotating_mass_kg: float,
) -> np.ndarray:
    """Pitch-corrected speed in km/h, eq. 3.5: ``v_corr = v + dv`` (see
    :func:`pitch_speed_increment_kmh`)."""
    dv = pitch_speed_increment_kmh(time_s, grade_rad, segment, mass_kg, rotating_mass_kg)
    return np.asarray(speed_kmh, dtype=float) + dv


# ------------------------------------------------ per drive: which grade, with fallbacks
GRADE_SOURCES = ("imu_pitch", "gnss_altitude", "flat", "none")
PITCH_BIAS_FITS = ("altitude_profile", "grade_window")
"""``pitch_bias_fit``: the integrated pitch against the GNSS altitude
(:mod:`onroad.physics.pitch_offset`), or the pitch against the altitude slope over
``altitude_window_m`` (:func:`fit_pitch_offset`, the former method)."""


def _finite_share(x: np.ndarray) -> float:
    return float(np.isfinite(x).mean()) if x.size else 0.0


def drive_grades(samples: pd.DataFrame, params: Mapping[str, Any], stage: str,
                 min_share: float = 0.5, flat: Collection[str] = (),
                 warn_ungraded: bool = True) -> tuple[np.ndarray, dict[str, str], list[str]]:
    """Road grade in rad per sample and its source per drive, with the issue's fallbacks.

    Per drive: the IMU pitch (minus its mounting bias and, if asked, body pitch, both estimated
    against the GNSS-altitude grade when the drive has an altitude: ``pitch_bias``
    = ``estimate_offset`` | ``estimate_offset_and_gain`` | ``none``); else the grade from GNSS
    altitude over distance (``altitude_window_m``); else, for a drive in ``flat`` (drives.yml
    ``road_grade: flat``), grade 0 with source ``flat``; else no correction (grade 0, source
    ``none``) with a warning note (``warn_ungraded: false``: no note, the caller says what it
    does with those drives).
    The offset is fitted over the drive's selected segments, not the whole drive: during a
    coastdown the pitch also holds the body pitch of the (nearly constant) deceleration, and an
    offset fitted there removes it with the mounting bias (on the sample: 0.9 N RMSE instead of
    9.8 N with a whole-drive offset). ``pitch_bias_fit`` says against what: ``altitude_profile``
    (default) fits the altitude profile the pitch implies to the GNSS altitude
    (:func:`~onroad.physics.pitch_offset.fit_pitch_offset_to_altitude`; segments covering less
    than ``pitch_bias_min_road_m`` of road give no bias, and the drive's grade is then the
    GNSS-altitude grade, noted); ``grade_window`` the pitch against the altitude slope over
    ``altitude_window_m`` (the former method). A drive counts as having a signal when at least
    ``min_share`` of its samples are finite. Grades are computed segment by segment (segments
    are contiguous in time).
    """
    bias_mode = str(params.get("pitch_bias", "estimate_offset"))
    if bias_mode not in ("estimate_offset", "estimate_offset_and_gain", "none"):
        raise PitchCorrectionError(
            f"{stage}.pitch_bias must be estimate_offset, estimate_offset_and_gain or none; "
            f"got {bias_mode!r}")
    fit_how = str(params.get("pitch_bias_fit", "altitude_profile"))
    if fit_how not in PITCH_BIAS_FITS:
        raise PitchCorrectionError(
            f"{stage}.pitch_bias_fit must be one of {PITCH_BIAS_FITS}, got {fit_how!r} (the "
            "stage's block in conf/base/parameters_rlc_*.yml)")
    window_m = float(params.get("altitude_window_m", 200.0))
    min_road_m = float(params.get("pitch_bias_min_road_m", 200.0))
    if min_road_m <= 0:
        raise PitchCorrectionError(
            f"{stage}.pitch_bias_min_road_m must be a positive road length in m, got {min_road_m}")

    grade = np.zeros(len(samples))
    sources: dict[str, str] = {}
    notes: list[str] = []
    speed = samples["speed_gnss_kmh"].to_numpy(float)
    can = samples["speed_can_kmh"].to_numpy(float)
    speed = np.where(np.isfinite(speed), speed, can)
    t = samples["time_s"].to_numpy(float)
    pitch = samples["pitch_deg"].to_numpy(float)
    alt = samples["altitude_m"].to_numpy(float)
    acc = samples["acceleration_mps2"].to_numpy(float) if "acceleration_mps2" in samples else np.zeros(len(samples))
    seg = samples["segment"].to_numpy()
    for drive, idx in samples.groupby("drive", sort=False).indices.items():
        has_pitch = _finite_share(pitch[idx]) >= min_share
        has_alt = _finite_share(alt[idx]) >= min_share
        alt_grade = np.full(idx.size, np.nan)
        if has_alt:
            sub_seg = seg[idx]
            for s in np.unique(sub_seg):
                j = np.flatnonzero(sub_seg == s)
                alt_grade[j] = grade_from_altitude_rad(t[idx][j], speed[idx][j], alt[idx][j], window_m)
        offset = None
        use_pitch = has_pitch
        with_gain = bias_mode == "estimate_offset_and_gain"
        if has_pitch and has_alt and bias_mode != "none" and fit_how == "altitude_profile":
            offset = fit_pitch_offset_to_altitude(t[idx], speed[idx], pitch[idx], alt[idx],
                                                  acc[idx], seg[idx], with_gain, min_road_m)
            if offset is None:
                use_pitch = False
                notes.append(f"drive {drive}: its segments cover less than {min_road_m:g} m of "
                             "road (pitch_bias_min_road_m), too little to estimate the IMU "
                             f"pitch bias: grade taken from GNSS altitude (window {window_m:g} m) "
                             "instead of the pitch")
        if use_pitch:
            b = k = 0.0
            if offset is not None:
                b, k = offset.bias_deg, offset.gain_deg_per_mps2
            elif has_alt and bias_mode != "none":
                b, k = fit_pitch_offset(pitch[idx], alt_grade,
                                        np.nan_to_num(acc[idx]) if with_gain else np.zeros(idx.size))
            g = grade_from_pitch_rad(pitch[idx], b, k, np.nan_to_num(acc[idx]))
            fill = np.where(np.isfinite(alt_grade), alt_grade, 0.0)
            grade[idx] = np.where(np.isfinite(g), g, fill)
            sources[str(drive)] = "imu_pitch"
            if has_alt and bias_mode != "none":
                against = ("the GNSS altitude profile" if offset is not None
                           else "the GNSS-altitude grade")
                notes.append(f"drive {drive}: IMU pitch bias {b:+.3f} deg, body-pitch gain "
                             f"{k:+.3f} deg/(m/s^2) estimated against {against}")
        elif has_alt:
            grade[idx] = np.nan_to_num(alt_grade)
            sources[str(drive)] = "gnss_altitude"
            if not has_pitch:  # (with a pitch, the bias fit fell back: noted above)
                notes.append(f"drive {drive}: no IMU pitch; grade taken from GNSS altitude "
                             f"(window {window_m:g} m)")
        elif str(drive) in flat:
            sources[str(drive)] = "flat"
            notes.append(f"drive {drive}: declared flat in drives.yml (road_grade: flat), no "
                         "climbing force")
        else:
            sources[str(drive)] = "none"
            if warn_ungraded:
                notes.append(f"WARNING drive {drive}: neither IMU pitch nor GNSS altitude; its "
                             "segments are NOT pitch-corrected")
                log.warning("%s: drive %s has neither IMU pitch nor GNSS altitude; its segments "
                            "are NOT pitch-corrected", stage, drive)
    return grade, sources, notes
