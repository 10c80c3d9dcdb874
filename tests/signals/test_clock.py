"""Clock offset by cross-correlation: sub-sample accuracy and refusal on poor data."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.signals.clock import estimate_clock_offset

T0_UNIX_S = 1.7e9


def _drive(seed: int, duration_s: float = 900.0):
    """A speed profile (km/h) of accelerations, cruises and stops, on a fine 100 Hz truth grid."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, 0.01)
    accel = np.zeros_like(t)
    k = 0
    while k < t.size:
        n = int(rng.uniform(3, 25) / 0.01)
        accel[k : k + n] = rng.choice([-1.5, -0.5, 0.0, 0.0, 0.6, 1.2])
        k += n
    v = np.zeros_like(t)
    for j in range(1, t.size):  # integrate with limits 0..140 km/h
        v[j] = min(max(v[j - 1] + accel[j] * 3.6 * 0.01, 0.0), 140.0)
    return t, v


def _sensors(t, v, offset_s, seed):
    rng = np.random.default_rng(seed + 100)
    # CAN: 10 Hz with jitter, +1 % rolling-radius bias, 0.01 km/h quantisation
    tc = np.arange(0.0, t[-1], 0.1) + rng.uniform(-0.004, 0.004, int(np.ceil(t[-1] / 0.1)))
    vc = np.round(np.interp(tc, t, v) * 1.01 / 0.01) * 0.01
    # IMU: 100 Hz on its own clock, GNSS speed noise 0.15 km/h, starts 2 s later
    ti = t[t > 2.0]
    vi = np.interp(ti, t, v) + rng.normal(0.0, 0.15, ti.size)
    return T0_UNIX_S + tc, vc, T0_UNIX_S + ti + offset_s, vi


@pytest.mark.parametrize(("offset_s", "seed"), [(3.217, 0), (-4.561, 1), (0.043, 2), (7.9, 3)])
def test_offset_recovered_sub_sample(offset_s, seed):
    t, v = _drive(seed)
    tc, vc, ti, vi = _sensors(t, v, offset_s, seed)
    res = estimate_clock_offset(tc, vc, ti, vi, max_offset_s=10.0, grid_step_s=0.05)
    assert res.ok, res.reason
    assert res.offset_s == pytest.approx(offset_s, abs=0.02)
    assert res.correlation > 0.99


def test_standstill_drive_is_refused():
    rng = np.random.default_rng(0)
    tc = T0_UNIX_S + np.arange(0.0, 600.0, 0.1)
    ti = T0_UNIX_S + 2.0 + np.arange(0.0, 600.0, 0.01)
    res = estimate_clock_offset(tc, np.zeros(tc.size), ti, rng.normal(0.0, 0.1, ti.size))
    assert not res.ok and "standstill" in res.reason


def test_unrelated_drive_is_refused():
    t, v = _drive(5)
    t2, v2 = _drive(6)
    tc, vc, _, _ = _sensors(t, v, 0.0, 5)
    _, _, ti, vi = _sensors(t2, v2, 1.0, 6)
    res = estimate_clock_offset(tc, vc, ti, vi, min_correlation=0.9)
    assert not res.ok
    assert "poorly" in res.reason or "edge" in res.reason


def test_offset_outside_window_is_refused_not_guessed():
    t, v = _drive(7)
    tc, vc, ti, vi = _sensors(t, v, 25.0, 7)
    res = estimate_clock_offset(tc, vc, ti, vi, max_offset_s=10.0)
    assert not res.ok
    wide = estimate_clock_offset(tc, vc, ti, vi, max_offset_s=30.0, grid_step_s=0.05)
    assert wide.ok and wide.offset_s == pytest.approx(25.0, abs=0.02)


def test_known_can_speed_latency_is_not_taken_for_clock_offset():
    """CAN speed that lags the motion by 30 ms shifts the signal lag, not the clock offset."""
    t, v = _drive(11)
    tc, vc, ti, vi = _sensors(t, v, 2.5, 11)
    vc_late = np.interp(tc - T0_UNIX_S - 0.03, t, v)
    raw = estimate_clock_offset(tc, vc_late, ti, vi, grid_step_s=0.05)
    comp = estimate_clock_offset(tc, vc_late, ti, vi, grid_step_s=0.05, can_speed_latency_s=0.03)
    assert raw.offset_s == pytest.approx(2.5 - 0.03, abs=0.005)
    assert comp.offset_s == pytest.approx(2.5, abs=0.005)
    assert comp.correlation == pytest.approx(raw.correlation)
