"""Each mechanism of the replay on synthetic drives whose truth is known: the recuperation
setting read from the log, the estimated brake blending, the auxiliary power, k-fold
independence of the fitted parameters, and a deliberately wrong road load that the replay
detects instead of absorbing it into the drivetrain loss."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from .cs_synthetic import estimated_parameters, make_vehicle, runs, synthetic_primary, true_share
from onroad.pipelines.cycle_simulation.replay_nodes import replay_drives
from onroad.simulation.blending import RegenBlend

LIFTOFFS = (0.0, 300.0, 1100.0)


def _replay(primary, sim, replay, est=None, meta=None, calibration=None):
    est = est if est is not None else estimated_parameters()
    return replay_drives(primary, make_vehicle(2), est, runs(est), sim, replay, drives_meta=meta,
                         power_calibration=calibration)


def _stats(summary: pd.DataFrame) -> dict:
    return dict(zip(summary["statistic"], summary["value"]))


def test_each_drives_recuperation_setting_is_read_from_its_log(simulation_params, replay_params):
    primary = synthetic_primary(3, liftoffs=LIFTOFFS)
    _, details, _, _ = _replay(primary, simulation_params, replay_params)
    got = details.set_index("drive")
    assert got.loc["drive_000", "recuperation"] == "off"
    assert got.loc["drive_000", "liftoff_force_n"] < 30.0
    for drive, truth in (("drive_001", 300.0), ("drive_002", 1100.0)):
        assert got.loc[drive, "recuperation"] == "on"
        assert got.loc[drive, "liftoff_force_n"] == pytest.approx(truth, rel=0.1)


def test_brake_blending_is_estimated_and_closes_the_gap(simulation_params, replay_params):
    """Braking regenerates only ``true_share`` of the demand: replaying as if all of it were
    regenerated underestimates every drive; the blending estimated on the other drives
    recovers the share and the energy."""
    primary = synthetic_primary(5, liftoffs=LIFTOFFS, blend=True)
    none = {**replay_params, "blending": {"method": "none"}}
    _, plain, _, _ = _replay(primary, simulation_params, none)
    assert (plain["error_pct"] < -8.0).all()
    _, fitted, _, table = _replay(primary, simulation_params, replay_params)
    assert fitted["error_pct"].abs().max() < 2.0  # cells of 0.5 m/s^2 on a steep share
    blend = RegenBlend.from_frame(table)
    b = np.array([0.25, 0.75, 1.25, 1.75, 0.75, 0.75])
    v = np.array([50.0, 90.0, 50.0, 70.0, 6.0, 10.0])
    populated = table.set_index(["decel_mps2", "speed_kmh"])["n_intervals"]
    assert populated.loc[(1.75, 70.0)] > 0 and populated.loc[(0.75, 10.0)] > 0
    np.testing.assert_allclose(blend.share_at(b, v), true_share(b, v), atol=0.1)


def test_brake_blending_is_estimated_without_a_brake_signal(simulation_params, replay_params):
    """A log without the brake pedal (public datasets often have none): the blending is then
    estimated over every braking demand, and the drives replay as with the pedal logged; taking
    every braking demand as regenerated (the former fallback) puts them several per cent low."""
    primary = synthetic_primary(5, blend=True)
    blind = primary.drop(columns="brake")
    _, logged, _, _ = _replay(primary, simulation_params, replay_params)
    _, fitted, _, table = _replay(blind, simulation_params, replay_params)
    _, all_regen, _, _ = _replay(blind, simulation_params,
                                 {**replay_params, "blending": {"method": "none"}})
    assert (all_regen["error_pct"] < -8.0).all()
    assert fitted["error_pct"].abs().max() < 2.0
    np.testing.assert_allclose(fitted["error_pct"], logged["error_pct"], atol=1.0)
    blend = RegenBlend.from_frame(table)
    b = np.array([0.25, 0.75, 1.25, 1.75])
    v = np.array([50.0, 90.0, 50.0, 70.0])
    np.testing.assert_allclose(blend.share_at(b, v), true_share(b, v), atol=0.1)
    # the primary table fills a brake pedal that is not logged with False; the ingestion
    # report's signals_missing tells the replay so
    never = primary.assign(brake=False)
    report = pd.DataFrame({"drive": sorted(never["drive"].unique()),
                           "signals_missing": "gear_selected;brake_pedal_activated"})
    est = estimated_parameters()
    told = replay_drives(never, make_vehicle(2), est, runs(est), simulation_params,
                         replay_params, ingestion_report=report)[1]
    np.testing.assert_allclose(told["error_pct"], fitted["error_pct"], atol=1e-6)
    _, untold, _, _ = _replay(never, simulation_params, replay_params)
    assert (untold["error_pct"] < -8.0).all()


def test_logged_heating_is_used_and_a_missing_aux_signal_is_estimated_at_standstill(
        simulation_params, replay_params):
    primary = synthetic_primary(3, heating_w=4000.0)
    _, logged, _, _ = _replay(primary, simulation_params, replay_params)
    assert (logged["aux_source"] == "logged").all()
    assert logged["error_pct"].abs().max() < 1.0
    no_aux = primary.assign(aux_power_w=np.nan)
    _, est, _, _ = _replay(no_aux, simulation_params, replay_params)
    assert (est["aux_source"] == "standstill").all()
    zero = {**replay_params, "aux_standstill_min_samples": 10**9}  # no estimate: conf 0 W
    _, conf, _, _ = _replay(no_aux, simulation_params, zero)
    assert (conf["aux_source"] == "conf").all()
    assert (conf["error_pct"] < -10.0).all()  # ~4.5 kW of heating and aux missed
    # the standstill estimate recovers most of it (heating decays along the drive: not all)
    assert (est["error_pct"].abs() < conf["error_pct"].abs() / 3).all()


def test_a_drive_is_never_replayed_with_parameters_fitted_on_itself(simulation_params, replay_params):
    """Corrupting one drive's logged torque changes the loss and blending fitted for the other
    folds but not what that drive itself is replayed with."""
    replay = {**replay_params, "drivetrain_loss": "estimate",
              "drivetrain_loss_fit": {**replay_params["drivetrain_loss_fit"], "folds": 3}}
    primary = synthetic_primary(6, gearbox=(0.98, 0.6), blend=True)
    _, clean, _, _ = _replay(primary, simulation_params, replay)
    bad = primary.copy()
    sel = bad["drive"] == "drive_000"
    bad.loc[sel, "motor_torque_nm"] *= 1.05
    _, dirty, _, _ = _replay(bad, simulation_params, replay)
    cols = ["torque_gain", "gearbox_efficiency", "gearbox_drag_nm", "rotor_inertia_kgm2"]
    c, d = clean.set_index("drive"), dirty.set_index("drive")
    fold = c.loc["drive_000", "fold"]
    same = c.index[c["fold"] == fold]
    other = c.index[c["fold"] != fold]
    pd.testing.assert_frame_equal(c.loc[same, cols], d.loc[same, cols])
    assert (c.loc[same, "fit_drives"] == 4).all()  # 6 drives, 3 folds: fitted on the other 4
    assert ((c.loc[other, cols] - d.loc[other, cols]).abs().max(axis=1) > 1e-4).all()


@pytest.mark.parametrize("scale", [1.10, 0.90])
def test_a_wrong_road_load_is_detected_not_absorbed(simulation_params, replay_params, scale):
    """The estimated road load is 10 % off (f0 and f2): with the drivetrain loss fitted on the
    campaign (gain, rotor inertia, drag apart from a road-load nuisance term), the replay still
    shows the error; a loss fitted against the estimated road load absorbs it."""
    primary = synthetic_primary(8, gearbox=(0.98, 0.6))
    replay = {**replay_params, "drivetrain_loss": "estimate"}
    _, right, _, _ = _replay(primary, simulation_params, replay)
    assert right["error_pct"].abs().max() < 1.0
    apart = right["drag_source"].str.startswith("separated").to_numpy()
    assert apart.sum() >= 6  # folds whose drives drive some speeds in both gears
    assert right.loc[apart, "gearbox_drag_nm"].between(0.45, 0.75).all()  # truth 0.6 N m
    wrong_rl = estimated_parameters(rl_scale=scale)
    _, wrong, _, _ = _replay(primary, simulation_params, replay, wrong_rl)
    sign = np.sign(scale - 1.0)
    assert (sign * wrong.loc[apart, "error_pct"] > 3.0).all()
    assert (wrong.loc[apart, "dominant_parameter"] == "road_load").all()
    assert ((wrong["torque_gain"] - right["torque_gain"])[apart].abs() < 0.01).all()
    # the former fit (drag against the estimated road load) hides the same error
    joint = {**replay, "drivetrain_loss_fit": {**replay["drivetrain_loss_fit"],
                                               "drag": "with_road_load"}}
    _, hidden, _, _ = _replay(primary, simulation_params, joint, wrong_rl)
    assert hidden["error_pct"].abs().max() < 2.0


@pytest.mark.parametrize("gain", [1.03, 0.97])
def test_the_logged_torque_goes_through_the_maps_on_their_shaft_torque_axis(
        simulation_params, replay_params, gain):
    """The torque signal reads ``gain`` x the shaft torque. The maps are on the shaft torque
    (the efficiency-map pipeline divides by its power calibration ``k``). Fed the logged torque
    as it is, the replay's map term shows the gain (~ +-2.5 % of the energy) and the drivetrain
    fit's torque gain takes it up; with the maps' calibration record, the logged torque is
    divided by the same ``k``: the map term and the error vanish, and the fitted gain loses the
    signal's part."""
    primary = synthetic_primary(6, gearbox=(0.98, 0.6), torque_gain=gain)
    replay = {**replay_params, "drivetrain_loss": "estimate"}
    _, raw, _, _ = _replay(primary, simulation_params, replay)
    assert (np.sign(gain - 1.0) * raw["error_efficiency_map_pct"] > 1.5).all()
    assert (raw["power_scale"] == 1.0).all()
    record = {"applied": True, "calibration_status": "estimated", "power_scale": gain}
    _, cal, _, _ = _replay(primary, simulation_params, replay, calibration=record)
    assert cal["error_efficiency_map_pct"].abs().max() < 0.5
    assert cal["error_pct"].abs().max() < 1.0
    # the fit keeps what is the drivetrain's (its 0.98 mesh efficiency), not the signal's gain
    assert np.allclose(cal["torque_gain"], raw["torque_gain"] / gain, rtol=0.005)
    assert np.allclose(cal["power_scale"], gain)
    # both sides of the logged shaft energy are on the shaft axis (kWh; regenerating negative)
    assert (cal["measured_mech_negative_kwh"] < -0.05).all()
    for side in ("positive", "negative"):
        assert np.allclose(cal[f"measured_mech_{side}_kwh"],
                           raw[f"measured_mech_{side}_kwh"] / gain, rtol=1e-9)


