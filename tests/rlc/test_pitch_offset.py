"""The IMU pitch bias from the altitude profile the pitch implies (onroad.physics.pitch_offset)
and its use in drive_grades: a known bias and body-pitch gain are recovered where the road's
grade changes within the altitude window, a drive with too little road falls back to the
altitude grade with a note, and a bad setting names the parameter."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad.physics.pitch import PitchCorrectionError, drive_grades
from onroad.physics.pitch_offset import fit_pitch_offset_to_altitude

BIAS_DEG = 0.5
GAIN_DEG_PER_MPS2 = 0.1
M_KG = 2500.0
N_PER_DEG = M_KG * 9.81 * np.pi / 180.0  # climbing force of 1 deg of grade error, ~430 N


def _coasts(seed: int, road: str, n_segments: int = 3, duration_s: float = 20.0) -> pd.DataFrame:
    """Short coasts (40 -> 25 km/h in ``duration_s``, 10 Hz) of one drive on a hilly road:
    ``wave`` (grade 2 % +- 1.5 % over 150 m of road) or ``ramp`` (1 % -> 4 % along each coast).
    The pitch reads grade + bias + body pitch (gain x deceleration) + 0.04 deg noise, the
    altitude the road + 0.3 m noise."""
    rng = np.random.default_rng(seed)
    frames, x0, t0 = [], 0.0, 0.0
    for j in range(n_segments):
        t = np.arange(0.0, duration_s, 0.1)
        v = 40.0 - 15.0 * t / duration_s
        a = np.full(t.size, -15.0 / 3.6 / duration_s)
        x = x0 + np.concatenate(([0.0], np.cumsum(np.diff(t) * 0.5 * (v[1:] + v[:-1]) / 3.6)))
        if road == "wave":
            g = 0.02 + 0.015 * np.sin(2 * np.pi * x / 150.0)
        else:
            g = 0.01 + 0.03 * (x - x0) / (x[-1] - x0)
        h = 100.0 + 5.0 * j + np.concatenate(
            ([0.0], np.cumsum(np.diff(x) * 0.5 * (np.tan(g[1:]) + np.tan(g[:-1])))))
        frames.append(pd.DataFrame({
            "drive": "drive_001", "segment": j, "time_s": t0 + t, "speed_gnss_kmh": v,
            "speed_can_kmh": v, "acceleration_mps2": a, "true_grade_rad": g,
            "pitch_deg": np.degrees(g) + BIAS_DEG + GAIN_DEG_PER_MPS2 * a
            + rng.normal(0.0, 0.04, t.size),
            "altitude_m": h + rng.normal(0.0, 0.3, t.size)}))
        x0, t0 = x[-1] + 500.0, t0 + duration_s + 60.0
    return pd.concat(frames, ignore_index=True)


def _grade_error_deg(samples: pd.DataFrame, fit: str) -> float:
    grade, sources, _ = drive_grades(samples, {"pitch_bias_fit": fit}, "correct_pitch")
    assert sources == {"drive_001": "imu_pitch"}
    return float(np.degrees(grade - samples["true_grade_rad"]).mean())


@pytest.mark.parametrize("road", ["wave", "ramp"])
def test_the_altitude_profile_finds_the_bias_of_short_coasts_on_a_hilly_road(road):
    """Three 20 s coasts (~180 m each, shorter than the 200 m altitude window) on a road whose
    grade changes within the window: the profile's grade is within 0.015 deg (~6 N on 2.5 t)
    of the truth on every seed; the former slope comparison is off by more than 0.05 deg
    (~20 N) on at least one."""
    profile = [_grade_error_deg(_coasts(seed, road), "altitude_profile") for seed in range(4)]
    window = [_grade_error_deg(_coasts(seed, road), "grade_window") for seed in range(4)]
    assert max(abs(e) for e in profile) < 0.015, profile
    assert max(abs(e) for e in window) > 0.05, window
    assert max(abs(e) for e in profile) * N_PER_DEG < 7.0


def test_the_profile_recovers_the_body_pitch_gain_where_the_acceleration_varies():
    """One drive of 600 s accelerating and braking (+-1 m/s^2) on a rolling road: with the gain
    the fit recovers bias 0.5 deg and gain 0.1 deg/(m/s^2) within 0.02 each."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 600.0, 0.1)
    a = 1.0 * np.sin(2 * np.pi * t / 40.0)
    v = 60.0 + 3.6 * np.concatenate(([0.0], np.cumsum(np.diff(t) * 0.5 * (a[1:] + a[:-1]))))
    x = np.concatenate(([0.0], np.cumsum(np.diff(t) * 0.5 * (v[1:] + v[:-1]) / 3.6)))
    g = 0.03 * np.sin(2 * np.pi * x / 700.0)
    h = np.concatenate(([0.0], np.cumsum(np.diff(x) * 0.5 * (np.tan(g[1:]) + np.tan(g[:-1])))))
    pitch = np.degrees(g) + BIAS_DEG + GAIN_DEG_PER_MPS2 * a + rng.normal(0, 0.04, t.size)
    fit = fit_pitch_offset_to_altitude(t, v, pitch, h + rng.normal(0, 0.3, t.size), a,
                                       np.zeros(t.size), with_gain=True)
    assert fit is not None
    assert fit.bias_deg == pytest.approx(BIAS_DEG, abs=0.02)
    assert fit.gain_deg_per_mps2 == pytest.approx(GAIN_DEG_PER_MPS2, abs=0.02)
    assert fit.road_m == pytest.approx(x[-1], rel=1e-6)


def test_a_drive_with_too_little_road_takes_its_grade_from_the_altitude_and_says_so():
    """One 5 s coast (~45 m) is less than pitch_bias_min_road_m: no bias is fitted (None), and
    drive_grades uses the GNSS-altitude grade for the drive, with a note naming the drive and
    the parameter, rather than the biased pitch."""
    s = _coasts(0, "wave", n_segments=1, duration_s=5.0)
    t, v = s["time_s"].to_numpy(), s["speed_gnss_kmh"].to_numpy()
    assert fit_pitch_offset_to_altitude(t, v, s["pitch_deg"].to_numpy(), s["altitude_m"].to_numpy(),
                                        s["acceleration_mps2"].to_numpy(), s["segment"].to_numpy(),
                                        min_road_m=200.0) is None
    grade, sources, notes = drive_grades(s, {}, "correct_pitch")
    assert sources == {"drive_001": "gnss_altitude"}
    note = " ".join(notes)
    assert "drive_001" in note and "pitch_bias_min_road_m" in note
    # the pitch's 0.5 deg bias is not in the grade
    assert abs(np.degrees(grade - s["true_grade_rad"]).mean()) < 0.4


def test_an_unknown_bias_fit_names_the_parameter():
    with pytest.raises(PitchCorrectionError, match="pitch_bias_fit"):
        drive_grades(_coasts(0, "wave"), {"pitch_bias_fit": "window"}, "choose_speed_signal")
    with pytest.raises(PitchCorrectionError, match="pitch_bias_min_road_m"):
        drive_grades(_coasts(0, "wave"), {"pitch_bias_min_road_m": 0}, "choose_speed_signal")
