"""A recorded drive prepared for the replay (:mod:`onroad.simulation.replay`): its valid
intervals and what was logged on them.

For one drive of ``drives_primary``: the valid samples (outside any ``gap``, time, speed and
battery power finite) and the intervals between two consecutive ones; the interval kinematics
(time and duration, s; mean speed, km/h, smoothed within each gap-free run; acceleration, m/s²);
the road grade, rad, from the preferred available source (GNSS altitude, IMU pitch, or a drive
declared flat; :data:`GRADE_SOURCES`); the driving resistance, N, per logged suspension level;
the auxiliary power, W; and the logged neutral, brake, gear, motor speed (1/min) and torque
(N m) and pedal as interval means (:mod:`onroad.simulation.replay_signals`). No value is
interpolated across a gap.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.pitch import grade_from_altitude_rad
from onroad.physics.road_load import RoadLoad
from onroad.signals.filters import smooth
from onroad.signals.segments import runs
from onroad.simulation.cycles import IntervalKinematics
from onroad.simulation.replay_wind import IntervalWind, interval_wind, no_wind
from onroad.simulation.replay_signals import (
    aux_power_on_intervals,
    interval_values,
    logged_flags,
    logged_gear,
    logged_motor,
    logged_pedal,
    suspension_levels,
)

class ReplayError(ValueError):
    """A drive that cannot be replayed (missing columns, too few valid samples)."""


GRADE_SOURCES = ("imu", "altitude", "flat", "none")
"""Where a replayed drive's road grade comes from (results contract, ``grade_source``): the IMU
pitch, the GNSS altitude, a drive the campaign declares flat (drives.yml ``road_grade: flat``),
or none (replayed flat without knowing it: not in the headline figure)."""
HEADLINE_GRADE_SOURCES = ("imu", "altitude", "flat")
"""Grade sources whose drives count in the headline replay figure (``in_headline``)."""
DEFAULT_CASE = "run"
"""Road-load case label of intervals that use the drive mode's model (no model for the level)."""


