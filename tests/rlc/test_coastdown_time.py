"""The regulation's coastdown-time method in the coastdown pipeline: the precision table over
opposite-direction run pairs (results contract ``coastdown_<case>_precision.csv``), its
compound form, and ``bin_by_speed.transform: coastdown_time`` next to the seed's speed bins
(also as a sweep factor)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import rlc_synthetic as syn
from rlc_runs import run_cases

from onroad.physics.coastdown_precision import PRECISION_COLUMNS, pairs_needed, student_h
from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.pipelines.rlc_coastdown.nodes import CHAIN, bin_by_speed
from onroad.rlc import RoadLoadParameterError
from onroad.project_config import project_parameters

LOW = "rlc_coastdown.low"
TRUTH = syn.TRUTH["low"]
INERTIA_KG = syn.VEHICLE["test_mass_kg"] + syn.VEHICLE["rotating_mass_kg"]
SPEEDS = [float(v) for v in range(20, 131, 10)]


def out_and_back(n_drives: int, seed: int, level: str = "low", imu: bool = True,
                 mode: str = "sport") -> list[syn.Scenario]:
    return [syn.Scenario(f"{level}{k}", level, syn.coast_phases(1, paired=True), imu=imu,
                         drive_mode=mode, out_and_back=True) for k in range(n_drives)]


def simulate(scenarios, seed: int) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    return pd.concat([syn.simulate_drive(s, rng) for s in scenarios], ignore_index=True)


@pytest.fixture(scope="module")
def paired_run():
    return run_cases(simulate(out_and_back(4, 0), 7), syn.VEHICLE, [LOW])


def test_precision_table_over_heading_pairs(paired_run):
    """Four drives, each a northbound and a southbound run over the same stretch at high and at
    low speed: a pair per drive at every reference speed, unless the chain's filters dropped one
    of its runs; the pair times are the flat-road coastdown times of the true road load."""
    table = paired_run[f"{LOW}.precision"]
    assert list(table.columns) == PRECISION_COLUMNS
    assert table["reference_speed_kmh"].tolist() == SPEEDS
    runs = paired_run[f"{LOW}.coast_filtered"].samples.groupby("segment")["drive"].first()
    assert table["n_pairs"].between(3, 4).all() and table["n_pairs"].max() <= runs.size // 2
    # Δt_pj against the truth: Δt = (m + m_r)·2Δv / F(v_j), Δv = 5 km/h
    expected = INERTIA_KG * (10.0 / 3.6) / TRUTH.force_n(np.array(SPEEDS))
    np.testing.assert_allclose(table["coastdown_time_s"], expected, rtol=0.04)
    # p_j passes at 3 % with >= 3 pairs, pairs_needed is 0 there and reaches 3 % elsewhere
    ok = table["precision_pct"] <= 3.0
    assert (table["passes"] == ok).all()
    assert (table.loc[ok, "pairs_needed"] == 0).all()
    for r in table.loc[~ok].itertuples():
        k, n0 = int(r.pairs_needed), int(r.n_pairs)
        sigma = r.precision_pct / 100 * np.sqrt(n0) * r.coastdown_time_s / student_h(n0)
        n = n0 + k
        assert student_h(n) * sigma / (np.sqrt(n) * r.coastdown_time_s) * 100 <= 3.0 + 1e-9
        assert k == pairs_needed(n0, sigma, r.coastdown_time_s)


def test_without_gnss_no_run_is_paired():
    res = run_cases(simulate(out_and_back(2, 0, imu=False), 8), syn.VEHICLE, [LOW])
    table = res[f"{LOW}.precision"]
    assert table["reference_speed_kmh"].tolist() == SPEEDS
    assert (table["n_pairs"] == 0).all() and not table["passes"].any()
    assert table["precision_pct"].isna().all() and table["pairs_needed"].isna().all()


def test_compound_precision_takes_each_speed_from_the_level_the_mode_uses():
    """Normal mode levels automatically: medium below 65 km/h, low above (rlc_synthetic): the
    compound table is medium's rows below 65 km/h and low's above."""
    scen = (out_and_back(2, 0, "low") + out_and_back(2, 0, "medium")
            + [syn.Scenario(f"normal{k}", "auto", syn.coast_phases(1, paired=True), imu=True,
                            out_and_back=True) for k in range(2)])
    res = run_cases(simulate(scen, 9), syn.VEHICLE,
                    [LOW, "rlc_coastdown.medium", "rlc_coastdown.compound_normal"])
    assert res["rlc_coastdown.compound_normal.road_load"]["status"] == "estimated"
    comp = res["rlc_coastdown.compound_normal.precision"].set_index("reference_speed_kmh")
    low = res[f"{LOW}.precision"].set_index("reference_speed_kmh")
    medium = res["rlc_coastdown.medium.precision"].set_index("reference_speed_kmh")
    assert comp.index.tolist() == SPEEDS
    pd.testing.assert_frame_equal(comp.loc[:60.0], medium.loc[:60.0])
    pd.testing.assert_frame_equal(comp.loc[70.0:], low.loc[70.0:])
    assert not low.loc[70.0:].equals(medium.loc[70.0:])


def test_coastdown_time_transform_recovers_the_road_load_at_10_and_1_hz():
    """``bin_by_speed.transform: coastdown_time``: the fitted road load at the regulation's
    reference speeds is as close to the truth as the seed's speed bins (both within 10 N), the
    same at 1 Hz; its range is 15 ... 135 km/h (20 ... 130 ± Δv)."""
    primary = simulate(out_and_back(4, 0), 7)
    over = {"rlc_coastdown": {"low": {"bin_by_speed": {"transform": "coastdown_time"}}}}
    out = {}
    for rate, table in (("10 Hz", primary), ("1 Hz", syn.resample_1hz(primary))):
        for transform, o in (("speed_bins", None), ("coastdown_time", over)):
            res = run_cases(table, syn.VEHICLE, [LOW], overrides=o)
            out[(rate, transform)] = res[f"{LOW}.road_load"]
    for key, model in out.items():
        rl = RoadLoad.from_mapping(model)
        rmse = rmse_between_n(rl, TRUTH)
        assert rmse < 10.0, (key, rmse)
    ct = out[("10 Hz", "coastdown_time")]
    assert (ct["v_min_kmh"], ct["v_max_kmh"]) == (15.0, 135.0)
    a = RoadLoad.from_mapping(out[("10 Hz", "coastdown_time")])
    b = RoadLoad.from_mapping(out[("1 Hz", "coastdown_time")])
    assert rmse_between_n(a, b) < 3.0


def test_transform_contributions_and_bad_transform(paired_run):
    params = project_parameters()["rlc_coastdown"]["low"]
    filtered = paired_run[f"{LOW}.coast_filtered"]
    data = bin_by_speed(filtered, {**params["bin_by_speed"], "transform": "coastdown_time"})
    c = data.contributions
    assert set(c["speed_kmh"]) == set(SPEEDS)
    assert data.bin_width_kmh == 10.0
    # the high runs span 100 ... 130 km/h, the low ones 20 ... 90: a run never both
    speeds_of = c.groupby("segment")["speed_kmh"].agg(["min", "max"])
    assert ((speeds_of["min"] >= 100) | (speeds_of["max"] <= 90)).all()
    assert c.groupby("speed_kmh")["segment"].nunique().between(6, 8).all()
    np.testing.assert_allclose(c["deceleration_mps2"] * c["coastdown_time_s"], 10.0 / 3.6)
    assert data.funnel[-1]["note"].startswith("coastdown-time transform")
    with pytest.raises(RoadLoadParameterError, match="transform"):
        bin_by_speed(filtered, {**params["bin_by_speed"], "transform": "bins"})
    assert params["bin_by_speed"]["transform"] == "speed_bins"  # the seed's stays the default


def test_transform_is_a_sweep_factor(tmp_path, paired_run):
    """The sweep engine compares the two transforms like any other factor level."""
    from onroad.sweeps.algorithms import resolve_algorithm
    from onroad.sweeps.grid import parse_spec
    from onroad.sweeps.run import SweepProblem, run_sweep
    from onroad.sweeps.store import ResultStore

    params = project_parameters()
    primary = simulate(out_and_back(4, 0), 7)
    reference = {"road_load": {"low": {"f0": TRUTH.f0_n, "f1": TRUTH.f1_n_per_kmh,
                                       "f2": TRUTH.f2_n_per_kmh2, "v_min_kmh": 15, "v_max_kmh": 160}}}
    block = {**params["sweeps"]["rlc_coastdown"], "executor": {"kind": "processes", "workers": 1},
             "factors": {"bin_by_speed.transform": ["speed_bins", "coastdown_time"],
                         "trim_segments.trim_s": [3, 5]}}
    algo = resolve_algorithm("rlc_coastdown")
    spec = parse_spec("rlc_coastdown", block, algo.chain)
    problem = SweepProblem(algo.chain, primary, params["rlc_coastdown"]["low"],
                           {"vehicle": syn.VEHICLE, "drives_meta": {}}, algo.loss,
                           campaign_reference=reference)
    results = run_sweep(spec, problem, ResultStore(tmp_path), progress=False)
    assert len(results) == 4 and results["loss"].notna().all()
    assert (results["loss"] < 10.0).all()
    by = results.groupby("bin_by_speed.transform")["loss"].size()
    assert set(by.index) == {"speed_bins", "coastdown_time"}
    assert CHAIN.index("bin_by_speed") == 5
