"""Driving cycles as speed traces: unit-checked loading and per-interval kinematics.

A cycle is a speed trace ``v(t)`` sampled at arbitrary (strictly increasing) times. The speed is
taken as linear between samples (that is how regulatory cycles are defined), so the simulation
works on the *intervals* between samples: interval ``i`` runs from ``t[i]`` to ``t[i+1]``, has
the duration ``dt_s = t[i+1] - t[i]`` (taken from the data, never assumed), the mean speed
``(v[i] + v[i+1]) / 2`` and the constant acceleration ``(v[i+1] - v[i]) / dt`` (equation 2.11 as
a finite difference). This makes a 1 Hz cycle and its 10 Hz linear interpolation give the same
kinetic energy exactly and the same road-load work to second order in the step.

The speed unit of a cycle file is declared by its column name: ``speed_kmh``, ``speed_mps`` or
``speed_mph``; anything else is refused (the seed study's own FTP-75 file was a trace in mph read
as km/h).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from onroad.physics.units import KMH_PER_MPS

KMH_PER_MPH = 1.609344
SPEED_COLUMNS: dict[str, float] = {"speed_kmh": 1.0, "speed_mps": KMH_PER_MPS, "speed_mph": KMH_PER_MPH}
"""Accepted speed columns and their factor to km/h."""
GRADE_COLUMNS = ("grade_pct", "grade_rad")


class CycleFileError(ValueError):
    """A cycle table that cannot be used as it is (unit not declared, time not increasing, ...)."""


@dataclass(frozen=True)
class Cycle:
    """A speed trace.

    Attributes:
        name: cycle name (file stem).
        time_s: sample times, s, strictly increasing.
        speed_kmh: vehicle speed at the samples, km/h, >= 0.
        grade_rad: road grade angle at the samples, rad (positive uphill); zeros when unknown.
    """

    name: str
    time_s: np.ndarray
    speed_kmh: np.ndarray
    grade_rad: np.ndarray

    @property
    def duration_s(self) -> float:
        """Last minus first sample time, s."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def distance_km(self) -> float:
        """Distance driven, km (trapezoid: exact for a trace linear between samples)."""
        return float(np.sum(interval_mean(self.speed_kmh) * np.diff(self.time_s)) / 3600.0)

    def resampled(self, rate_hz: float) -> "Cycle":
        """The same trace linearly interpolated to ``rate_hz`` (test aid for time-step traps)."""
        step = 1.0 / float(rate_hz)
        n = int(np.floor(self.duration_s / step + 1e-9)) + 1
        t = self.time_s[0] + step * np.arange(n)
        return Cycle(
            self.name,
            t,
            np.interp(t, self.time_s, self.speed_kmh),
            np.interp(t, self.time_s, self.grade_rad),
        )


def interval_mean(x: np.ndarray) -> np.ndarray:
    """Mean of a quantity that is linear between samples, per interval (length n-1)."""
    x = np.asarray(x, dtype=float)
    return 0.5 * (x[1:] + x[:-1])


def cycle_from_frame(frame: pd.DataFrame, name: str) -> Cycle:
    """Build a :class:`Cycle` from a table with ``time_s`` and one declared speed column.

    ``speed_mph`` and ``speed_mps`` are converted to km/h; ``grade_pct`` (100 * rise/run) or
    ``grade_rad`` is optional. Raises :class:`CycleFileError` naming the cycle and the problem.
    """
    cols = [str(c).strip() for c in frame.columns]
    frame = frame.set_axis(cols, axis=1)
    if "time_s" not in cols:
        raise CycleFileError(
            f"cycle {name!r}: no 'time_s' column (columns: {cols}); a cycle needs the sample "
            "time in seconds so that the time step is read, not assumed"
        )
    speed_cols = [c for c in cols if c in SPEED_COLUMNS]
    if len(speed_cols) != 1:
        other = [c for c in cols if c.lower().startswith(("speed", "v", "vel"))]
        raise CycleFileError(
            f"cycle {name!r}: the speed unit must be declared by exactly one column named "
            f"{sorted(SPEED_COLUMNS)}; found {speed_cols or other or cols}. Rename the column to "
            "state its unit (a trace in mph read as km/h is the classic bug this prevents)"
        )
    col = speed_cols[0]
    t = pd.to_numeric(frame["time_s"], errors="coerce").to_numpy(dtype=float)
    v = pd.to_numeric(frame[col], errors="coerce").to_numpy(dtype=float) * SPEED_COLUMNS[col]
    if len(t) < 2:
        raise CycleFileError(f"cycle {name!r}: needs at least two samples, has {len(t)}")
    bad = ~np.isfinite(t) | ~np.isfinite(v)
    if bad.any():
        raise CycleFileError(
            f"cycle {name!r}: {int(bad.sum())} non-numeric or empty values in 'time_s'/{col!r} "
            f"(first at row {int(np.argmax(bad))}); fix the file"
        )
    if np.any(np.diff(t) <= 0.0):
        i = int(np.argmax(np.diff(t) <= 0.0))
        raise CycleFileError(
            f"cycle {name!r}: 'time_s' must increase strictly; row {i + 1} has {t[i + 1]} s "
            f"after {t[i]} s"
        )
    if np.any(v < -1e-9):
        raise CycleFileError(f"cycle {name!r}: negative speeds in {col!r} (min {v.min():.3g})")
    if "grade_rad" in cols:
        grade = pd.to_numeric(frame["grade_rad"], errors="coerce").to_numpy(dtype=float)
    elif "grade_pct" in cols:
        grade = np.arctan(pd.to_numeric(frame["grade_pct"], errors="coerce").to_numpy(float) / 100)
    else:
        grade = np.zeros_like(t)
    if not np.all(np.isfinite(grade)):
        raise CycleFileError(f"cycle {name!r}: the grade column has empty or non-numeric values")
    return Cycle(str(name), t, np.clip(v, 0.0, None), grade)


@dataclass(frozen=True)
class IntervalKinematics:
    """Per-interval kinematics of a trace (arrays of length n-1).

    Attributes:
        time_s: interval start times, s.
        dt_s: interval durations, s.
        speed_kmh: mean speed, km/h.
        acceleration_mps2: constant acceleration over the interval, m/s^2.
        grade_rad: mean grade, rad.
    """

    time_s: np.ndarray
    dt_s: np.ndarray
    speed_kmh: np.ndarray
    acceleration_mps2: np.ndarray
    grade_rad: np.ndarray


def interval_kinematics(time_s, speed_kmh, grade_rad=None) -> IntervalKinematics:
    """Kinematics of the intervals between consecutive samples of a speed trace (km/h, s)."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_kmh, dtype=float)
    g = np.zeros_like(t) if grade_rad is None else np.asarray(grade_rad, dtype=float)
    dt = np.diff(t)
    if np.any(dt <= 0.0):
        raise CycleFileError("time stamps must increase strictly to form intervals")
    accel = np.diff(v) / KMH_PER_MPS / dt
    return IntervalKinematics(t[:-1], dt, interval_mean(v), accel, interval_mean(g))