def test_the_power_scale_is_taken_only_where_it_is_the_torque_signals():
    """The calibration record gives k where a calibration was applied; for a consumer that needs
    the torque gain alone (the constant-speed wheel force) not when k rests on a motor speed
    derived from the vehicle speed (then k holds the wheel-speed bias too)."""
    from onroad.simulation.shaft_torque import on_shaft_torque_axis, power_scale_of

    for record in (None, {}, {"applied": False, "power_scale": 0.98, "note": "too few samples"}):
        k, note = power_scale_of(record)
        assert k == 1.0 and "as it is" in note
    assert "too few samples" in power_scale_of({"applied": False, "note": "too few samples"})[1]
    logged = {"applied": True, "power_scale": 0.98, "speed_source": "logged"}
    derived = {**logged, "speed_source": "derived"}
    assert power_scale_of(logged)[0] == power_scale_of(logged, torque_only=True)[0] == 0.98
    assert power_scale_of(derived)[0] == 0.98
    k, note = power_scale_of(derived, torque_only=True)
    assert k == 1.0 and "wheel-speed bias" in note
    frame = pd.DataFrame({"motor_torque_nm": [98.0, -49.0]})
    assert on_shaft_torque_axis(frame, 0.98)["motor_torque_nm"].tolist() == pytest.approx(
        [100.0, -50.0])
    assert frame["motor_torque_nm"].tolist() == [98.0, -49.0]  # the input is not changed
    with pytest.raises(ValueError, match="power_scale must be > 0"):
        on_shaft_torque_axis(frame, -1.0)


