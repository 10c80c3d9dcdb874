"""The efficiency-map chain recovers a known drivetrain efficiency (synthetic campaign)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import synthetic as syn

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.pipelines.efficiency_map.evaluation import (
    compare_points,
    compare_with_reference,
    comparison_metrics,
    coverage_map,
)
from onroad.pipelines.efficiency_map.nodes import CHAIN, compute_efficiency, sweep_loss
from onroad.pipelines.efficiency_map.grid import build_high_fidelity_grid
from onroad.pipelines.efficiency_map.state import MAP_COLUMNS, EfficiencyMapError, MapState

NO_RECORD = {"power_calibration": None}  # no campaign record: each case estimates its own

CASES = ["gear1_motoring", "gear2_motoring", "gear1_regen", "gear2_regen"]


@pytest.fixture(scope="module")
def models(synthetic_primary, em_params):
    primary, vehicle, _ = synthetic_primary
    return {c: CHAIN.run(primary, em_params[c], NO_RECORD | {"vehicle": vehicle}) for c in CASES}


def _truth_errors(state: MapState, params):
    lab = syn.lab_grid(state.gear, 2, state.direction)
    pts = compare_points(state, lab, params)
    truth = syn.true_efficiency(
        state.gear, pts.motor_speed_rpm, pts.motor_torque_nm, state.direction
    )
    return pts, 100.0 * (pts.efficiency_drive.to_numpy() - truth)


@pytest.mark.parametrize("case", CASES)
def test_recovers_truth_at_lab_points(models, em_params, case):
    state = models[case]
    pts, err = _truth_errors(state, em_params[case]["compare_with_reference"])
    assert len(pts) >= 40  # a real comparison, not two points
    mae, rmse = np.mean(np.abs(err)), np.sqrt(np.mean(err**2))
    if state.direction == "motoring":
        assert mae <= 1.5 and rmse <= 2.5, (mae, rmse)
    else:
        assert mae <= 2.5, mae


@pytest.mark.parametrize("case", CASES)
def test_map_table_follows_contract_and_lookup_matches_truth(models, case):
    state = models[case]
    grid = state.grid
    assert list(grid.columns) == list(MAP_COLUMNS)
    assert grid["efficiency"].between(0.0, 1.0).all()
    assert (grid["n_samples"] >= 5).all()  # covered cells only
    sign = 1 if state.direction == "motoring" else -1
    assert (sign * grid["motor_torque_nm"] > 0).all()  # regen map carries negative torques
    lut = EfficiencyLookup.from_table(grid)
    assert lut.direction == state.direction
    # at the nodes the lookup is inside and matches the truth
    s, t = grid.motor_speed_rpm.to_numpy(), grid.motor_torque_nm.to_numpy()
    eta, outside = lut.efficiency(s, t)
    assert not outside.any()
    away = np.abs(t) > 20  # away from the steep low-torque edge
    truth = syn.true_efficiency(state.gear, s, t, state.direction)
    tol = 0.01 if state.direction == "motoring" else 0.02  # regen target: 2.5 points MAE
    assert np.median(np.abs(eta[away] - truth[away])) < tol
    # between nodes (bilinear where the four nodes are covered)
    rng = np.random.default_rng(0)
    s2, t2 = s + rng.uniform(-125, 125, s.size), t + rng.uniform(-2.5, 2.5, s.size)
    eta2, outside2 = lut.efficiency(s2, t2)
    ok = ~outside2 & (np.abs(t2) > 20)
    assert ok.sum() > 0.1 * s.size
    truth2 = syn.true_efficiency(state.gear, s2, t2, state.direction)
    assert np.median(np.abs(eta2[ok] - truth2[ok])) < tol


def test_map_covers_only_the_data(models, synthetic_primary):
    state = models["gear1_motoring"]
    s = state.samples
    g = state.grid
    assert g.motor_speed_rpm.min() >= s.motor_speed_rpm.min() - 250
    assert g.motor_speed_rpm.max() <= s.motor_speed_rpm.max() + 250
    assert g.motor_torque_nm.max() <= s.motor_torque_nm.max() + 5


def test_efficiency_formula_and_units():
    # 100 N m at 3000 1/min = 31.4 kW mechanical; U*I - P_aux = 800 V * 42 A - 600 W = 33 kW
    s = pd.DataFrame({"motor_torque_nm": [100.0, -100.0], "motor_speed_rpm": [3000.0, 3000.0],
                      "battery_voltage_v": [800.0, 800.0], "battery_current_a": [42.0, -36.0],
                      "aux_power_w": [600.0, 600.0], "segment": [0, 1]})
    p_mech = 100.0 * 3000.0 * 2 * np.pi / 60
    out = compute_efficiency(MapState(1, "motoring", s.iloc[:1]), {}).samples
    assert out.efficiency[0] == pytest.approx(p_mech / 33_000.0)
    out = compute_efficiency(MapState(1, "regen", s.iloc[1:]), {}).samples
    assert out.efficiency.iloc[0] == pytest.approx((-28_800 - 600.0) / -p_mech)


def test_sweep_loss_is_the_rmse_against_the_lab(models, synthetic_primary, em_params):
    _, _, ref = synthetic_primary
    state = models["gear2_motoring"]
    params = em_params["gear2_motoring"]["compare_with_reference"]
    points, metrics = compare_with_reference(state, params, ref)
    assert metrics.loc[0, "n_points"] == len(points) > 0
    loss = sweep_loss(state, ref, params)
    assert loss == pytest.approx(comparison_metrics(points)["rmse_pct_points"])
    assert loss < 2.5
    assert np.isnan(sweep_loss(models["gear2_regen"], ref, params))  # no regen lab grid
    assert np.isnan(sweep_loss(state, {"efficiency": {}}, params))


def test_worse_time_smoothing_gives_a_higher_loss(synthetic_primary, em_params):
    primary, vehicle, ref = synthetic_primary
    base = em_params["gear1_motoring"]
    bad = {**base,
           "smooth": {"spec": {"method": "moving_average", "window": 60}, "columns": "electrical"}}
    loss = base["compare_with_reference"]
    good = sweep_loss(CHAIN.run(primary, base, NO_RECORD | {"vehicle": vehicle}), ref, loss)
    worse = sweep_loss(CHAIN.run(primary, bad, NO_RECORD | {"vehicle": vehicle}), ref, loss)
    assert worse > good + 0.5


def test_coverage_map_lists_the_missing_operating_points(models, synthetic_primary, em_params):
    primary, vehicle, _ = synthetic_primary
    state = models["gear1_motoring"]
    params = em_params["gear1_motoring"]["coverage_map"]
    cov, under = coverage_map(state, primary, params, vehicle)
    assert cov["n_samples"].sum() == len(state.samples)
    assert set(under.index) <= set(cov.index) and (~under.covered).all() and under.reachable.all()
    # remove a block of operating points from the data: its cells become under-covered
    s = state.samples
    hole = s.motor_speed_rpm.between(4000, 5000) & s.motor_torque_nm.between(100, 140)
    assert hole.sum() > 100
    holed = MapState(state.gear, state.direction, state.samples[~hole])
    _, under2 = coverage_map(holed, primary, params, vehicle)
    in_hole = under2.motor_speed_rpm.between(4000, 5000) & under2.motor_torque_nm.between(100, 140)
    assert in_hole.sum() >= 2 and len(under2) > len(under)


_LEVELS_NM = np.array([-12.3, -24.4, -35.6, -47.8])


def _regen_truth(speed_rpm: np.ndarray, torque_nm: np.ndarray) -> np.ndarray:
    return 0.92 - 3.0 / np.abs(torque_nm) + 2e-6 * speed_rpm


def _regen_lines(seed: int = 11) -> pd.DataFrame:
    """Regen decelerations at constant torque (how regen data reaches the plane: lines of
    constant torque, 0.3 N m jitter), over an efficiency that is steep in torque."""
    rng = np.random.default_rng(seed)
    rows = []
    for torque in _LEVELS_NM:
        for _ in range(3):  # three decelerations per level
            speed = np.linspace(6000.0, 1000.0, 200) + rng.normal(0, 20, 200)
            t = torque + rng.normal(0, 0.3, speed.size)
            rows.append(pd.DataFrame({"motor_speed_rpm": speed, "motor_torque_nm": t}))
    s = pd.concat(rows, ignore_index=True)
    eta = _regen_truth(s["motor_speed_rpm"].to_numpy(), s["motor_torque_nm"].to_numpy())
    s["efficiency"] = eta + rng.normal(0, 0.02, len(s))
    s["efficiency_smoothed"] = eta + rng.normal(0, 0.005, len(s))
    return s


def _single_line_errors(grid: pd.DataFrame, step_nm: float) -> np.ndarray:
    """|node - its line's truth at the node's speed| (percentage points) of the nodes whose
    one-step support reaches a single torque level (4 sigma of jitter included)."""
    torque = grid.motor_torque_nm.to_numpy()
    dist = np.abs(torque[:, None] - _LEVELS_NM)
    single = (dist < step_nm + 1.2).sum(axis=1) == 1
    level = _LEVELS_NM[dist.argmin(axis=1)]
    expected = _regen_truth(grid.motor_speed_rpm.to_numpy(), level)
    return 100 * np.abs(grid.efficiency.to_numpy() - expected)[single]


def test_grid_nodes_next_to_one_trajectory_take_its_value(em_params):
    """A node supported by samples of one torque level only gets that level's value at the
    node's speed (no slope across the line fitted to the jitter), so the map stays within the
    data; with ``plane_min_spread_steps: 0`` (plain plane) such nodes extrapolate."""
    state = MapState(1, "regen", _regen_lines())
    params = {**em_params["gear1_regen"]["build_high_fidelity_grid"], "node_estimate": "plane",
              "max_efficiency_se": None}  # the seed's plane through the efficiency
    assert params["plane_min_spread_steps"] > 0
    err = _single_line_errors(build_high_fidelity_grid(state, params).grid,
                              params["torque_step_nm"])
    assert err.size > 50 and err.max() < 1.0, err.max()
    plain = build_high_fidelity_grid(state, {**params, "plane_min_spread_steps": 0.0}).grid
    assert _single_line_errors(plain, params["torque_step_nm"]).max() > 3.0


def test_grid_spread_parameter_is_checked(em_params):
    state = MapState(1, "regen", _regen_lines())
    params = {**em_params["gear1_regen"]["build_high_fidelity_grid"]}
    with pytest.raises(EfficiencyMapError, match="plane_min_spread_steps"):
        build_high_fidelity_grid(state, {**params, "plane_min_spread_steps": -1})
    params.pop("plane_min_spread_steps")
    with pytest.raises(EfficiencyMapError, match="plane_min_spread_steps"):
        build_high_fidelity_grid(state, params)
