"""Curves the steering-angle limit does not see (drives without an angle, and motorway curves
within the angle): the GNSS track's lateral acceleration."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad import project_config
from onroad.rlc.data import RoadLoadParameterError
from onroad.rlc.path_curvature import (
    EARTH_RADIUS_M,
    lateral_acceleration_mps2,
    local_xy_m,
    track_curvature_per_m,
)
from onroad.rlc.selection import base_masks, lateral_mask

LAT0, LON0 = 48.7, 11.4
PARAMS = {"max_steering_angle_deg": 1.0, "max_excursion_s": 1.0,
          "max_lateral_acceleration_mps2": 0.3, "curvature_window_m": 100.0}


def _to_lat_lon(east_m, north_m):
    lat = LAT0 + np.degrees(np.asarray(north_m) / EARTH_RADIUS_M)
    lon = LON0 + np.degrees(np.asarray(east_m) / (EARTH_RADIUS_M * np.cos(np.radians(LAT0))))
    return lat, lon


def road(speed_kmh=120.0, radius_m=1000.0, rate_hz=10.0):
    """1.5 km straight north, a 90 deg right-hand arc of ``radius_m``, 1.5 km straight east,
    driven at ``speed_kmh``: positions every 1/rate_hz s, and which samples are on the arc."""
    step = speed_kmh / 3.6 / rate_hz
    arc_len = 0.5 * np.pi * radius_m
    s = np.arange(0.0, 3000.0 + arc_len, step)
    east, north = np.zeros_like(s), np.zeros_like(s)
    first, arc = s <= 1500.0, (s > 1500.0) & (s <= 1500.0 + arc_len)
    north[first] = s[first]
    phi = (s[arc] - 1500.0) / radius_m
    east[arc], north[arc] = radius_m * (1 - np.cos(phi)), 1500.0 + radius_m * np.sin(phi)
    last = s > 1500.0 + arc_len
    east[last], north[last] = radius_m + (s[last] - 1500.0 - arc_len), 1500.0 + radius_m
    return east, north, arc, s


def drive_table(name, steering_deg, with_positions=True, speed_kmh=120.0):
    east, north, arc, s = road(speed_kmh)
    lat, lon = _to_lat_lon(east, north)
    n = s.size
    return pd.DataFrame({
        "drive": name, "time_s": np.arange(n) / 10.0, "vehicle_speed_kmh": speed_kmh,
        "latitude_deg": lat if with_positions else np.nan,
        "longitude_deg": lon if with_positions else np.nan,
        "steering_angle_centred_deg": steering_deg, "brake": False,
    }), arc


def test_the_track_curvature_is_the_inverse_radius():
    east, north, arc, s = road(radius_m=800.0)
    kappa = track_curvature_per_m(east, north, 100.0)
    inner = arc & (s > 1500.0 + 60.0) & (s < 1500.0 + 0.5 * np.pi * 800.0 - 60.0)
    assert np.nanmedian(kappa[inner]) == pytest.approx(1 / 800.0, rel=0.01)
    straight = (s > 100.0) & (s < 1400.0)
    assert np.nanmax(kappa[straight]) < 1e-6
    assert np.isnan(kappa[s < 49.0]).all()  # within half a window of the track's start
    # lat/lon round trip of the local frame
    lat, lon = _to_lat_lon(east, north)
    x, y = local_xy_m(lat, lon)
    assert np.allclose(x, east, atol=0.01) and np.allclose(y, north, atol=0.01)


def test_a_curve_is_left_out_on_a_drive_without_steering_only():
    """120 km/h through a 1 km radius is 1.1 m/s^2 (about 20 N of cornering drag on 2.5 t):
    left out where no steering angle is logged; kept on the drive that logs a (straight-ahead,
    in-limit) angle, whose own filter decides; a drive with neither angle nor positions is kept
    and named."""
    a, arc = drive_table("drive_a", np.nan)
    b, _ = drive_table("drive_b", 0.0)
    c, _ = drive_table("drive_c", np.nan, with_positions=False)
    primary = pd.concat([a, b, c], ignore_index=True)
    a_lat = lateral_acceleration_mps2(primary, 100.0)
    on_arc = np.concatenate([arc, np.zeros(len(b) + len(c), bool)])
    inner_arc = on_arc & (a_lat > 0.9 * (120 / 3.6) ** 2 / 1000.0)
    assert inner_arc.sum() > 300
    ok, note = lateral_mask(primary, PARAMS, 10.0)
    in_a = primary["drive"].eq("drive_a").to_numpy()
    assert not ok[inner_arc].any()
    assert ok[in_a & ~on_arc].mean() > 0.95  # the straights stay (the window reaches 50 m in)
    assert ok[~in_a].all()
    assert "on 1 drive(s)" in note and "drive_c" in note
    steps = [name for name, _, _ in base_masks(primary, PARAMS, "select_coast_segments")]
    assert steps[:2] == ["steering_within_limit", "lateral_acceleration_within_limit"]


def test_no_step_without_a_limit_or_when_every_drive_logs_the_angle():
    a, _ = drive_table("drive_a", np.nan)
    b, _ = drive_table("drive_b", 0.0)
    assert lateral_mask(a, {**PARAMS, "max_lateral_acceleration_mps2": None}, 10.0) is None
    assert lateral_mask(b, PARAMS, 10.0) is None
    steps = [name for name, _, _ in base_masks(b, PARAMS, "select_coast_segments")]
    assert "lateral_acceleration_within_limit" not in steps


def test_a_track_too_noisy_for_its_curvature_is_not_used():
    """A consumer GNSS fix scattering by 1.5 m reads ~1 m/s^2 of lateral acceleration on a
    straight at 120 km/h: that drive is named and left unfiltered instead of losing its
    straights; the smooth (INS-blended) track of the other drive is still filtered."""
    rng = np.random.default_rng(3)
    a, arc = drive_table("drive_a", np.nan)
    noisy, _ = drive_table("drive_n", np.nan)
    east, north, _, _ = road()
    lat, lon = _to_lat_lon(east + rng.normal(0, 1.5, east.size), north + rng.normal(0, 1.5, east.size))
    noisy["latitude_deg"], noisy["longitude_deg"] = lat, lon
    primary = pd.concat([a, noisy], ignore_index=True)
    ok, note = lateral_mask(primary, PARAMS, 10.0)
    in_n = primary["drive"].eq("drive_n").to_numpy()
    assert ok[in_n].all()
    assert not ok[~in_n][arc & (np.arange(arc.size) > 0)].all()
    assert "too noisy" in note and "drive_n" in note and "on 1 drive(s)" in note


def test_the_constant_speed_default_leaves_out_a_motorway_curve_the_steering_limit_keeps():
    """120 km/h through a 1 km radius needs only ~2 deg of steering wheel, well inside the
    constant-speed method's 10 deg limit, yet it is 1.1 m/s^2 of lateral acceleration (~20 N of
    cornering drag on 2.5 t). The project's constant-speed selection applies the GNSS track's
    limit to drives that log an angle too, and leaves the arc out; with
    ``lateral_acceleration_drives: without_steering`` (the coastdown's scope) it is kept."""
    params = project_config.project_parameters()["rlc_constant_speed"]["defaults"][
        "select_constant_speed_segments"]
    assert params["lateral_acceleration_drives"] == "all"
    primary, arc = drive_table("drive_a", 2.0)
    a_lat = lateral_acceleration_mps2(primary, float(params["curvature_window_m"]))
    inner_arc = arc & (a_lat > 0.9 * (120 / 3.6) ** 2 / 1000.0)
    assert inner_arc.sum() > 300
    steps = {name: mask for name, mask, _ in
             base_masks(primary, params, "select_constant_speed_segments")}
    assert steps["steering_within_limit"][inner_arc].all()  # 2 deg < 10 deg
    ok, note = lateral_mask(primary, params, 10.0)
    assert not ok[inner_arc].any()
    assert ok[~arc].mean() > 0.95
    assert "every drive with positions" in note and "on 1 drive(s)" in note
    assert lateral_mask(primary, {**params, "lateral_acceleration_drives": "without_steering"},
                        10.0) is None


def test_an_unknown_lateral_scope_names_the_key():
    primary, _ = drive_table("drive_a", 0.0)
    with pytest.raises(RoadLoadParameterError, match="lateral_acceleration_drives"):
        lateral_mask(primary, {**PARAMS, "lateral_acceleration_drives": "curves"}, 10.0)
