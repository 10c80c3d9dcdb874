"""Seeds, explicit values, the ambient days and the named variants (onroad.sample.variants):
each has its documented property in the written campaign."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from onroad.can.io import read_recording
from onroad.sample import SampleError, generate_campaign
from onroad.sample.difficulty import PARAMETERS, draw_campaign, draw_drive
from onroad.sample.variants import VARIANTS, deep_merge

from sample_testlib import decode_drive, on_truth_time


def test_different_seeds_give_different_draws(presets):
    section = presets["taycan_2gear"]["difficulty"]
    modes = ["normal", "sport"]
    draws = [draw_campaign(section, seed, modes) for seed in range(5)]
    drives = [draw_drive(section, seed, 1) for seed in range(5)]
    n_abs = 0
    for p in PARAMETERS:
        spec = section[p.path.split(".")[0]][p.path.split(".")[1]]
        if p.scope == "episode" or not (isinstance(spec, list) or "abs" in spec):
            continue
        values = [d.get(p.path, d.get(f"{p.path}@normal", x.get(p.path)))
                  for d, x in zip(draws, drives)]
        assert len(set(values)) == 5, p.path
        if isinstance(spec, list):
            assert all(spec[0] <= v <= spec[1] for v in values), p.path
        else:  # a magnitude with a random sign: never negligible
            n_abs += 1
            assert all(spec["abs"][0] <= abs(v) <= spec["abs"][1] for v in values), p.path
    assert n_abs >= 3
    assert draws[0] == draw_campaign(section, 0, modes)  # deterministic


def test_seeds_make_different_campaigns(variant, tiny):
    a = variant("tiny", seed=3, scale=0.5, table=tiny)[2]
    b = variant("tiny", seed=4, scale=0.5, table=tiny)[2]
    for key in ("sensors.steering_offset_deg", "sensors.speed_latency_s", "ambient.k0_per_k",
                "drivetrain.mesh_loss", "motor.copper_scale"):
        assert a.draws[key] != b.draws[key]
    assert not a.conditions.ambient_temperature_c.equals(b.conditions.ambient_temperature_c)
    # the motor + inverter map differs per seed
    assert abs(float(a.efficiency(1, 6000, 100)) - float(b.efficiency(1, 6000, 100))) > 1e-3


def test_explicit_values_override_the_ranges(variant, tiny):
    over = {"difficulty": {
        "sensors": {"steering_offset_deg": 1.25, "torque_gain_error": 0.015,
                    "speed_latency_s": 0.05},
        "ambient": {"temperature_c": 7.5, "pressure_kpa": 98.0, "logging": "can"},
        "driver": {"recuperation": "high", "steering_correction_deg": 0.0},
        "anemometer": {"fitted": False}}}
    s, camp, truth = variant("tiny", variant="neutral", seed=5, scale=0.5, overrides=over,
                             table=tiny)
    assert truth.steering_offset_deg == 1.25 and truth.torque_gain == 1.015
    assert truth.speed_latency_s == 0.05 and truth.variants == ["neutral"]
    assert (truth.conditions.ambient_temperature_c == 7.5).all()
    assert (truth.conditions.ambient_pressure_kpa == 98.0).all()
    assert set(truth.recuperation.values()) == {"high"}
    assert (truth.conditions.ambient_source == "can").all()
    # neutral elsewhere: no speed bias, nominal mass, no drafting
    assert truth.speed_bias == 0.0 and truth.test_mass_kg == truth.nominal_test_mass_kg
    assert "test_mass_before_kg" not in yaml.safe_load((camp / "vehicle.yml").read_text())
    for d in truth.drives:  # the isolated offset is exactly what the logged angle shows
        sig = decode_drive(camp, truth, d)["steering_wheel_angle"]
        tr = truth.traces(d)
        kappa = np.interp(on_truth_time(sig, truth, d), tr.time_s, tr.curvature_per_m)
        assert np.mean(sig.values[np.abs(kappa) < 1e-7]) == pytest.approx(1.25, abs=0.03)
        assert (truth.traces(d).drafting_share == 0).all()


def test_winter_and_summer_days_differ_only_by_the_day(variant, tiny):
    """Same seed, 5 degC / 96 kPa vs 30 degC / 101 kPa: the same vehicle draws; f0 at 5 degC
    exceeds f0 at 30 degC by the K0 law, f2 follows the air density, and the logged torque at
    the same cruise speeds shows the harder rolling in the cold."""
    w = variant("tiny", variant="winter_day", seed=2, scale=1.0, table=tiny)
    s = variant("tiny", variant="summer_day", seed=2, scale=1.0, table=tiny)
    (_, wc, wt), (_, sc, st) = w, s
    assert wt.draws == st.draws
    assert ((wt.conditions.ambient_temperature_c - 5.0).abs() <= 1.0).all()
    assert ((st.conditions.ambient_pressure_kpa - 101.0).abs() <= 0.3).all()
    k0 = wt.k0_per_k
    cold, warm = wt.road_load_at("medium", 5.0, 96.0), st.road_load_at("medium", 30.0, 101.0)
    assert cold.f0_n / warm.f0_n == pytest.approx((1 + k0 * 10.0) / (1 - k0 * 15.0), rel=1e-9)
    assert cold.f2_n_per_kmh2 / warm.f2_n_per_kmh2 == pytest.approx(
        (96.0 / 278.15) / (101.0 / 303.15), rel=1e-9)
    for d in wt.drives:
        ratio = wt.drive_road_load(d, "medium").f0_n / st.drive_road_load(d, "medium").f0_n
        tw = wt.drives[d]["conditions"]["ambient_temperature_c"]
        ts = st.drives[d]["conditions"]["ambient_temperature_c"]
        assert ratio == pytest.approx((1 + k0 * (ts - 20)) / (1 + k0 * (tw - 20)), rel=1e-5)
    cruise = next(d for d, m in wt.drives.items() if m["template"]["kind"] == "cruise")
    med = {}
    for name, (camp, truth) in {"winter": (wc, wt), "summer": (sc, st)}.items():
        tq = decode_drive(camp, truth, cruise)["rear_motor_torque"]
        t = on_truth_time(tq, truth, cruise)
        segs = [x for x in truth.drives[cruise]["segments"] if x["kind"] == "cruise"]
        sel = np.zeros(t.shape, bool)
        for x in segs:
            sel |= (t > x["t_start_s"] + 5) & (t < x["t_end_s"])
        med[name] = float(np.mean(tq.values[sel]))
    r = wt.wheel_radius_m / wt.gear_ratios[0]
    expected = (wt.drive_road_load(cruise, "medium").force_n(55.0)
                - st.drive_road_load(cruise, "medium").force_n(55.0)) * r * wt.torque_gain
    assert med["winter"] - med["summer"] == pytest.approx(expected, rel=0.3)


def test_one_level_one_mode_and_no_steering(variant):
    s, camp, truth = variant("taycan_2gear", variant="one_level_one_mode+no_steering", seed=1)
    assert truth.variants == ["one_level_one_mode", "no_steering"]
    assert list(truth.road_load) == ["low"] and truth.levelling_rule is None
    assert set(truth.shift_lines.drive_mode) == {"normal"}
    dbc = next((camp / "can").glob("*.dbc")).read_text()
    smap = yaml.safe_load((camp / "can" / "signal_map.yml").read_text())
    assert "LWI_Lenkradwinkel" not in dbc and "steering_wheel_angle" not in smap
    levels, modes = set(), set()
    for d, m in truth.drives.items():
        if m["format"] == "decoded":
            cols = yaml.safe_load((camp / "decoded" / "columns.yml").read_text())
            assert "steering_wheel_angle" not in cols["signals"]
            continue
        sig = decode_drive(camp, truth, d)
        assert "steering_wheel_angle" not in sig
        levels |= set(np.unique(sig["suspension_level"].values))
        modes |= set(np.unique(sig["drive_mode"].values))
    assert levels == {"low"} and modes == {"normal"}


def test_no_coastdowns_and_few_shifts(variant):
    s, camp, truth = variant("taycan_2gear", variant="no_coastdowns+few_shifts", seed=2)
    assert "coastdown" not in set(truth.scenarios.kind)
    assert not any(truth.traces(d).neutral.any() for d in truth.drives)
    ev = truth.shift_events
    assert ((ev.drive_mode == "sport_plus") & (ev.kind == "up")).sum() == 3
    d = next(d for d, m in truth.drives.items() if m["drive_mode"] == "sport_plus")
    gear = decode_drive(camp, truth, d)["gear_selected"].values
    assert int(np.sum((gear[1:] == 2) & (gear[:-1] == 1))) == 3   # three upshifts on CAN
    assert len([m for m in truth.drives.values() if m["drive_mode"] == "sport_plus"]) == 1


def test_few_shifts_stays_three_at_any_scale(presets):
    from onroad.sample.campaign import plan_drives, resolve_preset

    p = resolve_preset("taycan_2gear", presets, "few_shifts")
    plan = plan_drives(p, 3.0)
    sp = [spec for _, spec, _ in plan if spec.get("mode") == "sport_plus"]
    assert len(sp) == 1 and sp[0]["passes"] == 3 and sp[0]["exact"]


def test_decoded_only(variant):
    s, camp, truth = variant("compact_bev_1gear", variant="decoded_only", seed=1, scale=0.2)
    assert not (camp / "can").exists()
    assert set(s.formats.values()) == {"decoded"}
    for d, m in truth.drives.items():
        assert m["file"] == f"decoded/{d}.csv" and (camp / m["file"]).is_file()
    dy = yaml.safe_load((camp / "drives.yml").read_text())
    assert all("ambient_temperature_c" in v for v in dy.values())  # no CAN: drives.yml has it


def test_gnss_export_gives_the_compact_family_a_grade_source(variant):
    """The compact family has no IMU; with ``gnss_export`` every drive has its IMU/GNSS export
    (the real campaign's shape: a logger with GNSS on a single-speed car), and the vehicle is
    the same seed's."""
    base = variant("compact_bev_1gear", seed=1, scale=0.2)
    s, camp, truth = variant("compact_bev_1gear", variant="gnss_export+no_coastdowns", seed=1,
                             scale=0.2)
    assert not (base[1] / "imu").exists()
    assert truth.drives and all(m["imu"] for m in truth.drives.values())
    assert all(m["template"]["kind"] != "coastdown" for m in truth.drives.values())
    for d in truth.drives:
        head = (camp / "imu" / f"{d}.csv").read_text().splitlines()[0]
        assert "altitude" in head and "pitch" in head, head
    assert truth.draws == base[2].draws  # the vehicle and the sensors are the seed's


def test_variant_errors_and_deep_merge(tmp_path, presets):
    with pytest.raises(SampleError, match="Unknown sample variant 'nope'"):
        generate_campaign("taycan_2gear", tmp_path / "c", tmp_path / "t", variant="nope",
                          presets=presets, progress=False)
    with pytest.raises(SampleError, match="few_shifts needs a two-gear preset"):
        generate_campaign("compact_bev_1gear", tmp_path / "c", tmp_path / "t",
                          variant="few_shifts", presets=presets, progress=False)
    bad = {"difficulty": {"sensors": {"steering_ofset_deg": 1.0}}}
    with pytest.raises(SampleError, match="steering_ofset_deg.*close matches.*steering_offset_deg"):
        generate_campaign("taycan_2gear", tmp_path / "c", tmp_path / "t", overrides=bad,
                          presets=presets, progress=False)
    with pytest.raises(SampleError, match=r"\[lo, hi\]"):
        generate_campaign("taycan_2gear", tmp_path / "c", tmp_path / "t", presets=presets,
                          overrides={"difficulty": {"sensors": {"speed_bias": [0.02, 0.01]}}},
                          progress=False)
    assert not (tmp_path / "c").exists()
    assert deep_merge({"a": {"b": 1, "c": [1]}}, {"a": {"c": [2]}}) == {"a": {"b": 1, "c": [2]}}
    assert set(VARIANTS) >= {"one_level_one_mode", "no_coastdowns", "no_steering", "few_shifts",
                             "decoded_only", "neutral", "winter_day", "summer_day"}


def test_compact_family_uses_another_dbc_style(compact):
    """Motorola byte order and other names, tied to the canonical names by the written map;
    the project's vectorised decoder agrees with cantools frame by frame."""
    import cantools

    _, camp, truth = compact
    dbc_path = camp / "can" / "vehicle_can.dbc"
    db = cantools.database.load_file(dbc_path)
    assert {s.byte_order for m in db.messages for s in m.signals} == {"big_endian"}
    smap = yaml.safe_load((camp / "can" / "signal_map.yml").read_text())
    assert smap["vehicle_speed"] == "VehDyn_1.VehSpd"
    d = "drive_002"
    frames = read_recording(camp / truth.drives[d]["file"]).frames
    sig = decode_drive(camp, truth, d)
    msg = db.get_message_by_name("VehDyn_1")
    rows = np.flatnonzero(frames.arbitration_id == msg.frame_id)[:50]
    ref = [msg.decode(bytes(frames.data[k][:8]))["VehSpd"] for k in rows]
    np.testing.assert_allclose(sig["vehicle_speed"].values[:50], ref, atol=1e-9)
    assert set(np.unique(sig["drive_mode"].values)) == {"normal"}


def test_charging_stop_feeds_the_battery_at_standstill(variant):
    """``charging_stop``: the first everyday drive stops for 5 min at an 11 kW charger; the
    battery current is negative (charging) there and the state of charge rises, with the
    vehicle at standstill; the other drives have no charger."""
    _, _, truth = variant("compact_bev_1gear", variant="charging_stop", seed=1, scale=0.2)
    mixed = [d for d, m in truth.drives.items() if m["template"]["kind"] == "mixed"]
    for d in truth.drives:
        tr = truth.traces(d)
        at = tr["charging_power_w"].to_numpy() > 0
        if d != mixed[0]:
            assert not at.any()
            continue
        dt = float(np.median(np.diff(tr["time_s"])))
        assert at.sum() * dt == pytest.approx(300.0, abs=1.0)
        assert tr["charging_power_w"].max() == pytest.approx(11_000.0)
        assert (tr.loc[at, "speed_kmh"] == 0.0).all()
        full = tr["charging_power_w"].to_numpy() >= 11_000.0
        assert (tr.loc[full, "battery_current_a"] < -10.0).all()
        soc = tr.loc[at, "soc_pct"].to_numpy()
        assert soc[-1] - soc[0] > 0.5  # 0.9 kWh into the battery


def test_coupled_neutral_turns_the_motor_and_brakes_the_coasting_car(variant):
    """``coupled_neutral``: in neutral the motor follows the wheels and its spin loss acts (none
    when decoupled); the preset's road load stays the truth (it holds that loss)."""
    _, _, plain = variant("compact_bev_1gear", seed=1, scale=0.2)
    _, _, coupled = variant("compact_bev_1gear", variant="coupled_neutral", seed=1, scale=0.2)
    assert plain.road_load["medium"] == coupled.road_load["medium"]
    coast = [d for d, m in coupled.drives.items() if m["template"]["kind"] == "coastdown"][0]
    for truth, turns in ((plain, False), (coupled, True)):
        tr = truth.traces(coast)
        n = tr[tr["neutral"] & (tr["speed_kmh"] > 30.0)]
        ratio, r = 11.53, 0.342
        wheel_rpm = n["speed_kmh"] / 3.6 / r * ratio * 60.0 / (2.0 * np.pi)
        following = np.abs(n["motor_speed_rpm"] - wheel_rpm) < 0.01 * wheel_rpm
        assert following.mean() > 0.99 if turns else following.mean() < 0.2
        assert (n["drivetrain_loss_torque_nm"] > 0.05).all() if turns else \
            (n["drivetrain_loss_torque_nm"] == 0.0).all()


def test_everyday_trips_is_a_public_dataset_export(variant, tmp_path, presets):
    """``everyday_trips``: six everyday trips as decoded CSV with the logged columns of a
    public logger dataset (no gear, neutral, brake, steering, motor speed or DCDC column;
    heating, air conditioning and elevation present); two-gear presets are refused."""
    _, camp, truth = variant("compact_bev_1gear", variant="everyday_trips", seed=1, scale=0.2)
    assert not (camp / "can").exists()
    assert [m["template"]["kind"] for m in truth.drives.values()] == ["mixed"] * 6
    cols = yaml.safe_load((camp / "decoded" / "columns.yml").read_text())
    assert set(cols["signals"]) == {"vehicle_speed", "rear_motor_torque", "accelerator_pedal",
                                    "hv_battery_current", "hv_battery_voltage",
                                    "hv_battery_soc", "dcdc_power_hv", "altitude"}
    assert cols["signals"]["dcdc_power_hv"]["columns"] == ["AirCon Power [kW]",
                                                           "Heating Power CAN [kW]"]
    head = (camp / "decoded" / "drive_001.csv").read_text().splitlines()[0].split(";")
    assert "DCDC Power [kW]" not in head and "Elevation [m]" in head
    with pytest.raises(SampleError, match="everyday_trips needs a single-speed preset"):
        generate_campaign("taycan_2gear", tmp_path / "c", tmp_path / "t",
                          variant="everyday_trips", presets=presets, progress=False)
