"""Power calibration: the torque gain x speed scale from the odd part of the battery power, the
torque and speed lags, the derived-speed detection, and what the chain does with them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import synthetic as syn

from onroad.pipelines.efficiency_map.calibration import (
    PowerCalibration,
    apply_power_calibration,
    calibration_samples,
    estimate_power_calibration,
    fit_power_calibration,
)
from onroad.pipelines.efficiency_map.nodes import CHAIN
from onroad.pipelines.efficiency_map.selection import gear_of, rate_per_s, transient
from onroad.pipelines.efficiency_map.state import EfficiencyMapError
from onroad.pipelines.efficiency_map.timing import speed_is_derived, speed_lag_behind_torque_s

HARD = dict(torque_gain=0.98, speed_bias=-0.012, torque_lag_s=0.02, current_lag_s=0.01,
            speed_lag_s=0.08)
"""A logger as bad as the issue's: -2 % torque gain, -1.2 % wheel-speed bias, torque 10 ms
and wheel speed 70 ms behind the current."""


@pytest.fixture(scope="module")
def hard():
    return syn.make_dynamic_primary(duration_s=600, seed=3, **HARD)


def _calibrate(primary, vehicle, params=None):
    return estimate_power_calibration(primary, vehicle, gear_of(primary, vehicle), params or {})


def test_recovers_gain_times_speed_bias_and_the_lags(hard):
    primary, vehicle = hard
    cal = _calibrate(primary, vehicle)
    assert cal.status == "estimated" and cal.speed_source == "derived"
    true_scale = HARD["torque_gain"] * (1 + HARD["speed_bias"])
    assert cal.power_scale == pytest.approx(true_scale, abs=0.001)
    assert cal.power_scale_se < 0.001
    assert cal.torque_lag_s == pytest.approx(0.010, abs=0.005)
    assert cal.speed_lag_s == pytest.approx(0.070, abs=0.015)
    assert "0.968" in cal.note() and "derived motor speed" in cal.note()


def test_a_logged_motor_speed_takes_the_torque_lag():
    primary, vehicle = syn.make_dynamic_primary(duration_s=600, seed=4, torque_gain=1.02,
                                                torque_lag_s=0.03, log_motor_speed=True)
    g = gear_of(primary, vehicle)
    assert not speed_is_derived(primary, vehicle, g)
    cal = _calibrate(primary, vehicle)
    assert cal.speed_source == "logged"
    assert cal.power_scale == pytest.approx(1.02, abs=0.001)
    assert cal.torque_lag_s == pytest.approx(0.03, abs=0.005) == cal.speed_lag_s


def test_speed_lag_from_the_vehicle_dynamics():
    lags = []
    for lag in (0.0, 0.06):
        primary, vehicle = syn.make_dynamic_primary(duration_s=600, seed=5, n_drives=1,
                                                    speed_lag_s=lag)
        g = gear_of(primary, vehicle)
        assert speed_is_derived(primary, vehicle, g)
        value, n = speed_lag_behind_torque_s(primary, g)
        assert n > 3000
        lags.append(value)
    # forward-Euler integration of the test bed adds half a 10 ms step
    assert lags[0] == pytest.approx(0.005, abs=0.005)
    assert lags[1] - lags[0] == pytest.approx(0.06, abs=0.01)


def test_unequal_motoring_and_regen_losses_bias_the_scale_little():
    """The assumption: equal losses in both directions. 10 % more loss when regenerating (a
    real inverter's diodes) moves the scale by a few tenths of a per cent only."""
    primary, vehicle = syn.make_dynamic_primary(duration_s=600, seed=3, torque_gain=1.02,
                                                regen_loss_factor=1.1)
    cal = _calibrate(primary, vehicle)
    assert 0.0005 < cal.power_scale - 1.02 < 0.005


def test_without_regeneration_it_is_not_estimated_and_says_why(hard):
    primary, vehicle = hard
    motoring_only = primary.assign(motor_torque_nm=primary["motor_torque_nm"].clip(lower=0.0))
    cal = _calibrate(motoring_only, vehicle)
    assert cal.status == "not_estimated" and not cal.applied
    assert "regenerating samples" in cal.reason and "as they are" in cal.note()
    assert apply_power_calibration(motoring_only, cal) is motoring_only


def test_a_scale_far_from_one_is_a_mapping_error_not_a_calibration(hard):
    primary, vehicle = hard
    wrong = primary.assign(battery_current_a=primary["battery_current_a"] * 1.25)
    cal = _calibrate(wrong, vehicle)
    assert cal.status == "not_estimated" and "hv_battery_current" in cal.reason


def test_fixed_none_and_bad_parameters(hard):
    primary, vehicle = hard
    fixed = _calibrate(primary, vehicle, {"method": "fixed", "power_scale": 0.99,
                                          "torque_lag_s": 0.01})
    assert fixed.status == "fixed" and fixed.power_scale == 0.99 and fixed.applied
    assert _calibrate(primary, vehicle, {"method": "none"}).status == "none"
    with pytest.raises(EfficiencyMapError, match="power_calibration.method"):
        _calibrate(primary, vehicle, {"method": "guess"})
    with pytest.raises(EfficiencyMapError, match="cell_torque_nm"):
        _calibrate(primary, vehicle, {"cell_torque_nm": 0})
    few = calibration_samples(primary.iloc[:300], gear_of(primary.iloc[:300], vehicle))
    assert fit_power_calibration(few).status == "not_estimated"


def test_apply_advances_within_each_drive_and_divides_the_torque():
    t = np.arange(5) * 0.1
    primary = pd.DataFrame({"drive": ["a"] * 5 + ["b"] * 5, "time_s": np.r_[t, t],
                            "motor_torque_nm": np.r_[np.arange(5.0), 10 + np.arange(5.0)],
                            "motor_speed_rpm": 1000.0 + np.r_[np.arange(5.0), np.arange(5.0)]})
    cal = PowerCalibration(power_scale=2.0, torque_lag_s=0.05, speed_lag_s=-0.1,
                           status="fixed")
    out = apply_power_calibration(primary, cal)
    torque = out["motor_torque_nm"].to_numpy()
    np.testing.assert_allclose(torque[:4], (np.arange(4) + 0.5) / 2.0)
    assert np.isnan(torque[4]) and np.isnan(torque[9])  # never read across the drive's end
    speed = out["motor_speed_rpm"].to_numpy()
    assert np.isnan(speed[0]) and np.isnan(speed[5]) and speed[6] == pytest.approx(1000.0)
    assert primary["motor_torque_nm"].iloc[1] == 1.0  # the input is not changed


def test_rates_are_per_second_whatever_the_sample_rate():
    for hz in (1.0, 10.0):
        t = np.arange(0, 20, 1 / hz)
        drive = np.array(["a"] * t.size)
        rate = rate_per_s(50.0 * t, t, drive)
        np.testing.assert_allclose(rate[1:-1], 50.0)
        assert np.isnan(rate[0]) and np.isnan(rate[-1])
    frame = pd.DataFrame({"drive": "a", "time_s": t, "motor_torque_nm": np.r_[np.zeros(100),
                                                                            np.full(100, 50.0)]})
    fast = transient(frame, 100.0)
    assert fast.sum() == 4 and fast[[0, 99, 100, -1]].all()  # the step and the two ends
    assert not transient(frame, None).any()


def test_the_chain_maps_shaft_torque_against_the_truth(hard):
    """End to end: with the calibration the map matches the true (shaft-torque) efficiency
    within half a point; the logged torque as it is gives a map off by the gain (~2 points)."""
    primary, vehicle = hard
    from onroad.project_config import project_parameters

    params = project_parameters()["efficiency_map"]["gear1_motoring"]
    errors, notes = {}, {}
    for method in ("estimate", "none"):
        p = {**params, "select_gear_samples": {**params["select_gear_samples"],
                                               "power_calibration": {"method": method}}}
        state = CHAIN.run(primary, p, {"vehicle": vehicle, "power_calibration": None})
        grid = state.grid[state.grid.motor_torque_nm >= 20]
        truth = syn.true_efficiency(1, grid.motor_speed_rpm, grid.motor_torque_nm)
        errors[method] = 100 * (grid.efficiency.to_numpy() - truth)
        notes[method] = " ".join(state.notes)
        assert len(grid) > 100
    assert np.mean(np.abs(errors["estimate"])) < 0.5
    assert np.mean(errors["none"]) < -2.0  # logged torque 2 % low, wheel speed 1.2 % low
    assert "power calibration from" in notes["estimate"] and "off" in notes["none"]


def test_too_few_cells_driven_both_ways_fall_back_to_the_loss_model(hard):
    """Everyday driving regenerates at other torques than it drives: no cell of the plane is
    driven both ways. The smooth loss model per gear then carries the loss and still recovers
    the gain x speed bias within 0.3 % (the per-cell surfaces: 0.1 %); with ``fallback: none``
    the calibration is not estimated and says why."""
    primary, vehicle = hard
    params = {"min_shared_cells": 10_000}
    cal = _calibrate(primary, vehicle, params)
    assert cal.status == "estimated" and cal.loss_surface == "model"
    assert cal.power_scale == pytest.approx(HARD["torque_gain"] * (1 + HARD["speed_bias"]),
                                            abs=0.003)
    assert "smooth loss model" in cal.note()
    off = _calibrate(primary, vehicle, {**params, "fallback": "none"})
    assert off.status == "not_estimated" and "driven in both directions" in off.reason
    with pytest.raises(EfficiencyMapError, match="power_calibration.fallback"):
        _calibrate(primary, vehicle, {"fallback": "guess"})


def test_the_campaign_record_names_the_gain_and_never_fails_the_run(hard):
    """The campaign's record (dataset ``power_calibration``) carries the scale of a logged motor
    speed for the consumers outside the maps; without battery current, or with every drive's
    battery sign flipped, it says *not estimated* instead of failing, and it never reads as a
    not-estimated *case* (that would skip the constant-speed chain that consumes it)."""
    from onroad.estimation import is_missing
    from onroad.pipelines.efficiency_map.campaign_calibration import campaign_power_calibration
    from onroad.simulation.shaft_torque import power_scale_of

    primary, vehicle = syn.make_dynamic_primary(duration_s=600, seed=4, torque_gain=1.02,
                                                speed_bias=-0.012, log_motor_speed=True)
    params = {"power_calibration": {"method": "estimate"}}
    record = campaign_power_calibration(primary, vehicle, params)
    assert record["applied"] and record["speed_source"] == "logged"
    assert power_scale_of(record, torque_only=True)[0] == pytest.approx(1.02, abs=0.001)
    no_current = primary.assign(battery_current_a=np.nan)
    flipped = primary.assign(battery_current_a=-primary["battery_current_a"])
    for bad in (no_current, flipped, primary.drop(columns="battery_current_a")):
        rec = campaign_power_calibration(bad, vehicle, params)
        assert not rec["applied"] and rec["calibration_status"] == "not_estimated"
        assert rec["note"] and not is_missing(rec)
        assert power_scale_of(rec)[0] == 1.0


def test_a_map_case_takes_the_campaigns_record_unless_it_overrides_the_calibration(hard):
    """One estimate per campaign: a case whose ``power_calibration`` / ``sign_check`` blocks are
    the record's ``estimated_with`` applies the record's k (a planted k = 1.05 shows it is read,
    not re-estimated); a case that overrides the block, or a record without ``estimated_with``
    (the catalog's default before any run), estimates its own. Taking the record gives the same
    map as the case's own estimate."""
    from onroad.pipelines.efficiency_map.campaign_calibration import campaign_power_calibration
    from onroad.project_config import project_parameters

    primary, vehicle = hard
    params = project_parameters()["efficiency_map"]["gear1_motoring"]
    block = params["select_gear_samples"]
    record = campaign_power_calibration(primary, vehicle, block)
    assert record["applied"] and record["estimated_with"]["power_calibration"]["method"]

    def run(p, rec):
        return CHAIN.run(primary, p, {"vehicle": vehicle, "power_calibration": rec})

    own, shared = run(params, None), run(params, record)
    assert shared.calibration.power_scale == record["power_scale"]
    assert own.calibration.power_scale == pytest.approx(record["power_scale"], abs=1e-12)
    pd.testing.assert_frame_equal(own.grid, shared.grid)
    planted = run(params, {**record, "power_scale": 1.05})
    assert planted.calibration.power_scale == 1.05
    assert any("1.0500" in n for n in planted.notes)
    override = {**params, "select_gear_samples": {**block, "power_calibration": {
        **block["power_calibration"], "method": "none"}}}
    assert run(override, {**record, "power_scale": 1.05}).calibration.status == "none"
    default = {k: v for k, v in record.items() if k != "estimated_with"}
    assert run(params, {**default, "power_scale": 1.05}).calibration.power_scale == pytest.approx(
        record["power_scale"], abs=1e-12)
