"""Bad cases get their specific error; a vehicle without the case's gear is skipped."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import synthetic as syn

from onroad.pipelines.efficiency_map.evaluation import compare_with_reference, coverage_map
from onroad.pipelines.efficiency_map.nodes import CHAIN, map_table, sweep_loss
from onroad.pipelines.efficiency_map.selection import near_shift
from onroad.pipelines.efficiency_map.state import (
    BatterySignError,
    EfficiencyMapError,
    MAP_COLUMNS,
    MissingGearError,
    NoSamplesError,
)


def run(primary, vehicle, params):
    return CHAIN.run(primary, params, {"vehicle": vehicle, "power_calibration": None})


def test_battery_current_with_wrong_sign_leaves_that_drive_out_and_names_it(em_params):
    """A drive whose current has the wrong sign is left out of the map (and named); when every
    drive has it, the case is not estimated with the fix in the message."""
    good = syn.make_primary(n_drives=2, duration_s=300, seed=1)
    bad = syn.make_primary(n_drives=1, duration_s=300, seed=2, battery_sign=-1.0)
    bad["drive"] = "drive_flipped"
    primary = pd.concat([good, bad], ignore_index=True)
    state = run(primary, syn.vehicle(2), em_params["gear1_motoring"])
    assert "drive_flipped" not in set(state.samples["drive"])
    assert any("drive_flipped" in n and "scale: -1" in n for n in state.notes)
    with pytest.raises(BatterySignError, match=r"every drive \(drive_flipped") as err:
        run(bad, syn.vehicle(2), em_params["gear1_motoring"])
    assert "scale: -1" in err.value.advice


def test_gear_without_samples(em_params):
    primary = syn.make_primary(n_drives=1, duration_s=300, seed=1)
    primary["gear"] = pd.array(np.ones(len(primary), dtype=int), dtype="Int64")
    with pytest.raises(NoSamplesError, match="no sample in gear 2"):
        run(primary, syn.vehicle(2), em_params["gear2_motoring"])


def test_soc_window_that_removes_everything(em_params):
    primary = syn.make_primary(n_drives=1, duration_s=300, seed=1, soc_range_pct=(50.0, 45.0))
    params = {**em_params["gear1_motoring"]}
    params["select_gear_samples"] = {
        **params["select_gear_samples"], "soc_min_pct": 80, "soc_max_pct": 90
    }
    msg = r"soc_min_pct=80.*removes all .*SOC: 4\d\.\d\.\.50\.0 %"
    with pytest.raises(NoSamplesError, match=msg):
        run(primary, syn.vehicle(2), params)


def test_efficiency_limits_in_percent_are_refused(em_params, synthetic_primary):
    primary, vehicle, _ = synthetic_primary
    params = {**em_params["gear1_motoring"], "limit_efficiency": {"eta_min": 40, "eta_max": 100}}
    with pytest.raises(EfficiencyMapError, match="not percent"):
        run(primary, vehicle, params)


def test_efficiency_limits_that_remove_everything(em_params, synthetic_primary):
    primary, vehicle, _ = synthetic_primary
    params = {**em_params["gear1_motoring"], "limit_efficiency": {"eta_min": 0.0, "eta_max": 0.05}}
    with pytest.raises(NoSamplesError, match="efficiency limits"):
        run(primary, vehicle, params)


def test_single_speed_vehicle_yields_gear1_maps_and_has_no_gear2(em_params, single_speed_primary):
    primary, vehicle, ref = single_speed_primary
    primary = primary.assign(gear=pd.array([pd.NA] * len(primary), dtype="Int64"))  # not logged
    m1 = run(primary, vehicle, em_params["gear1_motoring"])
    assert len(map_table(m1)) > 50
    with pytest.raises(MissingGearError, match="has 1 gear"):
        run(primary, vehicle, em_params["gear1_motoring"] | {
            "select_gear_samples": {**em_params["gear1_motoring"]["select_gear_samples"], "gear": 2}})


def test_shift_window_is_in_seconds_not_samples():
    # 10 Hz: a 1.0 s window around a change at t = 5.0 s covers 4.0 .. 6.0 s (21 samples)
    t = np.arange(100) / 10.0
    gear = np.where(t < 5.0, 1.0, 2.0)
    frame = pd.DataFrame({"drive": "d", "time_s": t})
    near = near_shift(frame, gear, 1.0)
    assert near.sum() == 21 and near[np.isclose(t, 4.0)].all()
    assert not near[np.isclose(t, 3.9)].any()
    # the same drive logged at 1 Hz: still +-1 s, now 3 samples
    frame1 = pd.DataFrame({"drive": "d", "time_s": np.arange(10.0)})
    assert near_shift(frame1, np.where(np.arange(10.0) < 5, 1.0, 2.0), 1.0).sum() == 3


def test_unknown_direction_and_column_group(em_params, synthetic_primary):
    primary, vehicle, _ = synthetic_primary
    p = {**em_params["gear1_motoring"]}
    p["select_gear_samples"] = {**p["select_gear_samples"], "direction": "braking"}
    with pytest.raises(EfficiencyMapError, match="direction"):
        run(primary, vehicle, p)
    p = {**em_params["gear1_motoring"],
         "smooth": {"spec": {"method": "ema", "alpha": 0.8}, "columns": "thermal"}}
    with pytest.raises(EfficiencyMapError, match="columns"):
        run(primary, vehicle, p)


def test_missing_soc_signal_does_not_remove_everything(em_params):
    primary = syn.make_primary(n_drives=1, duration_s=600, seed=1).assign(soc_pct=np.nan)
    state = run(primary, syn.vehicle(2), em_params["gear1_motoring"])
    assert len(state.grid) > 10
