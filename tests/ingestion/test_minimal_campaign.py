"""A minimal campaign: vehicle.yml + decoded/ with canonical column names, no columns.yml, no
drives.yml, no can/, no imu/, no reference/ - and a single-speed vehicle (gear 1 and a motor
speed derived from speed, ratio and wheel radius, reported as derived)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from campaign_builder import VEHICLE
from ingestion_testlib import make_project, run_pipeline
from onroad.schema import PRIMARY_COLUMNS

RATIO = 9.5
RADIUS_M = 0.34


@pytest.fixture(scope="module")
def minimal(tmp_path_factory):
    root = tmp_path_factory.mktemp("minimal") / "camp"
    (root / "decoded").mkdir(parents=True)
    (root / "vehicle.yml").write_text(yaml.safe_dump(
        {**VEHICLE, "gear_ratios": [RATIO], "wheel_radius_m": RADIUS_M, "rotating_mass_kg": 55.0}))
    t = 1.7e9 + np.arange(0.0, 120.0, 0.05)  # 20 Hz, Unix seconds
    v = 40.0 + 30.0 * np.sin(2 * np.pi * (t - t[0]) / 60.0)
    pd.DataFrame({"time": t, "vehicle_speed": v, "rear_motor_torque": 50.0,
                  "hv_battery_current": 30.0, "hv_battery_voltage": 400.0}).to_csv(
        root / "decoded" / "city.csv", index=False)
    project = make_project(tmp_path_factory.mktemp("kedro_min"))
    out = run_pipeline(project, root)
    return out["catalog"]


def test_single_speed_gets_gear_one_and_derived_motor_speed(minimal):
    p = minimal.load("drives_primary")
    assert tuple(p.columns) == PRIMARY_COLUMNS and set(p["drive"]) == {"city"}
    assert (p["gear"] == 1).all() and (p["gear_ratio"] == RATIO).all()
    expected_rpm = p["vehicle_speed_kmh"] / 3.6 / RADIUS_M * RATIO * 60 / (2 * np.pi)
    assert p["motor_speed_rpm"].to_numpy() == pytest.approx(expected_rpm.to_numpy())
    assert p["battery_power_w"].to_numpy() == pytest.approx(12000.0)
    # 20 Hz input averaged per 10 Hz cell: still the sine, acceleration in m/s^2
    a_true = 30.0 / 3.6 * 2 * np.pi / 60.0 * np.cos(2 * np.pi * p["time_s"] / 60.0)
    inner = (p["time_s"] > 2) & (p["time_s"] < 118)
    assert np.abs(p.loc[inner, "acceleration_mps2"] - a_true[inner]).max() < 0.02
    report = minimal.load("ingestion_report").set_index("drive")
    assert set(report.loc["city", "signals_derived"].split(";")) == {"gear_selected", "engine_rpm"}
    assert np.isnan(report.loc["city", "imu_offset_s"])
    assert "speed_gnss" not in report.loc["city", "signals_missing"]  # no IMU expected


def test_absent_optional_parts(minimal):
    assert minimal.load("drives_meta") == {}
    ref = minimal.load("campaign_reference")
    assert ref == {"road_load": {}, "efficiency": {}, "shift_strategy": None}
    assert minimal.load("vehicle")["rotating_mass_effective_kg"] == 55.0


def test_vehicle_yml_states_a_load_the_logged_auxiliaries_leave_out(tmp_path):
    """``unlogged_auxiliary_power_w`` is added to the logged auxiliary power of every sample
    (W, not kW: the decoded column is in W), and the vehicle dict lists no default for it."""
    from ingestion_testlib import run_nodes

    root = tmp_path / "camp"
    (root / "decoded").mkdir(parents=True)
    (root / "vehicle.yml").write_text(yaml.safe_dump({**VEHICLE, "gear_ratios": [RATIO]}))
    t = 1.7e9 + np.arange(0.0, 60.0, 0.1)
    pd.DataFrame({"time": t, "vehicle_speed": 50.0, "rear_motor_torque": 50.0,
                  "hv_battery_current": 30.0, "hv_battery_voltage": 400.0,
                  "dcdc_power_hv": 1200.0}).to_csv(root / "decoded" / "trip.csv", index=False)
    plain = run_nodes(root)
    given = run_nodes(root, vehicle_extra={"unlogged_auxiliary_power_w": 350.0})
    assert plain["drives_primary"]["aux_power_w"].to_numpy() == pytest.approx(1200.0)
    assert given["drives_primary"]["aux_power_w"].to_numpy() == pytest.approx(1550.0)
    assert "unlogged_auxiliary_power_w" in plain["vehicle"]["defaults_used"]
    assert "unlogged_auxiliary_power_w" not in given["vehicle"]["defaults_used"]
    assert given["drives_primary"]["battery_power_w"].to_numpy() == pytest.approx(12000.0)


def test_an_unlogged_load_without_logged_auxiliaries_is_warned_of(tmp_path, caplog):
    """Nothing to add it to: the auxiliary power stays not logged (NaN), and a warning says the
    key has no effect and what to do."""
    from ingestion_testlib import run_nodes

    root = tmp_path / "camp"
    (root / "decoded").mkdir(parents=True)
    (root / "vehicle.yml").write_text(yaml.safe_dump({**VEHICLE, "gear_ratios": [RATIO]}))
    t = 1.7e9 + np.arange(0.0, 30.0, 0.1)
    pd.DataFrame({"time": t, "vehicle_speed": 50.0, "rear_motor_torque": 50.0,
                  "hv_battery_current": 30.0, "hv_battery_voltage": 400.0}).to_csv(
        root / "decoded" / "trip.csv", index=False)
    with caplog.at_level("WARNING"):
        out = run_nodes(root, vehicle_extra={"unlogged_auxiliary_power_w": 350.0})
    assert out["drives_primary"]["aux_power_w"].isna().all()
    assert any("unlogged_auxiliary_power_w" in r.getMessage() and "no effect" in r.getMessage()
               for r in caplog.records)
