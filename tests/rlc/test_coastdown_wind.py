"""The along-road wind's linear drag, removed run by run (stage ``remove_along_road_wind``):
runs that opposite directions do not balance no longer carry 3.6²·f2·2·v·u into f1."""

from __future__ import annotations

import numpy as np
import pandas as pd

import rlc_synthetic as syn
from rlc_runs import run_cases

from onroad.physics.road_load import RoadLoad, rmse_between_n

LOW = "rlc_coastdown.low"
WIND = syn.Ambient(20.0, 100.0, wind_mps=5.0, wind_from_deg=0.0)
"""5 m/s from the north: a headwind for the northbound runs of ``rlc_synthetic``."""


def _northbound(seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    scen = [syn.Scenario(f"d{k}", "low", syn.coast_phases(2), imu=True, drive_mode="sport",
                         ambient=WIND) for k in range(2)]
    return pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)


def _as_driven(model: dict) -> RoadLoad:
    return RoadLoad(model["f0_n"], model["f1_n_per_kmh"], model["f2_n_per_kmh2"],
                    model["v_min_kmh"], model["v_max_kmh"])


def test_a_known_headwind_on_unpaired_runs_is_removed_before_the_fit():
    """Every run northbound into 5 m/s: the linear term 3.6²·f2·2·v·u (up to ~150 N at
    160 km/h) goes into the fit, 89 N RMSE from the truth as driven here. With the drives.yml
    wind projected on the runs' GNSS heading it is removed (5.8 N); what stays is the constant
    f2·u² (3.6²·0.025·25 ≈ 8 N) that w1 removes only for opposite runs."""
    primary = _northbound(31)
    meta = {f"d{k}": {"wind_speed_mps": 5.0, "wind_from_deg": 0.0} for k in range(2)}
    off = {"rlc_coastdown": {"low": {"remove_along_road_wind": {"source": "none"}}}}
    res = {name: run_cases(primary, syn.VEHICLE, [LOW], drives_meta=meta, overrides=over)
           for name, over in (("removed", {}), ("kept", off))}
    truth = syn.TRUTH["low"]
    err = {k: rmse_between_n(_as_driven(r[f"{LOW}.road_load"]), truth) for k, r in res.items()}
    assert err["kept"] > 25.0, err
    assert err["removed"] < 10.0, err
    kept, removed = (res[k][f"{LOW}.road_load"] for k in ("kept", "removed"))
    assert kept["f1_n_per_kmh"] - removed["f1_n_per_kmh"] > 0.4
    funnel = res["removed"][f"{LOW}.velocity_bins"].funnel
    row = next(r for r in funnel if r["step"] == "remove_along_road_wind")
    assert "u +5.0 .. +5.0 m/s" in row["note"]


def test_without_a_drives_yml_wind_nothing_is_removed():
    primary = _northbound(32)
    res = run_cases(primary, syn.VEHICLE, [LOW])
    funnel = res[f"{LOW}.velocity_bins"].funnel
    assert not any(r["step"] == "remove_along_road_wind" for r in funnel)
