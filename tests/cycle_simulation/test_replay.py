"""Replay validation on synthetic drives with a known truth: recovery and attribution."""

from __future__ import annotations

import numpy as np
import pytest

from .cs_synthetic import IDLE_POWER_W, estimated_parameters, make_vehicle, runs, synthetic_primary
from onroad.pipelines.cycle_simulation.nodes import DRIVE_REPLAY_COLUMNS, replay_drives


def _run(primary, sim, replay, est, run_table=None, drives_meta=None):
    run_table = runs(est) if run_table is None else run_table
    return replay_drives(primary, make_vehicle(2), est, run_table, sim, replay,
                         drives_meta=drives_meta)[:3]


def test_replay_with_true_parameters_matches_measured_energy(primary, simulation_params, replay_params):
    table, details, summary = _run(primary, simulation_params, replay_params, estimated_parameters())
    assert list(table.columns) == list(DRIVE_REPLAY_COLUMNS)
    assert len(table) == 3
    assert table["error_pct"].abs().max() < 1.0
    assert (details["n_gap_samples_skipped"] == 30).all()
    assert (details["grade_source"] == "altitude").all() and details["in_headline"].all()
    assert (details["gear_agreement_pct"] > 97).all()
    assert details["idle_power_w"].iloc[0] == pytest.approx(IDLE_POWER_W)
    stats = dict(zip(summary["statistic"], summary["value"]))
    assert stats["n_drives"] == 3
    assert abs(stats["mean_error_pct"]) < 1.0


def test_replay_attributes_a_road_load_error_to_the_road_load(primary, simulation_params, replay_params):
    _, details, _ = _run(primary, simulation_params, replay_params, estimated_parameters(rl_scale=1.10))
    assert (details["error_pct"] > 2.0).all()
    assert (details["dominant_parameter"] == "road_load").all()
    total = details[["error_shift_strategy_pct", "error_road_load_pct", "error_efficiency_map_pct"]].sum(axis=1)
    np.testing.assert_allclose(total, details["error_pct"], rtol=1e-9)
    assert details["error_efficiency_map_pct"].abs().max() < 1.0


def test_replay_attributes_a_map_error_to_the_efficiency_map(primary, simulation_params, replay_params):
    _, details, _ = _run(primary, simulation_params, replay_params, estimated_parameters(eta_shift=-0.04))
    assert (details["dominant_parameter"] == "efficiency_map").all()
    assert (details["error_efficiency_map_pct"] > 2.0).all()
    assert details["error_road_load_pct"].abs().max() < 1.5


def test_replay_of_a_drive_without_altitude_uses_zero_grade_and_says_so(primary, simulation_params, replay_params):
    p = primary.copy()
    p["altitude_m"] = np.nan
    table, details, summary = _run(p, simulation_params, replay_params, estimated_parameters())
    assert (details["grade_source"] == "none").all()
    assert not table["in_headline"].any()  # reported, but not in the headline figure
    stats = dict(zip(summary["statistic"], summary["value"]))
    assert stats["n_drives_headline"] == 0 and stats["n_drives_no_grade"] == 3
    assert "headline_mean_abs_error_pct" not in stats


def test_a_drive_declared_flat_counts_in_the_headline(primary, simulation_params, replay_params):
    p = primary.copy()
    p["altitude_m"] = np.nan
    meta = {"drive_001": {"road_grade": "flat"}}
    table, _, summary = _run(p, simulation_params, replay_params, estimated_parameters(),
                             drives_meta=meta)
    src = dict(zip(table["drive"], table["grade_source"]))
    assert src == {"drive_000": "none", "drive_001": "flat", "drive_002": "none"}
    assert table.set_index("drive")["in_headline"].to_dict() == {
        "drive_000": False, "drive_001": True, "drive_002": False}
    stats = dict(zip(summary["statistic"], summary["value"]))
    headline = table.loc[table["in_headline"], "error_pct"].abs().mean()
    assert stats["headline_mean_abs_error_pct"] == pytest.approx(headline)


def test_replay_skips_drives_of_modes_without_parameters(primary, simulation_params, replay_params):
    """A drive whose mode has no run (no parameters could be chosen) is left out."""
    est = estimated_parameters()
    table, details, summary = _run(primary, simulation_params, replay_params, est,
                                   runs(est, modes=("sport",)))
    assert table.empty and details.empty


def test_replay_without_idle_power_misses_the_standby_energy(primary, simulation_params, replay_params):
    replay = {**replay_params, "idle_power_w": 0.0}
    _, details, _ = _run(primary, simulation_params, replay, estimated_parameters())
    _, with_idle, _ = _run(primary, simulation_params, replay_params, estimated_parameters())
    assert (details["error_pct"] < with_idle["error_pct"] - 0.3).all()


