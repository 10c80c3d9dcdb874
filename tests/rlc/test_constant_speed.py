"""The constant-speed chain on the synthetic campaign (cruise drive at the low level)."""

import copy

import numpy as np
import pytest
import rlc_synthetic as syn

from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.rlc import CaseNotFoundError, NoSegmentsError, SignalUnavailableError
from onroad.pipelines.rlc_constant_speed.nodes import CHAIN, band_runs


def run(primary, params, vehicle, upto=None):
    return CHAIN.run(primary, params, {"vehicle": vehicle, "drives_meta": {}, "power_calibration": None},
                     upto=upto)


def _known_drivetrain(params):
    """The synthetic drivetrain's true loss parameters in place of conf's assumed ones."""
    params["compute_traction_force"].update(gearbox_efficiency=syn.GEARBOX_EFFICIENCY,
                                            gearbox_drag_torque_nm=syn.GEARBOX_DRAG_NM)
    return params


def test_recovers_the_true_road_load(synthetic_primary, cruise_params, vehicle, truth):
    model = run(synthetic_primary, _known_drivetrain(cruise_params["low"]), vehicle)
    assert model["method"] == "constant_speed" and model["case"] == "low"
    assert rmse_between_n(RoadLoad.from_mapping(model), truth["low"]) <= 8.0
    assert 25 <= model["v_min_kmh"] <= 35 and 145 <= model["v_max_kmh"] <= 155


def test_one_point_per_cruise_speed(synthetic_primary, cruise_params, vehicle):
    d = run(synthetic_primary, cruise_params["low"], vehicle, upto="aggregate_segments")
    speeds = np.sort(d.contributions["speed_kmh"].to_numpy())
    np.testing.assert_allclose(speeds, [30, 45, 60, 75, 90, 105, 120, 135, 150], atol=0.5)
    assert (d.contributions["force_std_within_n"] > 0).all()


def test_band_runs_split_at_the_band():
    v = np.array([50.0, 50.2, 50.4, 50.9, 51.3, 51.2, 51.1])
    assert band_runs(v, 1.0) == [(0, 4), (4, 7)]


def test_a_1_hz_recording_gives_the_same_coefficients(synthetic_primary, cruise_params, vehicle):
    p = _known_drivetrain(cruise_params["low"])
    fast = RoadLoad.from_mapping(run(synthetic_primary, p, vehicle))
    slow = RoadLoad.from_mapping(run(syn.resample_1hz(synthetic_primary), p, vehicle))
    assert rmse_between_n(fast, slow) <= 5.0


def test_drivetrain_corrections_remove_their_bias(synthetic_primary, cruise_params, vehicle, truth):
    """The synthetic drivetrain has a 97 % gearbox, a 0.2 N m spin loss and a 0.4 N m torque
    offset: ignoring them (the seed's F = M j / r) overestimates the road load; the conf's
    assumed loss model (0.98, 0.3 N m) lands close to the truth."""
    p = cruise_params["low"]
    d = run(synthetic_primary, p, vehicle, upto="select_constant_speed_segments")
    assert all(abs(v - syn.TORQUE_OFFSET_NM) < 0.1 for v in d.extra["neutral_torque_nm"].values())
    assumed = RoadLoad.from_mapping(run(synthetic_primary, p, vehicle))
    p["compute_traction_force"].update(gearbox_efficiency=1.0, gearbox_drag_torque_nm=0.0,
                                       torque_zero="none")
    seed_like = RoadLoad.from_mapping(run(synthetic_primary, p, vehicle))
    v = np.arange(30, 150, 1.0)
    assert np.mean(seed_like.force_n(v) - truth["low"].force_n(v)) > 15.0
    assert rmse_between_n(assumed, truth["low"]) < 0.5 * rmse_between_n(seed_like, truth["low"])


def test_vehicle_yml_drivetrain_values_replace_the_conf_assumption(synthetic_primary, cruise_params,
                                                                  vehicle, truth):
    """vehicle.yml's ``gearbox_efficiency`` and ``gearbox_drag_nm`` (a lab value) win over the
    conf's assumed 0.98 / 0.3 N m: with the synthetic drivetrain's true values there the estimate
    is the one with the true loss, whatever the conf says, and the note names vehicle.yml; with
    only one of them given the note still says the rest is ASSUMED."""
    p = copy.deepcopy(cruise_params["low"])
    known = RoadLoad.from_mapping(run(synthetic_primary, _known_drivetrain(copy.deepcopy(p)),
                                      vehicle))
    p["compute_traction_force"].update(gearbox_efficiency=0.9, gearbox_drag_torque_nm=2.0)
    wrong = RoadLoad.from_mapping(run(synthetic_primary, p, vehicle))
    lab = {**vehicle, "gearbox_efficiency": syn.GEARBOX_EFFICIENCY,
           "gearbox_drag_nm": syn.GEARBOX_DRAG_NM}
    model = run(synthetic_primary, p, lab)
    assert rmse_between_n(RoadLoad.from_mapping(model), known) < 1e-6
    assert rmse_between_n(wrong, known) > 20.0
    forces = run(synthetic_primary, p, lab, upto="compute_traction_force")
    assert any(n.startswith("drivetrain loss from vehicle.yml") for n in forces.notes)
    half = run(synthetic_primary, p, {**vehicle, "gearbox_drag_nm": syn.GEARBOX_DRAG_NM},
               upto="compute_traction_force")
    assert any("ASSUMED drivetrain loss" in n and "gearbox_drag_nm from vehicle.yml" in n
               for n in half.notes)