def test_contract_columns_and_the_headline(simulation_params, replay_params):
    primary = synthetic_primary(3)
    primary.loc[primary["drive"] == "drive_002", "altitude_m"] = np.nan
    table, details, summary, _ = _replay(primary, simulation_params, replay_params)
    assert list(table.columns) == ["drive", "measured_kwh", "simulated_kwh", "error_pct",
                                   "grade_source", "in_headline"]
    assert table["in_headline"].tolist() == [True, True, False]
    s = _stats(summary)
    assert s["headline_mean_abs_error_pct"] == pytest.approx(table["error_pct"][:2].abs().mean())
    assert s["mean_abs_error_no_grade_pct"] == pytest.approx(abs(table["error_pct"][2]))



@pytest.mark.parametrize("regressor, recovered", [("logged", True), ("model", False)])
def test_the_loss_slopes_are_fitted_against_the_logged_torque(simulation_params, replay_params,
                                                              regressor, recovered):
    """Errors in the demand must not enter the mesh efficiency and the torque gain. Here the
    CAN speed carries 0.1 km/h of white noise (10 Hz): the demand's acceleration term is off by
    ~100 N per 1-s row, while lift-off regeneration holds an almost constant torque. With the
    logged torque as the regressor the noise sits in the fitted quantity and the fit recovers
    mesh 0.98 / gain 1.00 within 0.5 %; with the demand as the regressor (errors in variables)
    the regenerating slope is biased and the efficiency misses by more than that."""
    primary = synthetic_primary(8, gearbox=(0.98, 0.6), liftoffs=(300.0, 600.0, 1100.0))
    rng = np.random.default_rng(3)
    speed = primary["vehicle_speed_kmh"]
    primary = primary.assign(vehicle_speed_kmh=(speed + rng.normal(0.0, 0.1, len(primary)))
                             .where(speed > 0, speed).clip(lower=0.0))
    fit = {**replay_params["drivetrain_loss_fit"], "regressor": regressor}
    replay = {**replay_params, "drivetrain_loss": "estimate", "drivetrain_loss_fit": fit}
    _, details, summary, _ = _replay(primary, simulation_params, replay)
    stats = _stats(summary)
    eta, gain = stats["drivetrain_loss.gearbox_efficiency"], stats["drivetrain_loss.torque_gain"]
    off = max(abs(eta - 0.98), abs(gain - 1.0))
    print(regressor, eta, gain, details["error_pct"].abs().mean())
    assert (off < 0.005) == recovered, (regressor, eta, gain)