def resistance_by_level(
    speed_kmh: np.ndarray,
    levels: np.ndarray,
    models: Mapping[str, RoadLoad],
    default: RoadLoad,
    wind: IntervalWind | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Driving resistance per interval from the logged suspension level, N.

    Each interval uses the model of its level where one is given, else ``default`` (the drive
    mode's model), plus the drag change of the drive's ``wind`` with that model's f2
    (:mod:`onroad.simulation.replay_wind`; none: calm). Returns the force, a bool mask of
    intervals that used the default and the road-load case label per interval (the level, or
    :data:`DEFAULT_CASE`).
    """
    wind = wind if wind is not None else no_wind(speed_kmh.size)

    def force_of(model: RoadLoad) -> np.ndarray:
        return model.force_n(speed_kmh) + wind.drag_change_n(model.f2_n_per_kmh2, speed_kmh)

    force = force_of(default)
    used_default = np.ones(speed_kmh.size, dtype=bool)
    case = np.full(speed_kmh.size, DEFAULT_CASE, dtype=object)
    lv = np.asarray(levels, dtype=object)
    for level, model in models.items():
        sel = np.array([x == level for x in lv], dtype=bool)
        if sel.any():
            force = np.where(sel, force_of(model), force)
            used_default &= ~sel
            case[sel] = level
    return force, used_default, case


def grade_preference(options: Mapping[str, Any]) -> list[str]:
    """The grade sources to try, best first (conf ``replay.grade_sources``; the former single
    ``grade_source: altitude | pitch | none`` is still read)."""
    pref = options.get("grade_sources")
    if pref is None:
        one = str(options.get("grade_source", "altitude"))
        pref = {"altitude": ["altitude", "flat"], "pitch": ["imu", "flat"],
                "imu": ["imu", "flat"], "none": []}.get(one, [one])
    pref = [str(p) for p in pref]
    bad = sorted(set(pref) - set(GRADE_SOURCES[:-1]))
    if bad:
        raise ReplayError(f"replay.grade_sources: unknown source(s) {bad}; use any of "
                          f"{list(GRADE_SOURCES[:-1])} in order of preference")
    return pref


def _interval_grade(
    d: pd.DataFrame,
    valid: np.ndarray,
    start: np.ndarray,
    kin: IntervalKinematics,
    options: Mapping[str, Any],
    flat: bool = False,
) -> tuple[np.ndarray, str]:
    """Road grade per interval, rad, and where it came from (:data:`GRADE_SOURCES`).

    The sources of :func:`grade_preference` are tried in order. ``altitude``: ``sin(alpha) = dh
    / ds`` from the smoothed GNSS altitude, so the climbing power ``m g sin(alpha) v`` equals
    ``m g dh/dt``; below ``grade_min_speed_kmh`` the grade is taken as 0. ``imu``: the IMU pitch
    (it carries the sensor's mounting angle and the body pitch under acceleration, so it is
    biased). ``flat``: 0 on a drive the campaign declares flat (``flat``). A signal missing on
    most valid samples is skipped. Nothing found: 0 with source ``none``.
    """
    n = kin.dt_s.size
    for source in grade_preference(options):
        if source == "flat":
            if flat:
                return np.zeros(n), "flat"
            continue
        column = {"altitude": "altitude_m", "imu": "pitch_deg"}[source]
        if column not in d:
            continue
        x = d[column].to_numpy(float)
        ok = valid & np.isfinite(x)
        if ok.sum() < max(2, 0.5 * valid.sum()):
            continue
        if source == "imu":
            return interval_values(np.deg2rad(np.nan_to_num(x)), start), "imu"
        return _altitude_grade(d, x, ok, start, kin, options), "altitude"
    return np.zeros(n), "none"


def _altitude_grade(d: pd.DataFrame, x: np.ndarray, ok: np.ndarray, start: np.ndarray,
                    kin: IntervalKinematics, options: Mapping[str, Any]) -> np.ndarray:
    """Grade per interval, rad, from the GNSS altitude ``x`` (m) on the samples ``ok``: the slope
    of the altitude over the driven distance, a local linear regression over
    ``altitude_window_m`` of road within each run of valid samples
    (:func:`onroad.physics.pitch.grade_from_altitude_rad`, the road-load pipelines' grade), at
    the interval's start; 0 below ``grade_min_speed_kmh``.

    Why a regression over distance: the climbing force ``m g sin(alpha)`` enters the replay at
    every interval, and the energy of its noise does not cancel (the driving side costs
    ``1/eta``, the braking side returns at most ``eta`` and partly goes to the friction brakes).
    A finite difference of the altitude between consecutive 10 Hz samples turns 0.3 m of GNSS
    altitude noise into about 1 % grade noise (240 N on a 2.5 t car) even after smoothing; the
    regression over 200 m leaves about 0.1 %.
    """
    window_m = float(options.get("altitude_window_m", 200.0))
    t = d["time_s"].to_numpy(float)
    v = np.nan_to_num(d["vehicle_speed_kmh"].to_numpy(float), nan=0.0)
    grade = np.zeros(x.size)
    for a, b in runs(ok):
        if b - a >= 2:
            grade[a:b] = np.nan_to_num(grade_from_altitude_rad(t[a:b], v[a:b], x[a:b], window_m))
    moving = kin.speed_kmh >= float(options.get("grade_min_speed_kmh", 5.0))
    sin_a = np.where(moving & ok[start], np.sin(grade[start]), 0.0)
    max_sin = float(options.get("max_abs_grade", 0.3))
    return np.arcsin(np.clip(sin_a, -max_sin, max_sin))


@dataclass(frozen=True)
class DriveIntervals:
    """One drive of ``drives_primary`` prepared for the replay: its valid intervals (both ends
    outside any gap) and the logged quantities on them (interval means)."""

    name: str
    kin: IntervalKinematics
    resistance_n: np.ndarray
    used_default_road_load: np.ndarray
    neutral: np.ndarray | None
    braking: np.ndarray | None
    gear: np.ndarray
    aux_power_w: np.ndarray
    motor_speed_rpm: np.ndarray
    motor_torque_nm: np.ndarray
    battery_power_w: np.ndarray
    grade_source: str
    aux_logged: bool
    n_samples: int
    n_gap_samples: int
    road_load_case: np.ndarray | None = None
    aux_source: str = "logged"
    pedal_pct: np.ndarray | None = None
    wind_source: str = "none"
    wind_drag_n: np.ndarray | None = None

    @property
    def in_headline(self) -> bool:
        """True when the drive's grade is known (:data:`HEADLINE_GRADE_SOURCES`)."""
        return self.grade_source in HEADLINE_GRADE_SOURCES


def prepare_drive(
    drive: pd.DataFrame,
    default_road_load: RoadLoad,
    suspension_models: Mapping[str, RoadLoad],
    options: Mapping[str, Any],
    n_gears: int,
    aux_default_w: float = 0.0,
    flat: bool = False,
    idle_power_w: float = 0.0,
    station_wind: Mapping[str, Any] | None = None,
) -> DriveIntervals:
    """Valid intervals, kinematics, grade, road load and logged signals of one drive.

    Args:
        drive: the drive's primary rows (``time_s`` s, ``vehicle_speed_kmh`` km/h,
            ``battery_power_w`` W, ``aux_power_w`` W, ``gear``, ``neutral``, ``brake``,
            ``motor_speed_rpm``, ``motor_torque_nm``, ``altitude_m``/``pitch_deg``,
            ``suspension_level``, ``gap``).
        default_road_load: the run's road load (levels without an estimated model).
        suspension_models: estimated road load per suspension level (may be empty).
        options: conf block ``replay``: ``smoothing`` (filters spec for the speed trace),
            ``grade_sources`` (order of preference, :func:`grade_preference`),
            ``altitude_window_m``, ``grade_min_speed_kmh``, ``max_abs_grade``,
            ``use_measured_neutral``, ``use_measured_brake``, ``min_valid_samples``,
            ``aux_standstill_min_samples``, ``idle_max_abs_torque_nm``.
        n_gears: gears of the vehicle (the logged gear is clipped to them).
        aux_default_w: auxiliary power where ``aux_power_w`` is not logged and the drive has
            no standstill to estimate it from, W.
        flat: the campaign declares the drive flat (drives.yml ``road_grade: flat``).
        idle_power_w: the drivetrain standby power, W: a standstill estimate of the auxiliary
            power is the battery power at standstill minus this.
        station_wind: the drive's drives.yml ``wind_speed_mps`` / ``wind_from_deg`` (or None);
            with ``options["wind"]`` it sets the drive's own wind (:func:`interval_wind`).

    The auxiliary (and heating) power is the logged ``aux_power_w`` (``aux_source: logged``);
    a drive that does not log it gets the median battery power at standstill minus the standby
    power (``standstill``: heating that changes along the drive is then missed), else
    ``aux_default_w`` (``conf``).

    Steps: the valid samples (:func:`_valid_samples`) and the intervals between two consecutive
    ones, the kinematics with the grade (:func:`_drive_kinematics`), the auxiliary power, the
    drive's wind (:func:`interval_wind`), the road load per suspension level with it
    (:func:`resistance_by_level`) and the logged neutral, brake,
    gear, motor and pedal signals (:mod:`onroad.simulation.replay_signals`).
    """
    name = str(drive["drive"].iloc[0]) if "drive" in drive and len(drive) else "?"
    d = drive.sort_values("time_s")
    t, v_raw, p_batt, valid = _valid_samples(d, name, options)
    # intervals whose two ends are valid and consecutive
    start = np.flatnonzero(valid[:-1] & valid[1:] & (np.diff(t) > 0))
    kin, grade_source = _drive_kinematics(d, t, v_raw, valid, start, options, flat)
    aux, aux_logged, aux_source = aux_power_on_intervals(d, valid, start, options, aux_default_w,
                                                         idle_power_w)
    distance_m = np.concatenate(([0.0], np.cumsum(np.diff(t) * np.nan_to_num(v_raw[:-1]) / 3.6)))
    wind = interval_wind(d, start, kin.speed_kmh, distance_m, station_wind, options.get("wind"))
    levels = suspension_levels(d, start)
    calm, used_default, case = resistance_by_level(kin.speed_kmh, levels, suspension_models,
                                                   default_road_load)
    resist = calm if wind.source == "none" else resistance_by_level(
        kin.speed_kmh, levels, suspension_models, default_road_load, wind)[0]
    neutral, braking = logged_flags(d, start, options)
    gear = logged_gear(d, start, n_gears)
    rpm_m, trq_m = logged_motor(d, start, neutral)
    return DriveIntervals(
        name, kin, resist, used_default, neutral, braking, gear, aux, rpm_m, trq_m,
        interval_values(p_batt, start), grade_source, aux_logged,
        int(t.size), int((~valid).sum()), case, aux_source, logged_pedal(d, start),
        wind.source, resist - calm,
    )


def _valid_samples(
    d: pd.DataFrame, name: str, options: Mapping[str, Any]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Time, s, speed, km/h, battery power, W, and the valid-sample mask (outside any ``gap``,
    all three finite) of a drive's rows ``d`` sorted by time; a :class:`ReplayError` with fewer
    than ``min_valid_samples`` (default 20) valid samples."""
    t = d["time_s"].to_numpy(float)
    v_raw = d["vehicle_speed_kmh"].to_numpy(float)
    p_batt = d["battery_power_w"].to_numpy(float)
    gap = d["gap"].fillna(False).to_numpy(bool) if "gap" in d else np.zeros(t.size, bool)
    valid = ~gap & np.isfinite(t) & np.isfinite(v_raw) & np.isfinite(p_batt)
    n_min = int(options.get("min_valid_samples", 20))
    if valid.sum() < n_min:
        raise ReplayError(
            f"drive {name!r}: only {int(valid.sum())} valid samples (need {n_min}); check gaps "
            "and the battery voltage/current signals"
        )
    return t, v_raw, p_batt, valid


def _drive_kinematics(
    d: pd.DataFrame,
    t: np.ndarray,
    v_raw: np.ndarray,
    valid: np.ndarray,
    start: np.ndarray,
    options: Mapping[str, Any],
    flat: bool,
) -> tuple[IntervalKinematics, str]:
    """Kinematics of the intervals ``start``: time and duration, s, mean speed, km/h (the speed
    ``v_raw`` smoothed within each gap-free run with ``smoothing``, not below 0), acceleration,
    m/s², and the grade, rad, with its source (:func:`_interval_grade`)."""
    v = v_raw.copy()
    v[~valid] = 0.0
    for a, b in runs(valid):  # smooth within each gap-free run only
        v[a:b] = smooth(v[a:b], options.get("smoothing"))
    v = np.clip(v, 0.0, None)
    dt = t[start + 1] - t[start]
    kin = IntervalKinematics(
        t[start], dt, interval_values(v, start), (v[start + 1] - v[start]) / 3.6 / dt,
        np.zeros(start.size),
    )
    grade, grade_source = _interval_grade(d, valid, start, kin, options, flat)
    kin = IntervalKinematics(kin.time_s, kin.dt_s, kin.speed_kmh, kin.acceleration_mps2, grade)
    return kin, grade_source
