"""Acceleration from speed: units (km/h in, m/s^2 out) and rate independence (1 Hz vs 10 Hz)."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.signals.derivatives import DerivativeSpecError, acceleration_mps2, derivative
from onroad.signals.resample import resample_numeric, time_base

SPECS = [
    {"method": "gradient"},
    {"method": "central_difference", "half_width": 5},
    {"method": "savgol", "window": 11, "polyorder": 2},
]


@pytest.mark.parametrize("spec", SPECS)
def test_constant_acceleration_in_mps2(spec):
    t = np.arange(0.0, 30.0, 0.1)
    v_kmh = 3.6 * 1.0 * t + 20.0  # 1 m/s^2 expressed in km/h
    a = acceleration_mps2(t, v_kmh, spec)
    assert np.allclose(a, 1.0, atol=1e-9)


@pytest.mark.parametrize("spec", SPECS)
def test_1hz_resampled_matches_native_10hz(spec):
    """The classic bug: a derivative that assumes one sample per second."""
    g = time_base(0.0, 300.0, 10.0)
    amp_kmh, period_s = 30.0, 60.0

    def speed(t):
        return 60.0 + amp_kmh * np.sin(2 * np.pi * t / period_s)

    true_a = amp_kmh / 3.6 * 2 * np.pi / period_s * np.cos(2 * np.pi * g / period_s)
    native = acceleration_mps2(g, speed(g), spec)
    t1 = np.arange(0.0, 301.0, 1.0)
    from_1hz, _ = resample_numeric(t1, speed(t1), g, 2.5)
    resampled = acceleration_mps2(g, from_1hz, {**spec, "method": "savgol", "window": 21}
                                  if spec["method"] == "savgol" else spec)
    inner = (g > 5.0) & (g < 295.0)
    assert np.max(np.abs(native[inner] - true_a[inner])) < 0.01
    # linear interpolation of 1 Hz samples has a piecewise-constant slope: the difference is
    # bounded by the speed's curvature over one second, far below the 10x of a unit bug
    assert np.max(np.abs(from_1hz[inner] - speed(g)[inner])) < 0.2
    assert np.sqrt(np.mean((resampled[inner] - native[inner]) ** 2)) < 0.03
    assert np.max(np.abs(true_a)) > 0.8  # the test has teeth: 10x errors would be ~8 m/s^2


def test_nan_runs_are_differentiated_separately():
    t = np.arange(0.0, 10.0, 0.1)
    v = 2.0 * t
    v[40:45] = np.nan
    d = derivative(t, v, {"method": "savgol", "window": 5, "polyorder": 2})
    assert np.isnan(d[40:45]).all()
    assert np.allclose(d[np.isfinite(v)], 2.0)


def test_bad_spec():
    with pytest.raises(DerivativeSpecError, match="unknown"):
        derivative(np.arange(3.0), np.arange(3.0), {"method": "spline"})
    with pytest.raises(DerivativeSpecError, match="odd"):
        derivative(np.arange(3.0), np.arange(3.0), {"method": "savgol", "window": 4})