def test_a_drive_without_logged_torque_informs_no_torque_estimate(simulation_params, replay_params):
    """A drive whose log has no motor torque (an OBD export, or a torque the unit checks
    removed) is replayed from its speed and battery power, but adds nothing to the lift-off
    recuperation, the blending and the drivetrain loss: read as zero torque it made the loss
    fit of the other folds a motor that never pulls."""
    replay = {**replay_params, "drivetrain_loss": "estimate",
              "drivetrain_loss_fit": {**replay_params["drivetrain_loss_fit"], "folds": 3}}
    primary = synthetic_primary(6, gearbox=(0.98, 0.6), liftoffs=LIFTOFFS, blend=True)
    _, clean, _, _ = _replay(primary, simulation_params, replay)
    blind = primary.copy()
    sel = blind["drive"] == "drive_001"
    blind.loc[sel, ["motor_torque_nm", "mechanical_power_w"]] = np.nan
    _, got, _, _ = _replay(blind, simulation_params, replay)
    c, g = clean.set_index("drive"), got.set_index("drive")
    assert g.loc["drive_001", "recuperation"] == "unknown"
    assert np.isnan(g.loc["drive_001", "error_efficiency_map_pct"])
    assert np.isfinite(g.loc["drive_001", "error_pct"])
    others = c.index.drop("drive_001")  # one training drive fewer: up to 0.54 pp (zeros: 27 pp)
    assert (g.loc[others, "error_pct"] - c.loc[others, "error_pct"]).abs().max() < 1.0
    assert (g.loc[others, "gearbox_efficiency"] - c.loc[others, "gearbox_efficiency"]).abs().max() \
        < 0.005
