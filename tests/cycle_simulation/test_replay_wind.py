"""The replayed drive's own wind (onroad.simulation.replay_wind): units, directions, and the
replay recovering a windy drive's energy."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from .cs_synthetic import estimated_parameters, make_vehicle, runs, synthetic_primary
from onroad.pipelines.cycle_simulation.nodes import replay_drives
from onroad.simulation.replay_wind import interval_wind, track_heading_deg

F2 = 0.028  # N/(km/h)^2


def _straight(bearing_deg: float, n: int = 400, step_m: float = 2.5) -> pd.DataFrame:
    """A straight track at ``bearing_deg`` sampled every ``step_m`` of road (10 Hz, 90 km/h)."""
    s = np.arange(n) * step_m
    b = np.radians(bearing_deg)
    north, east = s * np.cos(b), s * np.sin(b)
    lat = 48.0 + np.degrees(north / 6_371_000.0)
    lon = 11.0 + np.degrees(east / (6_371_000.0 * np.cos(np.radians(48.0))))
    return pd.DataFrame({"latitude_deg": lat, "longitude_deg": lon, "distance_m": s})


def _wind_at_100(d: pd.DataFrame, station: dict | None, opts: dict):
    """The wind of ``interval_wind`` on track ``d`` driven at 100 km/h, and that speed."""
    start = np.arange(len(d) - 1)
    v = np.full(start.size, 100.0)
    return interval_wind(d, start, v, d["distance_m"].to_numpy(), station, opts), v


def test_a_headwind_adds_the_drag_of_the_faster_air_in_km_per_h():
    """u = 5 m/s against a car at 100 km/h: f2·((100 + 18)² − 100²) = 109.9 N (a km/h / m/s
    mix-up would give 0.3 N or 1.4 kN)."""
    wind, v = _wind_at_100(_straight(0.0), {"wind_speed_mps": 5.0, "wind_from_deg": 0.0},
                           {"source": "drives_yml", "yaw_drag_per_rad2": 3.0})
    assert wind.source == "drives_yml"
    inner = slice(20, -20)  # ends: the heading window is cut short
    np.testing.assert_allclose(wind.drag_change_n(F2, v)[inner], F2 * (118.0**2 - 100.0**2))


def test_tailwind_and_crosswind_follow_the_track_heading():
    station = {"wind_speed_mps": 5.0, "wind_from_deg": 0.0}
    opts = {"source": "drives_yml", "yaw_drag_per_rad2": 3.0}
    tail, v = _wind_at_100(_straight(180.0), station, opts)
    assert tail.headwind_mps[200] == pytest.approx(-5.0, abs=1e-6)
    assert tail.drag_change_n(F2, v)[200] == pytest.approx(F2 * (82.0**2 - 100.0**2))
    d_east = _straight(90.0)
    cross, _ = _wind_at_100(d_east, station, opts)
    assert cross.headwind_mps[200] == pytest.approx(0.0, abs=1e-6)
    # crosswind drag rise 3.6² f2 (k + 1/2) c², constant in speed
    assert cross.drag_change_n(F2, v)[200] == pytest.approx(12.96 * F2 * 3.5 * 25.0)
    heading = track_heading_deg(d_east["latitude_deg"], d_east["longitude_deg"],
                                d_east["distance_m"], 50.0)
    assert heading[200] == pytest.approx(90.0, abs=1e-3)


def test_without_positions_the_station_wind_counts_at_its_expectation():
    d = _straight(0.0).assign(latitude_deg=np.nan, longitude_deg=np.nan)
    wind, v = _wind_at_100(d, {"wind_speed_mps": 4.0, "wind_from_deg": 200.0},
                           {"source": "auto", "yaw_drag_per_rad2": 3.0})
    assert wind.source == "drives_yml, road direction unknown"
    # E[u] = 0, E[u²] = E[c²] = w²/2 = 8 (m/s)²
    np.testing.assert_allclose(wind.drag_change_n(F2, v), 12.96 * F2 * (8.0 + 3.5 * 8.0))
    calm, _ = _wind_at_100(d, None, {"source": "auto"})
    assert calm.source == "none" and not calm.drag_change_n(F2, v).any()
    with pytest.raises(ValueError, match="replay.wind.source"):
        _wind_at_100(d, None, {"source": "lidar"})


def test_replay_of_windy_drives_recovers_their_energy_with_the_drives_yml_wind(
        simulation_params, replay_params):
    """Three northbound drives into a 5 m/s north wind: replayed calm they come out several
    per cent short; with drives.yml's wind projected on their GNSS track within 1 %."""
    primary = synthetic_primary(3, headwind_mps=5.0)
    meta = {f"drive_{i:03d}": {"wind_speed_mps": 5.0, "wind_from_deg": 0.0} for i in range(3)}
    est = estimated_parameters()

    def errors(source: str) -> pd.Series:
        replay = {**replay_params, "wind": {"source": source, "yaw_drag_per_rad2": 3.0}}
        details = replay_drives(primary, make_vehicle(2), est, runs(est), simulation_params,
                                replay, drives_meta=meta)[1]
        return details.set_index("drive")

    calm, windy = errors("none"), errors("drives_yml")
    assert (calm["error_pct"] < -3.0).all(), calm["error_pct"].to_dict()
    assert windy["error_pct"].abs().max() < 1.0, windy["error_pct"].to_dict()
    assert (windy["wind_source"] == "drives_yml").all()
    assert (windy["wind_drag_kwh"] > 0).all() and (calm["wind_drag_kwh"] == 0).all()
