"""Where a sample sits in the operating plane: the logged torque's noise is in its loss power
too (errors in variables), so the map places it by its neighbours in time."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad.physics.units import RPM_PER_RADPS
from onroad.pipelines.efficiency_map.grid import build_high_fidelity_grid, efficiency_from_loss
from onroad.pipelines.efficiency_map.nodes import normalise_operating_points
from onroad.pipelines.efficiency_map.positions import neighbour_positions
from onroad.pipelines.efficiency_map.state import EfficiencyMapError, MapState

GRID = {"speed_step_rpm": 250.0, "torque_step_nm": 5.0, "speed_range_rpm": None,
        "torque_range_nm": None, "min_samples_per_cell": 5, "plane_min_spread_steps": 0.15,
        "max_efficiency_se": None, "node_estimate": "loss"}
VEHICLE = {"max_motor_speed_rpm": 16000.0, "max_motor_torque_nm": 350.0}
TORQUE_NOISE_NM = 0.5  # a CAN torque estimate's sample-to-sample scatter


def loss_w(speed_rpm, torque_nm):
    """Motor + inverter loss, W: standby, speed losses, a torque-proportional part."""
    return 300.0 + 0.08 * np.asarray(speed_rpm) + 6.0 * np.abs(np.asarray(torque_nm))


def cruise_samples(seed: int = 0) -> pd.DataFrame:
    """Motorway cruising at ~8000 1/min: the torque wanders slowly between 5 and 15 N m (10 Hz,
    eight segments of 3 min); the battery power is exact, the logged torque has sensor noise,
    and the loss power is computed from the logged torque as the chain does."""
    rng = np.random.default_rng(seed)
    parts = []
    for k in range(8):
        t = np.arange(0.0, 180.0, 0.1)
        torque = 10.0 + 5.0 * np.sin(2 * np.pi * t / rng.uniform(25.0, 40.0) + rng.uniform(0, 6))
        speed = 8000.0 + 200.0 * np.sin(2 * np.pi * t / 90.0 + k)
        p_el = torque * speed / RPM_PER_RADPS + loss_w(speed, torque)
        logged = torque + rng.normal(0.0, TORQUE_NOISE_NM, t.size)
        m = logged * speed / RPM_PER_RADPS
        parts.append(pd.DataFrame({
            "segment": k, "time_s": 1000.0 * k + t, "motor_speed_rpm": speed,
            "motor_torque_nm": logged, "loss_power_w": p_el - m, "efficiency": m / p_el,
            "efficiency_smoothed": m / p_el}))
    return pd.concat(parts, ignore_index=True)


def node_errors_pct_points(positions: str) -> pd.Series:
    state = MapState(1, "motoring", cruise_samples())
    placed = normalise_operating_points(state, {"scale": "vehicle", "positions": positions,
                                                "position_lag_samples": 2}, VEHICLE)
    grid = build_high_fidelity_grid(placed, GRID).grid
    true = efficiency_from_loss(grid.motor_speed_rpm, grid.motor_torque_nm,
                                loss_w(grid.motor_speed_rpm, grid.motor_torque_nm), "motoring")
    return pd.Series(100.0 * (grid.efficiency.to_numpy() - true),
                     index=pd.MultiIndex.from_frame(grid[["motor_speed_rpm", "motor_torque_nm"]]))


def test_torque_noise_biases_the_low_torque_edge_unless_samples_are_placed_by_neighbours():
    """0.5 N m of torque noise at 838 rad/s: within a 5 N m cell the logged loss falls by
    ~100 W per N m of logged torque where the true loss rises by 6. The plane carries that to the
    5 N m edge nodes (efficiency ~0.81) ~2.4 points low and the 15 N m ones ~1 point high. Placed
    by the samples 0.2 s before and after, whose noise is independent of the sample's own, the
    nodes are within 0.8 points (0.2 on average)."""
    by_sample = node_errors_pct_points("sample")
    by_neighbours = node_errors_pct_points("neighbours")
    low_edge = by_sample.xs(5.0, level="motor_torque_nm")
    high_edge = by_sample.xs(15.0, level="motor_torque_nm")
    assert len(low_edge) >= 3 and low_edge.max() < -1.5   # the loss extrapolated upwards
    assert high_edge.min() > 0.5                          # ... and downwards at the other edge
    assert by_neighbours.abs().max() < 0.8
    assert by_neighbours.abs().mean() < 0.3 * by_sample.abs().mean()


def test_neighbours_stay_in_their_segment_and_skip_gaps():
    s = pd.DataFrame({"segment": [0, 0, 0, 0, 0, 1, 1, 1],
                      "time_s": [0.0, 0.1, 0.2, 0.3, 0.9, 5.0, 5.1, 5.2],
                      "motor_torque_nm": [1.0, 2.0, 3.0, 4.0, 9.0, 20.0, 21.0, 22.0]})
    pos = neighbour_positions(s, ("motor_torque_nm",), 1)["motor_torque_nm"]
    # first sample: only the one after it; a sample between two: their mean; 0.3 s: its only
    # neighbour in time is 0.2 s (0.9 s is a gap); 0.9 s: none (own value); a new segment
    # does not look back into the previous one
    assert pos.tolist() == pytest.approx([2.0, 2.0, 3.0, 3.0, 9.0, 21.0, 21.0, 21.0])


def test_a_bad_position_setting_is_named():
    state = MapState(1, "motoring", cruise_samples().head(50))
    with pytest.raises(EfficiencyMapError, match="positions must be one of"):
        normalise_operating_points(state, {"scale": "vehicle", "positions": "logged"}, VEHICLE)
    with pytest.raises(EfficiencyMapError, match="position_lag_samples must be an integer >= 1"):
        normalise_operating_points(state, {"scale": "vehicle", "positions": "neighbours",
                                           "position_lag_samples": 0}, VEHICLE)
