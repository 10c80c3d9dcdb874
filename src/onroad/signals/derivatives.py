"""Time derivatives on the time base: acceleration from vehicle speed (seed study eq. 2.10).

A derivative spec is a mapping, like the smoothing specs of :mod:`onroad.signals.filters`::

    {"method": "gradient"}                                 # numpy.gradient on the real times
    {"method": "central_difference", "half_width": 5}      # (v[i+k] - v[i-k]) / (t[i+k] - t[i-k])
    {"method": "savgol", "window": 11, "polyorder": 2}     # Savitzky-Golay derivative

Window sizes are in samples of the series given (10 Hz in the primary table); the derivative
always uses the real sample times (never an assumed 1 s step). NaN samples split the series
into runs that are differentiated separately, so no value leaks across a gap.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.signal import savgol_filter

from onroad.physics.units import KMH_PER_MPS
from onroad.signals.segments import runs

DERIVATIVE_METHODS = ("gradient", "central_difference", "savgol")


class DerivativeSpecError(ValueError):
    """A derivative spec that cannot be applied (unknown method, bad window, ...)."""


def normalise_derivative_spec(spec: Mapping[str, Any] | None) -> dict[str, Any]:
    """Validate a derivative spec (default ``gradient``)."""
    spec = dict(spec or {"method": "gradient"})
    method = spec.get("method")
    if method not in DERIVATIVE_METHODS:
        raise DerivativeSpecError(
            f"derivative method {method!r} is unknown; use one of {DERIVATIVE_METHODS}"
        )
    if method == "central_difference":
        k = spec.setdefault("half_width", 1)
        if not isinstance(k, (int, np.integer)) or k < 1:
            raise DerivativeSpecError(f"central_difference needs an integer half_width >= 1, got {k!r}")
    if method == "savgol":
        w, p = spec.get("window"), spec.get("polyorder", 2)
        spec["polyorder"] = p
        if not isinstance(w, (int, np.integer)) or not isinstance(p, (int, np.integer)):
            raise DerivativeSpecError(f"savgol needs integer window and polyorder, got {w!r}, {p!r}")
        if w % 2 == 0 or w < 3:
            raise DerivativeSpecError(f"savgol window must be odd and >= 3 samples, got {w}")
        if not 1 <= p < w:
            raise DerivativeSpecError(f"savgol polyorder must be in [1, window), got {p}")
    return spec


def _run_derivative(t: np.ndarray, v: np.ndarray, spec: dict[str, Any]) -> np.ndarray:
    n = v.size
    if n < 2:
        return np.full(n, np.nan)
    method = spec["method"]
    if method == "savgol" and n >= spec["window"]:
        dt = np.diff(t)
        step = float(np.median(dt))
        if np.max(np.abs(dt - step)) <= 0.01 * step:
            return savgol_filter(v, spec["window"], spec["polyorder"], deriv=1, delta=step,
                                 mode="interp")
    if method == "central_difference":
        k = int(spec["half_width"])
        if n > 2 * k:
            out = np.gradient(v, t)
            out[k:-k] = (v[2 * k :] - v[: -2 * k]) / (t[2 * k :] - t[: -2 * k])
            return out
    return np.gradient(v, t)


def derivative(time_s: np.ndarray, values: np.ndarray, spec: Mapping[str, Any] | None) -> np.ndarray:
    """d(values)/dt per second on the samples' real times, run by run between NaNs.

    Args:
        time_s: strictly increasing times, s.
        values: the series (any unit X); NaN marks missing samples.
        spec: derivative spec (module docstring).

    Returns:
        X per second, NaN where ``values`` is NaN.
    """
    spec = normalise_derivative_spec(spec)
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.shape != v.shape:
        raise ValueError(f"time has {t.shape} samples, values have {v.shape}")
    out = np.full(v.shape, np.nan)
    for a, b in runs(np.isfinite(v) & np.isfinite(t)):
        out[a:b] = _run_derivative(t[a:b], v[a:b], spec)
    return out


def acceleration_mps2(
    time_s: np.ndarray, speed_kmh: np.ndarray, spec: Mapping[str, Any] | None
) -> np.ndarray:
    """Longitudinal acceleration in m/s^2 from a speed in km/h sampled at ``time_s`` (s)."""
    return derivative(time_s, np.asarray(speed_kmh, dtype=float) / KMH_PER_MPS, spec)
