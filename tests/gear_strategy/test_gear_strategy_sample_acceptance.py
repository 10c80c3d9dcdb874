"""Acceptance against the bundled sample campaign and its truth (issue 5, "Done means").

Uses the lead's session fixture ``sample_primary`` (tests/conftest.py) when it exists; otherwise
the ``drives_primary`` the ingestion pipeline left under data/03_primary with the truth in
data/01_raw/sample_truth; skipped when neither exists yet. Tolerances: upshift mean horizontal
deviation <= 4 km/h per mode, free-deceleration downshift speed within 2 km/h, sport shifts
later than normal.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

from onroad.fitting import curve_metrics as cm
from onroad.pipelines.gear_strategy import outputs
from onroad.pipelines.gear_strategy.nodes import CHAIN
from onroad.project_config import PROJECT_ROOT

pytestmark = pytest.mark.slow


def _newest(path):
    if path.is_file():
        return path
    versions = sorted(p for p in path.glob("*/" + path.name))
    return versions[-1] if versions else None


@pytest.fixture(scope="module")
def sample(request):
    """(drives_primary, vehicle, campaign_reference, truth) of the sample campaign."""
    try:
        return request.getfixturevalue("sample_primary")
    except pytest.FixtureLookupError:
        pass
    prim_path = _newest(PROJECT_ROOT / "data/03_primary/drives_primary.parquet")
    truth_dir = PROJECT_ROOT / "data/01_raw/sample_truth"
    campaign = PROJECT_ROOT / "data/01_raw/sample_campaign"
    if prim_path is None or not truth_dir.exists() or not (campaign / "vehicle.yml").exists():
        pytest.skip("sample campaign / drives_primary not built yet "
                    "(kedro run --pipeline=sample_data, then --pipeline=ingestion)")
    import yaml

    from onroad.sample.truth import load_truth

    truth = load_truth(truth_dir)
    vehicle = yaml.safe_load((campaign / "vehicle.yml").read_text())
    vehicle.setdefault("n_gears", len(vehicle["gear_ratios"]))
    ref_csv = campaign / "reference/shift_strategy.csv"
    ref = {"shift_strategy": pd.read_csv(ref_csv) if ref_csv.exists() else truth.shift_lines}
    return pd.read_parquet(prim_path), vehicle, ref, truth


@pytest.fixture(scope="module")
def models(sample, gs_params):
    primary, vehicle, _, _ = sample
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {m: CHAIN.run(primary, gs_params[m], {"vehicle": vehicle})
                for m in ("normal", "sport", "range")}


def _truth_line(truth, mode):
    lines = truth.shift_lines
    sel = lines[(lines["drive_mode"] == mode) & (lines["direction"] == "up")]
    return cm.as_polyline(sel["vehicle_speed_kmh"], sel["motor_torque_nm"])


@pytest.mark.parametrize("mode", ["normal", "sport"])
def test_upshift_boundary_within_4_kmh_of_the_true_line(models, sample, gs_params, mode):
    truth = sample[3]
    m = models[mode]
    assert m["status"] == "fitted"
    b = m["boundaries"]["motor_torque_nm"]
    est = cm.as_polyline(b["vehicle_speed_kmh"], b["motor_torque_nm"])
    h = cm.horizontal_deviation_kmh(est, _truth_line(truth, mode))
    assert h["mean_kmh"] <= 4.0, h
    assert h["torque_max_nm"] - h["torque_min_nm"] > 80.0  # the passes span the torque range
    # the reference the pipeline compares with is the campaign's reference file
    row = outputs.boundary_metrics(m, sample[2], gs_params[mode]["metrics"])
    assert row["mean_horizontal_deviation_kmh"] <= 4.0


@pytest.mark.parametrize("mode", ["normal", "sport"])
def test_downshift_free_deceleration_speed_within_2_kmh(models, sample, mode):
    truth = sample[3].downshift[mode]
    rule = outputs.downshift_rule(models[mode])
    assert rule["free_deceleration_speed_kmh"] == pytest.approx(
        truth["free_deceleration_speed_kmh"], abs=2.0)
    if rule["braking_speed_kmh"] is not None:  # braking delays the downshift (lower speed)
        assert rule["braking_speed_kmh"] < rule["free_deceleration_speed_kmh"]
        assert rule["braking_speed_kmh"] == pytest.approx(truth["braking_speed_kmh"], abs=4.0)


def test_sport_shifts_later_than_normal(models, sample):
    est = {}
    for mode in ("normal", "sport"):
        b = models[mode]["boundaries"]["motor_torque_nm"]
        est[mode] = cm.as_polyline(b["vehicle_speed_kmh"], b["motor_torque_nm"])
    h_est = cm.horizontal_deviation_kmh(est["sport"], est["normal"])
    truth = sample[3]
    h_true = cm.horizontal_deviation_kmh(_truth_line(truth, "sport"), _truth_line(truth, "normal"))
    assert np.sign(h_est["signed_mean_kmh"]) == np.sign(h_true["signed_mean_kmh"]) == 1.0


def test_range_mode_holds_one_gear(models, sample):
    m = models["range"]
    if m["status"] == "no_data":
        pytest.skip("the campaign has no range-mode drive")
    assert m["status"] == "holds_gear" and m["holds_gear"] >= 1