def test_drivetrain_loss_is_recovered_from_the_campaign_and_closes_the_gap(simulation_params, replay_params):
    """Truth with a gearbox (mesh 0.98, drag 0.6 N m) between wheel and logged torque: without a
    loss model the replay underestimates; the loss fitted on the other drives closes the gap."""
    primary = synthetic_primary(3, gearbox=(0.98, 0.6))
    _, plain, _ = _run(primary, simulation_params, replay_params, estimated_parameters())
    assert (plain["error_pct"] < -1.5).all()
    replay = {**replay_params, "drivetrain_loss": "estimate"}
    _, fitted, summary = _run(primary, simulation_params, replay, estimated_parameters())
    assert fitted["error_pct"].abs().max() < 0.7
    stats = dict(zip(summary["statistic"], summary["value"]))
    # driving slope g / eta = 1 / 0.98 (no lift-off regeneration without the brake here)
    assert stats["drivetrain_loss.torque_gain"] / stats["drivetrain_loss.gearbox_efficiency"] == \
        pytest.approx(1 / 0.98, abs=0.006)
    assert stats["drivetrain_loss.rotor_inertia_kgm2"] < 0.01
    # k-fold by drive: each drive's loss comes from the others (so they differ slightly)
    assert fitted["torque_gain"].nunique() == 3


def test_gnss_altitude_noise_does_not_become_replayed_energy(primary, simulation_params,
                                                             replay_params):
    """0.3 m of white GNSS altitude noise at 10 Hz (a quiet receiver) must not move the replay:
    the climbing force enters every interval and its noise does not cancel in energy (driving
    costs 1/eta, braking returns less). Differencing consecutive samples of the smoothed altitude
    made ~1 % grade noise of it, up to +5.2 % of energy on these drives; the slope over 200 m of
    road keeps the replay within 0.5 % of the noiseless one and the interval grade within 0.2 %."""
    from onroad.simulation.replay_intervals import prepare_drive
    from .cs_synthetic import TRUE_ROAD_LOAD

    rng = np.random.default_rng(7)
    noisy = primary.assign(altitude_m=primary["altitude_m"] + rng.normal(0.0, 0.3, len(primary)))
    est = estimated_parameters()
    clean = _run(primary, simulation_params, replay_params, est)[1].set_index("drive")
    loud = _run(noisy, simulation_params, replay_params, est)[1].set_index("drive")
    shift = loud["error_pct"] - clean["error_pct"]
    assert shift.abs().max() < 0.5, shift.to_dict()
    assert clean["error_pct"].abs().max() < 1.0
    for drive in ("drive_001", "drive_002"):
        grades = [prepare_drive(p[p["drive"] == drive], TRUE_ROAD_LOAD["medium"], {},
                                replay_params, 2).kin.grade_rad for p in (primary, noisy)]
        moving = prepare_drive(primary[primary["drive"] == drive], TRUE_ROAD_LOAD["medium"], {},
                               replay_params, 2).kin.speed_kmh > 10.0
        rms = np.sqrt(np.mean((grades[1] - grades[0])[moving] ** 2))
        assert rms < 0.002, (drive, rms)


def test_can_speed_noise_does_not_become_replayed_energy(primary, simulation_params,
                                                         replay_params):
    """0.1 km/h of white noise on a 10 Hz CAN speed is 0.4 m/s^2 of acceleration noise per
    interval (1000 N on these cars): its driving half costs energy that its braking half does
    not return. With the conf's speed smoothing (``replay.smoothing``) the replay stays within
    1 % of the noiseless one; without smoothing it is off by more than 5 %."""
    from onroad.project_config import project_parameters

    rng = np.random.default_rng(11)
    speed = primary["vehicle_speed_kmh"]
    noisy = primary.assign(vehicle_speed_kmh=(speed + rng.normal(0.0, 0.1, len(primary)))
                           .where(speed > 0, speed).clip(lower=0.0))
    est = estimated_parameters()
    conf = {**replay_params,
            "smoothing": project_parameters()["cycle_simulation"]["replay"]["smoothing"]}
    base = _run(primary, simulation_params, conf, est)[1].set_index("drive")["error_pct"]
    smoothed = _run(noisy, simulation_params, conf, est)[1].set_index("drive")["error_pct"]
    raw = _run(noisy, simulation_params, replay_params, est)[1].set_index("drive")["error_pct"]
    assert base.abs().max() < 1.0
    assert (smoothed - base).abs().max() < 1.0, (smoothed - base).to_dict()
    assert (raw - base).abs().min() > 5.0, (raw - base).to_dict()