@pytest.mark.parametrize("gain", [1.02, 0.98])
def test_the_torque_signals_gain_is_divided_out_with_the_campaigns_calibration(
        synthetic_primary, cruise_params, vehicle, gain):
    """A torque signal that reads ``gain`` x the shaft torque moves the wheel force by the same
    factor (2 % = ~13 N at 140 km/h). With the campaign's power calibration (k = gain, from a
    logged motor speed) the estimate is the one from the true torque. A k that rests on a
    derived motor speed holds the wheel-speed bias too: with a CAN speed 1 % high it is
    gain x 1.01, and the CAN speed's scale against the GNSS speed splits it (the estimate is
    again the true one); without a GNSS speed it is not used, and neither is a calibration
    that was not applied."""
    p = _known_drivetrain(copy.deepcopy(cruise_params["low"]))
    true_rl = RoadLoad.from_mapping(run(synthetic_primary, p, vehicle))
    off = synthetic_primary.assign(motor_torque_nm=synthetic_primary["motor_torque_nm"] * gain)

    def estimate(record, upto=None):
        return CHAIN.run(off, p, {"vehicle": vehicle, "drives_meta": {},
                                  "power_calibration": record}, upto=upto)

    raw = RoadLoad.from_mapping(estimate(None))
    v = np.arange(40, 141, 10.0)
    assert np.all(np.sign(gain - 1) * (raw.force_n(v) - true_rl.force_n(v)) > 4.0)
    logged = {"applied": True, "power_scale": gain, "speed_source": "logged"}
    model = estimate(logged)
    assert rmse_between_n(RoadLoad.from_mapping(model), true_rl) < 1.0
    forces = estimate(logged, upto="compute_traction_force")
    assert any("divided by the campaign's power calibration" in n for n in forces.notes)
    biased = off.assign(vehicle_speed_kmh=off["vehicle_speed_kmh"] * 1.01)
    derived = {**logged, "power_scale": gain * 1.01, "speed_source": "derived"}
    split = CHAIN.run(biased, p, {"vehicle": vehicle, "drives_meta": {},
                                  "power_calibration": derived})
    assert rmse_between_n(RoadLoad.from_mapping(split), true_rl) < 1.0
    no_gnss = off.assign(speed_gnss_kmh=np.nan)
    for data, unusable in ((off, {**logged, "applied": False}), (no_gnss, derived)):
        alone = CHAIN.run(data, p, {"vehicle": vehicle, "drives_meta": {}, "power_calibration": None})
        used = CHAIN.run(data, p, {"vehicle": vehicle, "drives_meta": {},
                                   "power_calibration": unusable})
        assert rmse_between_n(RoadLoad.from_mapping(used), RoadLoad.from_mapping(alone)) < 1e-6


def test_ignoring_the_grade_costs_accuracy(synthetic_primary, cruise_params, vehicle, truth):
    """The climbing force matters: without it the estimate moves away from the truth."""
    p = _known_drivetrain(cruise_params["low"])
    with_pitch = rmse_between_n(RoadLoad.from_mapping(run(synthetic_primary, p, vehicle)), truth["low"])
    p["correct_pitch"]["enabled"] = False
    without = rmse_between_n(RoadLoad.from_mapping(run(synthetic_primary, p, vehicle)), truth["low"])
    assert with_pitch < without


def test_errors(synthetic_primary, cruise_params, vehicle):
    fresh = lambda: copy.deepcopy(cruise_params["low"])  # noqa: E731
    p = fresh()
    p["select_constant_speed_segments"]["suspension_level"] = "high"
    with pytest.raises(CaseNotFoundError, match="no drive has suspension_level = .high."):
        run(synthetic_primary, p, vehicle)
    p = fresh()
    p["select_constant_speed_segments"]["min_duration_s"] = 600.0
    with pytest.raises(NoSegmentsError, match="step 'speed_within_band'"):
        run(synthetic_primary, p, vehicle)
    p = fresh()
    p["correct_pitch"]["fallback"] = False
    no_imu = synthetic_primary.assign(pitch_deg=np.nan)
    with pytest.raises(SignalUnavailableError, match="IMU pitch"):
        run(no_imu, p, vehicle)


def test_opposite_direction_segments_are_paired():
    import pandas as pd

    from onroad.pipelines.rlc_constant_speed.nodes import pair_opposite_segments

    contrib = pd.DataFrame({"segment": [0, 1, 2, 3, 4], "speed_kmh": [50.0, 50.5, 80.0, 80.2, 120.0]})
    heading = pd.Series([90.0, 271.0, 10.0, 20.0, 180.0], index=range(5))
    drive = pd.Series(["a", "a", "a", "a", "a"], index=range(5))
    group = pair_opposite_segments(contrib, heading, drive, tolerance_kmh=2.0)
    assert group[0] == group[1]            # east vs west at 50 km/h: a pair
    assert group[2] != group[3]            # same direction: no pair
    assert len(set(group)) == 4
    other_drive = pd.Series(["a", "b", "a", "a", "a"], index=range(5))
    assert len(set(pair_opposite_segments(contrib, heading, other_drive, 2.0))) == 5
