"""The written campaign follows /work/shared/raw-data-contract.md (names, columns, units, signs)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from onroad.can.io import read_recording
from onroad.config.vehicle import VehicleSpec
from onroad.schema import ENUM_SIGNALS
from onroad.sample.writer import MARKER

from sample_testlib import decode_drive, decoder, on_truth_time

VEHICLE_KEYS = ["name", "mass_kg", "test_mass_kg", "wheel_radius_m", "gear_ratios",
                "driven_axles", "rotating_mass_kg", "frontal_area_m2", "drag_coefficient",
                "max_motor_torque_nm", "max_motor_speed_rpm"]
IMU_COLUMNS = ["time", "speed_gnss", "pitch", "latitude", "longitude", "altitude", "accel_x"]


def test_vehicle_yml_is_the_contract(taycan):
    _, camp, truth = taycan
    v = yaml.safe_load((camp / "vehicle.yml").read_text())
    weighed = [k for k in ("test_mass_before_kg", "test_mass_after_kg") if k in v]
    assert [k for k in v if k not in weighed] == VEHICLE_KEYS
    spec = VehicleSpec(**v)
    assert spec.gear_ratios == [15.56, 8.16]
    assert v["rotating_mass_kg"] is None  # pipelines fall back to the WLTP allowance ...
    assert abs(spec.rotating_mass_effective_kg - truth.rotating_mass_kg) > 5  # ... which is off
    assert v["test_mass_kg"] == pytest.approx(truth.nominal_test_mass_kg)  # the nominal mass
    if weighed:  # the actual (simulated) mass is the mean of the two weighings
        assert (v["test_mass_before_kg"] + v["test_mass_after_kg"]) / 2 == pytest.approx(
            truth.test_mass_kg, abs=0.01)
    else:
        assert truth.test_mass_kg == pytest.approx(v["test_mass_kg"])
    assert (camp / MARKER).is_file()


def test_default_campaign_size_and_formats(taycan):
    s, camp, truth = taycan
    assert 1.5 <= s.duration_h <= 3.0
    fmts = set(s.formats.values())
    assert {"blf", "asc", "log", "trc", "decoded"} <= fmts
    assert "mf4" in fmts or any("MF4" in n for n in s.notes)
    assert list(s.formats.values()).count("blf") >= 5
    dy = yaml.safe_load((camp / "drives.yml").read_text())
    assert set(dy) == set(truth.drives)
    for name, meta in dy.items():
        assert meta["drive_mode"] in ENUM_SIGNALS["drive_mode"]
        assert meta.get("suspension_level", "low") in ENUM_SIGNALS["suspension_level"]
        assert (camp / truth.drives[name]["file"]).is_file()


def test_every_recording_reads_back_and_decodes(taycan):
    _, camp, truth = taycan
    dec = decoder(camp)
    for name, meta in truth.drives.items():
        if meta["format"] == "decoded":
            continue
        rec = read_recording(camp / meta["file"])
        assert not rec.truncated and rec.problem is None, (name, rec.problem)
        assert len(rec.frames) == meta["n_frames"]
        if rec.n_expected is not None:
            assert rec.n_expected == len(rec.frames)
        sig = dec.decode(rec.frames)
        assert set(sig) >= {"vehicle_speed", "rear_motor_torque", "hv_battery_current",
                            "gear_selected", "suspension_level", "drive_mode"}
        assert set(np.unique(sig["suspension_level"].values)) <= set(ENUM_SIGNALS["suspension_level"])
        assert set(np.unique(sig["drive_mode"].values)) == {meta["drive_mode"]}
        # 10 Hz and 1 Hz messages (km/h vs m/s and rate mix-ups are the classic bugs)
        dt_fast = np.median(np.diff(sig["vehicle_speed"].time_s))
        dt_slow = np.median(np.diff(sig["drive_mode"].time_s))
        assert dt_fast == pytest.approx(0.1, abs=0.005) and dt_slow == pytest.approx(1.0, abs=0.01)


def test_signal_units_and_signs_against_truth(taycan):
    _, camp, truth = taycan
    name = next(d for d, m in truth.drives.items() if m["template"]["kind"] == "mixed"
                and m["format"] == "blf")
    sig = decode_drive(camp, truth, name)
    tr = truth.traces(name)

    def true_at(sig_name, col):
        s = sig[sig_name]
        return s.values.astype(float), np.interp(on_truth_time(s, truth, name), tr.time_s, tr[col])

    meas, true = true_at("vehicle_speed", "speed_kmh")
    m = true > 20
    assert np.median(meas[m] / true[m]) == pytest.approx(1 + truth.speed_bias, abs=0.001)
    meas, true = true_at("hv_battery_current", "battery_current_a")  # + discharging
    assert np.corrcoef(meas, true)[0, 1] > 0.98 and np.median(np.abs(meas - true)) < 2.0
    meas, true = true_at("dcdc_power_hv", "aux_power_w")  # W, not kW
    assert np.median(np.abs(meas - true)) < 50
    meas, true = true_at("rear_motor_torque", "motor_torque_nm")
    big = np.abs(true) > 50
    assert np.median(meas[big] / true[big]) == pytest.approx(truth.torque_gain, abs=0.003)
    meas, true = true_at("engine_rpm", "motor_speed_rpm")
    assert np.median(np.abs(meas - true)) < 30


def test_imu_export_on_its_own_clock(taycan):
    _, camp, truth = taycan
    assert truth.clock_offsets_s
    for name, offset in truth.clock_offsets_s.items():
        imu = pd.read_csv(camp / "imu" / f"{name}.csv")
        assert list(imu.columns) == IMU_COLUMNS
        assert np.median(np.diff(imu.time)) == pytest.approx(0.01, abs=1e-3)
        assert 1.5 <= abs(offset) <= 7.0
        tr = truth.traces(name)
        t0 = truth.drives[name]["start_unix_s"]
        right = np.interp(imu.time - offset - t0, tr.time_s, tr.speed_kmh)
        wrong = np.interp(imu.time - t0, tr.time_s, tr.speed_kmh)
        err_right = np.sqrt(np.mean((imu.speed_gnss - right) ** 2))
        err_wrong = np.sqrt(np.mean((imu.speed_gnss - wrong) ** 2))
        assert err_right < 0.3 < err_wrong  # GNSS speed noise ~0.15 km/h on the right clock
        # pitch = grade + body pitch + mounting bias: its mean exceeds the grade's by the bias
        grade = np.rad2deg(np.interp(imu.time - offset - t0, tr.time_s, tr.grade_rad))
        bias = truth.imu_mounting_bias_deg[name]
        assert np.mean(imu.pitch - grade) == pytest.approx(bias, abs=0.03)
        assert np.std(imu.pitch - grade) > 0.02  # not only grade + constant


def test_decoded_drive_with_columns_yml(taycan):
    _, camp, truth = taycan
    cols = yaml.safe_load((camp / "decoded" / "columns.yml").read_text())
    name = next(d for d, m in truth.drives.items() if m["format"] == "decoded")
    df = pd.read_csv(camp / "decoded" / f"{name}.csv", sep=cols["csv"]["sep"])
    assert cols["time"]["origin"] == "drive_start"
    assert "altitude" in cols["signals"] and "pitch" not in cols["signals"]
    tr = truth.traces(name)
    t = df[cols["time"]["column"]].to_numpy()
    cur = cols["signals"]["hv_battery_current"]
    i = df[cur["column"]].to_numpy() * cur["scale"]
    assert cur["scale"] == -1.0
    assert np.median(np.abs(i - np.interp(t, tr.time_s, tr.battery_current_a))) < 1.0
    aux = cols["signals"]["dcdc_power_hv"]
    p = df[aux["columns"]].sum(axis=1).to_numpy() * aux["scale"]
    assert np.median(np.abs(p - np.interp(t, tr.time_s, tr.aux_power_w))) < 20
    dy = yaml.safe_load((camp / "drives.yml").read_text())
    assert "start" in dy[name]


def test_dropout_and_duplicates(taycan):
    _, camp, truth = taycan
    drop = [d for d, m in truth.drives.items() if (m["recording"] or {}).get("dropout")]
    dup = [d for d, m in truth.drives.items() if (m["recording"] or {}).get("n_duplicates")]
    assert drop and dup
    ts = read_recording(camp / truth.drives[drop[0]]["file"]).frames.timestamp_s
    assert np.max(np.diff(ts)) >= 2.0
    ts = read_recording(camp / truth.drives[dup[0]]["file"]).frames.timestamp_s
    assert (np.diff(ts) == 0).sum() >= truth.drives[dup[0]]["recording"]["n_duplicates"]


def test_reference_folder(taycan):
    _, camp, truth = taycan
    rl = yaml.safe_load((camp / "reference" / "road_load.yml").read_text())
    assert {"very_low", "low", "medium", "high", "normal", "certificate", "epa"} <= set(rl)
    assert rl["high"]["v_max_kmh"] == 95 and rl["low"]["v_max_kmh"] == 160
    for lvl, model in truth.road_load.items():
        v = np.arange(15, rl[lvl]["v_max_kmh"] + 1)
        lab = rl[lvl]["f0"] + rl[lvl]["f1"] * v + rl[lvl]["f2"] * v * v
        dev = np.abs(lab - model.force_n(v)) / model.force_n(v)
        assert 0.0 < dev.max() < 0.12  # a realistic lab deviation, never the exact truth
    for gear in (1, 2):
        eff = pd.read_csv(camp / "reference" / f"efficiency_gear{gear}.csv")
        assert list(eff.columns) == ["motor_speed_rpm", "motor_torque_nm", "efficiency"]
        true = truth.efficiency(gear, eff.motor_speed_rpm, eff.motor_torque_nm)
        assert np.nanmean(np.abs(eff.efficiency - true)) < 0.005
    sh = pd.read_csv(camp / "reference" / "shift_strategy.csv")
    assert list(sh.columns) == ["drive_mode", "direction", "vehicle_speed_kmh", "motor_torque_nm"]
    pd.testing.assert_frame_equal(sh, truth.shift_lines, check_dtype=False)


def test_true_reference_road_load_is_the_lab_file_without_its_deviation(variant, taycan):
    """What the accuracy matrix uses to split the cycle figure: with the generator's laboratory
    deviation switched off, its reference file IS the true reference (levels and the refitted
    auto-levelling compound); with the deviation on, the two differ."""
    from onroad.sample.scoring import true_reference_road_load

    over = {"reference": {"lab_sigma_rel": {"f0": 0.0, "f1": 0.0, "f2": 0.0}}}
    _, camp, truth = variant("taycan_2gear", seed=3, scale=0.1, overrides=over)
    lab = yaml.safe_load((camp / "reference" / "road_load.yml").read_text())
    true = true_reference_road_load(truth, lab)
    assert set(true) == set(lab) and "normal" in true
    for name in [*truth.road_load, "normal"]:
        v = np.arange(true[name]["v_min_kmh"], true[name]["v_max_kmh"] + 1.0)
        f_lab = lab[name]["f0"] + lab[name]["f1"] * v + lab[name]["f2"] * v * v
        f_true = true[name]["f0"] + true[name]["f1"] * v + true[name]["f2"] * v * v
        assert np.abs(f_lab - f_true).max() < 0.05, name  # the file rounds to 0.01 N etc.
    assert true["epa"] == lab["epa"]

    _, camp, truth = taycan
    lab = yaml.safe_load((camp / "reference" / "road_load.yml").read_text())
    true = true_reference_road_load(truth, lab)
    assert any(abs(true[k]["f0"] - lab[k]["f0"]) > 0.5 for k in truth.road_load)