def test_drives_are_replayed_at_the_weighed_mass_not_the_test_mass(primary, simulation_params,
                                                                   replay_params):
    """The cycles run at the test mass TM; the campaign's own drives were driven at m_av, the
    mean of vehicle.yml's weighings. Here TM is 3 % below the mass the drives were simulated
    with: with the weighings the replay stays within 1 % and the details name the mass; with
    TM alone every acceleration and climb is 3 % short, and every drive replays lower (by
    0.25-0.55 % here, where regeneration returns most of the inertial energy; the loss fit of
    the sample campaigns took the difference up as a torque gain of 4-6 %)."""
    est = estimated_parameters()
    true_mass = make_vehicle(2)["test_mass_kg"]

    def replay(**masses):
        vehicle = {**make_vehicle(2), "test_mass_kg": true_mass / 1.03, **masses}
        return replay_drives(primary, vehicle, est, runs(est), simulation_params, replay_params)[1]

    weighed = replay(test_mass_before_kg=true_mass, test_mass_after_kg=true_mass)
    assert weighed["error_pct"].abs().max() < 1.0
    assert weighed["mass_kg"].iloc[0] == pytest.approx(true_mass)
    nominal = replay()
    assert nominal["mass_kg"].iloc[0] == pytest.approx(true_mass / 1.03)
    assert (weighed["error_pct"] - nominal["error_pct"]).min() > 0.2


def test_the_summary_gives_each_loss_parameters_range_over_the_folds(caplog):
    """A drag the folds put anywhere between 2.9 and 6.0 N m (a short winter campaign) is not
    determined by the campaign: the summary gives the range and the log says so; an efficiency
    the folds agree on passes silently."""
    import logging
    import pandas as pd
    from onroad.simulation.replay import loss_fold_ranges

    details = pd.DataFrame({"gearbox_drag_nm": [2.9, 6.0, 5.1],
                            "gearbox_efficiency": [0.97, 0.98, 0.975]})
    overall = {"drivetrain_loss.gearbox_drag_nm": 2.8,
               "drivetrain_loss.gearbox_efficiency": 0.975}
    with caplog.at_level(logging.WARNING):
        out = loss_fold_ranges(details, overall)
    assert out["drivetrain_loss.gearbox_drag_nm.fold_min"] == 2.9
    assert out["drivetrain_loss.gearbox_drag_nm.fold_max"] == 6.0
    assert out["drivetrain_loss.gearbox_efficiency.fold_max"] == 0.98
    assert "torque_gain" not in " ".join(out)
    warned = [r.getMessage() for r in caplog.records]
    assert len(warned) == 1 and "gearbox_drag_nm" in warned[0] and "does not determine" in warned[0]


def test_the_can_speed_is_scaled_by_the_gnss_speed(primary, simulation_params, replay_params):
    """A CAN speed reading 1.5 % high (a nominal rolling radius; the GNSS speed has no such
    bias) scales every replayed term: ~+3 % of energy. The campaign's scale median(v_CAN /
    v_GNSS) is found within 0.05 % and divided out (replay within 1 %); ``method: none`` keeps
    the error; without a GNSS speed the CAN speed is used as logged and the details say 1."""
    est = estimated_parameters()
    biased = primary.assign(speed_gnss_kmh=primary["vehicle_speed_kmh"],
                            vehicle_speed_kmh=primary["vehicle_speed_kmh"] * 1.015)
    scaled = _run(biased, simulation_params, replay_params, est)[1]
    assert scaled["can_speed_scale"].iloc[0] == pytest.approx(1.015, abs=5e-4)
    assert scaled["error_pct"].abs().max() < 1.0
    off = {**replay_params, "can_speed_scale": {"method": "none"}}
    raw = _run(biased, simulation_params, off, est)[1]
    assert (raw["error_pct"] > 2.0).all(), raw["error_pct"].to_dict()
    no_gnss = _run(biased.assign(speed_gnss_kmh=np.nan), simulation_params, replay_params, est)[1]
    assert (no_gnss["can_speed_scale"] == 1.0).all()
    assert np.allclose(no_gnss["error_pct"], raw["error_pct"])


def test_a_can_speed_in_the_wrong_unit_is_named_not_scaled_away():
    """A CAN speed in mph against a GNSS speed in km/h reads -38 %: a mapping error, not a wheel
    bias. It is not divided out, and the note says what to check; too few GNSS samples, or an
    unknown method, say so too."""
    import pandas as pd
    from onroad.simulation.speed_scale import can_speed_scale

    v = np.linspace(25.0, 120.0, 2000)
    scale, note = can_speed_scale(pd.DataFrame({"vehicle_speed_kmh": v / 1.609344,
                                                "speed_gnss_kmh": v}))
    assert scale == 1.0 and "-37.9 %" in note and "mapping error" in note
    short = pd.DataFrame({"vehicle_speed_kmh": v[:100], "speed_gnss_kmh": v[:100]})
    assert can_speed_scale(short) == (1.0, can_speed_scale(short)[1])
    assert "100 samples" in can_speed_scale(short)[1]
    with pytest.raises(ValueError, match="can_speed_scale.method"):
        can_speed_scale(short, {"method": "wheel"})
