"""Road load at reference conditions through the real road-load pipelines: a winter and a summer
campaign of the same vehicle agree once corrected, and with the truth at reference conditions;
the wind, masses, units, dyno setting and plausibility blocks of the results file.

The campaigns are simulated by ``rlc_synthetic`` with :class:`rlc_synthetic.Ambient`
conditions (temperature-dependent rolling resistance, air density from T and p, truth at 20 °C,
100 kPa, no wind): the project's sample generator gains the same physics in parallel; this test
builds its campaign itself.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import rlc_synthetic as syn
from rlc_runs import run_cases

from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.physics.road_load_units import EpaCoefficients, from_epa_units

LOW = "rlc_coastdown.low"
TRUTH = syn.TRUTH["low"]  # at 20 °C, 100 kPa, no wind


def campaign(amb: syn.Ambient, seed: int, n_drives: int = 3, anemometer: bool = False,
             extra: list[syn.Scenario] | None = None) -> pd.DataFrame:
    """Out-and-back coastdowns at suspension level low, with IMU/GNSS, under ``amb``."""
    rng = np.random.default_rng(seed)
    scen = [syn.Scenario(f"d{k}", "low", syn.coast_phases(1, paired=True), imu=True,
                         drive_mode="sport", ambient=amb, out_and_back=True, anemometer=anemometer)
            for k in range(n_drives)] + list(extra or [])
    return pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)


def on_range(model: dict, key: str | None = None) -> RoadLoad:
    block = model if key is None else model[key]
    return RoadLoad(block["f0_n"], block["f1_n_per_kmh"], block["f2_n_per_kmh2"],
                    model["v_min_kmh"], model["v_max_kmh"])


@pytest.fixture(scope="module")
def winter_summer():
    """The same vehicle at 5 °C / 96 kPa and at 30 °C / 101 kPa: the low coastdown case."""
    out = {}
    for name, amb, seed in (("winter", syn.Ambient(5.0, 96.0), 11),
                            ("summer", syn.Ambient(30.0, 101.0), 12)):
        res = run_cases(campaign(amb, seed, n_drives=4), syn.VEHICLE, [LOW])
        out[name] = res[f"{LOW}.road_load"]
    return out


def test_winter_and_summer_agree_at_reference_conditions_and_with_the_truth(winter_summer):
    """Done means of the issue: reference-condition coefficients agree within 10 N RMSE with each
    other and with the truth at reference conditions; the as-driven ones visibly do not."""
    w, s = winter_summer["winter"], winter_summer["summer"]
    for m in (w, s):
        assert m["reference_conditions"]["corrections"] == ["air_density",
                                                            "rolling_resistance_temperature"]
    w_ref, s_ref = on_range(w, "reference_conditions"), on_range(s, "reference_conditions")
    w_drv, s_drv = on_range(w), on_range(s)
    rmse = {
        "ref winter-summer": rmse_between_n(w_ref, s_ref),
        "ref winter-truth": rmse_between_n(w_ref, TRUTH),
        "ref summer-truth": rmse_between_n(s_ref, TRUTH),
        "driven winter-summer": rmse_between_n(w_drv, s_drv),
        "driven winter-truth": rmse_between_n(w_drv, TRUTH),
        "driven summer-truth": rmse_between_n(s_drv, TRUTH),
    }
    print({k: round(v, 1) for k, v in rmse.items()})
    assert rmse["ref winter-summer"] < 10.0
    assert rmse["ref winter-truth"] < 10.0 and rmse["ref summer-truth"] < 10.0
    # as driven: cold tyres and dense air vs warm tyres and thin air
    assert rmse["driven winter-summer"] > 25.0
    assert rmse["driven winter-truth"] > 15.0 and rmse["driven summer-truth"] > 12.0
    # the inputs are the logged ambient values of the fitted samples
    inputs = w["reference_conditions"]["inputs"]
    assert inputs["ambient_temperature_c"] == pytest.approx(5.0, abs=0.05)
    assert inputs["ambient_pressure_kpa"] == pytest.approx(96.0, abs=0.01)
    assert inputs["temperature_coverage"] == pytest.approx(1.0)


def test_the_ambient_inputs_are_duration_weighted_over_the_fitted_samples():
    """Two drives at 5 °C and one at 25 °C: the mean is weighted by the duration each drive
    contributes to the fit; a drive without ambient logging lowers the coverage, not the mean."""
    rng = np.random.default_rng(5)
    cold, warm = syn.Ambient(5.0, 96.0), syn.Ambient(25.0, 99.0)
    scen = [syn.Scenario(f"c{k}", "low", syn.coast_phases(2), imu=True, drive_mode="sport",
                         ambient=cold, out_and_back=True) for k in range(2)]
    scen.append(syn.Scenario("w0", "low", syn.coast_phases(2), imu=True, drive_mode="sport",
                             ambient=warm, out_and_back=True))
    scen.append(syn.Scenario("none0", "low", syn.coast_phases(1), imu=True, drive_mode="sport",
                             out_and_back=True))
    primary = pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)
    res = run_cases(primary, syn.VEHICLE, [LOW])
    inputs = res[f"{LOW}.road_load"]["reference_conditions"]["inputs"]
    # the fitted samples per drive, from the chain's own contributions
    data = res[f"{LOW}.velocity_bins"]
    seg_drive = data.samples.groupby("segment")["drive"].first()
    per_drive = data.contributions.groupby(data.contributions["segment"].map(seg_drive))["n_samples"].sum()
    temps = {"c0": 5.0, "c1": 5.0, "w0": 25.0}
    expected = sum(per_drive[d] * t for d, t in temps.items()) / sum(per_drive[d] for d in temps)
    assert inputs["ambient_temperature_c"] == pytest.approx(expected, abs=0.05)
    assert 8.0 < expected < 15.0  # neither drive alone
    assert inputs["temperature_coverage"] == pytest.approx(
        1.0 - per_drive["none0"] / per_drive.sum(), abs=1e-6)
    assert any("ambient temperature known on" in n for n in
               res[f"{LOW}.road_load"]["reference_conditions"]["notes"])


def test_wind_from_drives_yml_is_projected_on_the_runs_and_removed_from_f0():
    """A 5 m/s wind from the north along a north-south road: opposite runs cancel the linear
    term, f2·u² stays in f0 (u = 18 km/h: ~8 N) and the wind correction w1 = 3.6²·f2·v_w²
    removes it. (The fit range leaves out the edge bins that only one direction reaches: there
    the binning does not cancel the wind.)"""
    amb = syn.Ambient(20.0, 100.0, wind_mps=5.0, wind_from_deg=0.0)
    meta = {f"d{k}": {"wind_speed_mps": 5.0, "wind_from_deg": 0.0} for k in range(3)}
    over = {"rlc_coastdown": {"low": {"fit_road_load": {"speed_range_kmh": [20.0, 150.0]}}}}
    model = run_cases(campaign(amb, seed=21), syn.VEHICLE, [LOW], drives_meta=meta,
                      overrides=over)[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    assert "wind" in ref["corrections"]
    assert ref["inputs"]["wind_source"] == "drives.yml (stationary anemometer)"
    assert ref["inputs"]["wind_speed_mps"] == pytest.approx(5.0, abs=1e-9)
    assert sorted(ref["inputs"]["headwind_by_direction_mps"]) == pytest.approx([-5.0, 5.0], abs=0.05)
    w1 = ref["factors"]["w1_n"]
    assert w1 == pytest.approx(3.6**2 * model["f2_n_per_kmh2"] * 25.0, rel=1e-9)
    assert 6.0 < w1 < 10.0
    rr = ref["factors"]["rolling_resistance_factor"]
    assert ref["f0_n"] == pytest.approx((model["f0_n"] - w1) * rr, rel=1e-9)
    assert rmse_between_n(on_range(model, "reference_conditions"), TRUTH) < rmse_between_n(
        on_range(model), TRUTH)
    # without the wind in drives.yml the correction is skipped and the note says so
    bare = run_cases(campaign(amb, seed=21), syn.VEHICLE, [LOW], overrides=over)[f"{LOW}.road_load"]
    assert "wind" not in bare["reference_conditions"]["corrections"]
    assert any(n.startswith("wind not applied") for n in bare["reference_conditions"]["notes"])


def test_wind_from_the_on_board_anemometer():
    amb = syn.Ambient(20.0, 100.0, wind_mps=3.0, wind_from_deg=0.0)
    model = run_cases(campaign(amb, seed=22, anemometer=True), syn.VEHICLE, [LOW])[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    assert "wind" in ref["corrections"] and ref["inputs"]["wind_source"] == "on-board anemometer"
    assert ref["inputs"]["wind_speed_mps"] == pytest.approx(3.0, abs=0.15)
    heads = sorted(ref["inputs"]["headwind_by_direction_mps"])
    assert heads == pytest.approx([-3.0, 3.0], abs=0.15)  # tailwind southbound, headwind north


def test_runs_in_one_direction_leave_the_wind_uncorrected_and_say_so():
    amb = syn.Ambient(20.0, 100.0, wind_mps=3.0, wind_from_deg=0.0)
    rng = np.random.default_rng(3)
    scen = [syn.Scenario(f"d{k}", "low", syn.coast_phases(2), imu=True, drive_mode="sport",
                         ambient=amb, anemometer=True) for k in range(2)]
    primary = pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)
    ref = run_cases(primary, syn.VEHICLE, [LOW])[f"{LOW}.road_load"]["reference_conditions"]
    assert ref["factors"]["w1_n"] == 0.0
    assert any("one direction" in n for n in ref["notes"])
    # the wind blows along the road: no crosswind to remove either (anemometer angle noise only)
    assert ref["factors"]["crosswind_n"] < 1.0


CROSS = syn.Ambient(20.0, 100.0, wind_mps=5.0, wind_from_deg=90.0, yaw_drag_per_rad2=3.5)
"""5 m/s from the east across a north-south road; the car's drag rises 3.5/rad² with yaw."""
CROSS_META = {f"d{k}": {"wind_speed_mps": 5.0, "wind_from_deg": 90.0} for k in range(3)}
OVER_RANGE = {"fit_road_load": {"speed_range_kmh": [20.0, 150.0]}}


@pytest.fixture(scope="module")
def crosswind_runs():
    """The crosswind campaign with vehicle.yml's yaw sensitivity, with the conf's assumed one,
    and with the correction off; the same drives without wind."""
    primary = campaign(CROSS, seed=23)
    still = campaign(syn.Ambient(20.0, 100.0), seed=23)
    known = {**syn.VEHICLE, "yaw_drag_per_rad2": 3.5}
    off = {"rlc_coastdown": {"low": {**OVER_RANGE,
                                     "reference_conditions": {"crosswind_correction": False}}}}
    on = {"rlc_coastdown": {"low": OVER_RANGE}}
    return {name: run_cases(drives, veh, [LOW], drives_meta=CROSS_META, overrides=over)[
                f"{LOW}.road_load"]
            for name, drives, veh, over in (("known", primary, known, on),
                                            ("assumed", primary, syn.VEHICLE, on),
                                            ("off", primary, known, off),
                                            ("still", still, known, off))}


def test_a_crosswind_drag_rise_is_removed_from_f0(crosswind_runs):
    """Opposite runs do not cancel a crosswind: its yaw-drag rise, 3.6²·f2·(k + ½)·c² (~30 N
    here), stays in f0 as driven. With the wind from drives.yml projected across the runs'
    headings and vehicle.yml's k it is removed: the reference road load is as close to the truth
    as the same drives' without wind (4.2 N here)."""
    known, off = crosswind_runs["known"], crosswind_runs["off"]
    ref = known["reference_conditions"]
    assert ref["inputs"]["crosswind_rms_mps"] == pytest.approx(5.0, abs=0.05)
    assert ref["inputs"]["yaw_drag_per_rad2"] == 3.5
    wc = ref["factors"]["crosswind_n"]
    assert wc == pytest.approx(3.6**2 * known["f2_n_per_kmh2"] * 4.0 * ref["inputs"][
        "crosswind_rms_mps"] ** 2, rel=1e-9)
    assert 20.0 < wc < 45.0
    assert ref["f0_n"] == pytest.approx((known["f0_n"] - ref["factors"]["w1_n"] - wc)
                                        * ref["factors"]["rolling_resistance_factor"], rel=1e-9)
    assert any("crosswind drag rise" in n and "(vehicle.yml)" in n for n in ref["notes"])
    err_on = rmse_between_n(on_range(known, "reference_conditions"), TRUTH)
    err_off = rmse_between_n(on_range(off, "reference_conditions"), TRUTH)
    assert off["reference_conditions"]["factors"]["crosswind_n"] == 0.0
    err_still = rmse_between_n(on_range(crosswind_runs["still"], "reference_conditions"), TRUTH)
    assert err_off > err_still + 20.0  # the crosswind's drag, left in f0
    assert err_on < err_still + 1.0


def test_without_a_vehicle_value_the_yaw_sensitivity_is_the_conf_assumption(crosswind_runs):
    """vehicle.yml without ``yaw_drag_per_rad2``: the conf's 3.0/rad² (against a true 3.5), named
    ASSUMED; the residual is the assumption's share, (3.5 - 3.0)/(3.5 + 0.5) of the rise."""
    assumed, known = crosswind_runs["assumed"], crosswind_runs["known"]
    ref = assumed["reference_conditions"]
    assert ref["inputs"]["yaw_drag_per_rad2"] == 3.0
    assert any("ASSUMED" in n for n in ref["notes"] if "crosswind" in n)
    wc_known = known["reference_conditions"]["factors"]["crosswind_n"]
    assert ref["factors"]["crosswind_n"] == pytest.approx(wc_known * 3.5 / 4.0, rel=0.02)
    assert rmse_between_n(on_range(assumed, "reference_conditions"), TRUTH) < 10.0


def test_weighings_scale_f0_to_the_test_mass_and_set_the_inertial_mass():
    """vehicle.yml weighed 2500/2480 kg (m_av 2490) against TM 2432 kg: the force is computed with
    m_av and f0 scaled by TM/m_av (K1)."""
    primary = campaign(syn.Ambient(20.0, 100.0), seed=31, n_drives=2)
    heavy = {**syn.VEHICLE, "test_mass_before_kg": 2500.0, "test_mass_after_kg": 2480.0}
    plain = run_cases(primary, syn.VEHICLE, [LOW])[f"{LOW}.road_load"]
    model = run_cases(primary, heavy, [LOW])[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    assert "test_mass" in ref["corrections"]
    assert ref["inputs"]["average_mass_kg"] == 2490.0
    # the inertial mass is m_av + m_rot instead of TM + m_rot: every force scales by that ratio
    # (to 1e-3: the pitch correction's m/(m + m_rot) changes a little too)
    ratio = (2490.0 + 70.0) / (2432.0 + 70.0)
    assert model["f2_n_per_kmh2"] == pytest.approx(plain["f2_n_per_kmh2"] * ratio, rel=1e-3)
    assert model["f2_n_per_kmh2"] != pytest.approx(plain["f2_n_per_kmh2"], rel=1e-2)
    k1 = model["f0_n"] * (1 - 2432.0 / 2490.0)
    assert ref["factors"]["k1_n"] == pytest.approx(k1, rel=1e-9)
    rr = ref["factors"]["rolling_resistance_factor"]
    assert ref["f0_n"] == pytest.approx((model["f0_n"] - k1) * rr, rel=1e-9)


def test_units_dyno_setting_and_plausibility_blocks(winter_summer):
    model = winter_summer["winter"]
    ref = model["reference_conditions"]
    # EPA units round-trip with SI, as driven and at reference conditions
    for block in (model, ref):
        back = from_epa_units(EpaCoefficients(**block["epa_units"]))
        assert back.f0_n == pytest.approx(block["f0_n"], rel=1e-12)
        assert back.f1_n_per_kmh == pytest.approx(block["f1_n_per_kmh"], rel=1e-12, abs=1e-15)
        assert back.f2_n_per_kmh2 == pytest.approx(block["f2_n_per_kmh2"], rel=1e-12)
        assert block["rounded"]["f0_n"] == pytest.approx(round(block["f0_n"], 1))
        assert block["rounded"]["f2_n_per_kmh2"] == pytest.approx(round(block["f2_n_per_kmh2"], 5))
    plaus = model["plausibility"]
    assert plaus["status"] == "assessed" and plaus["standard"] == "sae_j2263"
    # SAE's 98.21 kPa reference is thinner air than GTR's 100 kPa: a smaller f2, same f0
    assert plaus["f2_n_per_kmh2"] < ref["f2_n_per_kmh2"]
    assert plaus["f0_n"] == pytest.approx(ref["f0_n"])
    assert set(plaus["percentiles"]) == {"force_50kmh_n", "force_100kmh_n"}
    assert all(0.0 <= p <= 100.0 for p in plaus["percentiles"].values())
    assert plaus["n_comparable"] >= 5 and plaus["outside_range"] is False


def test_dyno_set_coefficients_and_missing_epa_list():
    primary = campaign(syn.Ambient(10.0, 98.0), seed=41, n_drives=2)
    loss = {"f0_n": 40.0, "f1_n_per_kmh": 0.2, "f2_n_per_kmh2": 0.002, "units": "si", "source": "dyno 2"}
    model = run_cases(primary, syn.VEHICLE, [LOW], dyno_vehicle_loss=loss,
                      epa_cars=None)[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    dyno = ref["dyno_set"]
    assert dyno["f0_n"] == pytest.approx(ref["f0_n"] - 40.0)
    assert dyno["f2_n_per_kmh2"] == pytest.approx(ref["f2_n_per_kmh2"] - 0.002)
    assert dyno["source"] == "dyno 2" and dyno["vehicle_loss"]["f1_n_per_kmh"] == 0.2
    assert set(dyno["epa_units"]) == {"a_lbf", "b_lbf_per_mph", "c_lbf_per_mph2"}
    assert model["plausibility"]["status"] == "not_assessed"
    assert "EPA Test Car List" in model["plausibility"]["reason"]


def test_sae_preset_by_name_and_k0_as_a_parameter():
    primary = campaign(syn.Ambient(5.0, 96.0), seed=51, n_drives=2)
    over = {"rlc_coastdown": {"low": {"reference_conditions": {"standard": "sae_j2263",
                                                                "k0_per_k": 0.006}}}}
    model = run_cases(primary, syn.VEHICLE, [LOW], overrides=over)[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    assert (ref["standard"], ref["pressure_kpa"]) == ("sae_j2263", 98.21)
    assert ref["factors"]["rolling_resistance_factor"] == pytest.approx(
        1 + 0.006 * (ref["inputs"]["ambient_temperature_c"] - 20.0))
    assert ref["f1_n_per_kmh"] == pytest.approx(
        model["f1_n_per_kmh"] * ref["factors"]["rolling_resistance_factor"])


def test_constant_speed_results_carry_the_same_blocks(synthetic_primary):
    res = run_cases(synthetic_primary, syn.VEHICLE, ["rlc_constant_speed.low"])
    model = res["rlc_constant_speed.low.road_load"]
    assert model["status"] == "estimated" and model["method"] == "constant_speed"
    assert {"reference_conditions", "epa_units", "rounded", "plausibility"} <= set(model)
    # no ambient values logged: nothing corrected, and the notes say why
    assert model["reference_conditions"]["corrections"] == []
    assert len(model["reference_conditions"]["notes"]) >= 3


def test_a_case_without_material_stays_not_estimated(synthetic_primary):
    res = run_cases(synthetic_primary, syn.VEHICLE, ["rlc_coastdown.high"])
    model = res["rlc_coastdown.high.road_load"]
    assert model["status"] == "not_estimated" and model["f0_n"] is None
    assert "reference_conditions" not in model
    assert res["rlc_coastdown.high.precision"].empty


def test_the_on_board_anemometer_gives_the_crosswind_too():
    """The same crosswind read by an on-board anemometer (its yaw angle, v_r·sin Y): E[c²] from
    the relative air, the rise removed; as close to the truth as without wind (to 1 N)."""
    known = {**syn.VEHICLE, "yaw_drag_per_rad2": 3.5}
    over = {"rlc_coastdown": {"low": OVER_RANGE}}
    model = run_cases(campaign(CROSS, seed=24, anemometer=True), known, [LOW],
                      overrides=over)[f"{LOW}.road_load"]
    still = run_cases(campaign(syn.Ambient(20.0, 100.0), seed=24, anemometer=True), known, [LOW],
                      overrides=over)[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    assert ref["inputs"]["wind_source"] == "on-board anemometer"
    assert ref["inputs"]["crosswind_rms_mps"] == pytest.approx(5.0, abs=0.3)
    assert ref["factors"]["crosswind_n"] > 20.0
    # the anemometer's 1 deg angle noise alone reads a few tenths of a m/s: < 1 N removed
    assert still["reference_conditions"]["factors"]["crosswind_n"] < 1.0
    err = rmse_between_n(on_range(model, "reference_conditions"), TRUTH)
    assert err < rmse_between_n(on_range(still, "reference_conditions"), TRUTH) + 1.0


def test_without_gnss_headings_the_station_wind_counts_at_its_expectation(crosswind_runs):
    """The crosswind campaign with its GNSS positions blanked: the runs' direction relative to
    the station wind is unknown. Over road directions E[u²] = E[c²] = w²/2 (12.5 (m/s)² for
    5 m/s): that half of the true crosswind (25 (m/s)² on this north-south road) is removed,
    named ASSUMED, so the result lies between the uncorrected and the heading-resolved one;
    ``wind_without_heading: none`` removes nothing."""
    primary = campaign(CROSS, seed=23).assign(latitude_deg=np.nan, longitude_deg=np.nan)
    known = {**syn.VEHICLE, "yaw_drag_per_rad2": 3.5}
    none = {"rlc_coastdown": {"low": {**OVER_RANGE,
                                      "reference_conditions": {"wind_without_heading": "none"}}}}
    runs = {name: run_cases(primary, known, [LOW], drives_meta=CROSS_META, overrides=over)[
                f"{LOW}.road_load"]["reference_conditions"]
            for name, over in (("expectation", {"rlc_coastdown": {"low": OVER_RANGE}}),
                               ("none", none))}
    exp, off = runs["expectation"], runs["none"]
    assert exp["inputs"]["crosswind_rms_mps"] == pytest.approx(np.sqrt(12.5), rel=1e-6)
    assert any("ASSUMED" in n and "direction" in n for n in exp["notes"])
    assert exp["factors"]["w1_n"] > 0.0
    assert off["factors"]["crosswind_n"] == 0.0 and off["factors"]["w1_n"] == 0.0
    resolved = crosswind_runs["known"]["reference_conditions"]
    assert exp["factors"]["crosswind_n"] == pytest.approx(
        0.5 * resolved["factors"]["crosswind_n"], rel=0.05)

    def err(block: dict) -> float:
        return rmse_between_n(RoadLoad(block["f0_n"], block["f1_n_per_kmh"], block["f2_n_per_kmh2"],
                                       20.0, 150.0), TRUTH)

    assert err(resolved) < err(exp) < err(off) - 8.0


def test_a_wind_known_on_some_runs_is_removed_for_their_share_only():
    """One drive in the 5 m/s crosswind with its wind in drives.yml, two calm drives whose wind
    nobody measured. The fit's f0 holds the mean drag rise over all its runs, a third of the
    windy drive's: that share is removed (and named), not the windy drive's rise over every
    run, which would take ~2/3 of 30 N too much out of f0."""
    known = {**syn.VEHICLE, "yaw_drag_per_rad2": 3.5}
    rng = np.random.default_rng(25)
    calm = syn.Ambient(20.0, 100.0)
    scen = [syn.Scenario(f"d{k}", "low", syn.coast_phases(1, paired=True), imu=True,
                         drive_mode="sport", ambient=CROSS if k == 0 else calm, out_and_back=True)
            for k in range(3)]
    primary = pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)
    over = {"rlc_coastdown": {"low": OVER_RANGE}}
    model = run_cases(primary, known, [LOW], drives_meta={"d0": CROSS_META["d0"]},
                      overrides=over)[f"{LOW}.road_load"]
    ref = model["reference_conditions"]
    share = [n for n in ref["notes"] if "wind is known on" in n]
    assert share and " 3" in share[0]  # ~33 % of the used runs' duration
    full = 3.6**2 * model["f2_n_per_kmh2"] * 4.0 * 25.0  # the windy drive's own rise, ~30 N
    assert ref["factors"]["crosswind_n"] == pytest.approx(full / 3.0, rel=0.25)
    assert rmse_between_n(on_range(model, "reference_conditions"), TRUTH) < 6.0


def test_the_anemometer_crosswind_needs_no_gnss_heading():
    """The anemometer reads the crosswind relative to the car: runs without GNSS positions
    keep their c² (only w1 needs the headings, to pair the directions)."""
    known = {**syn.VEHICLE, "yaw_drag_per_rad2": 3.5}
    over = {"rlc_coastdown": {"low": OVER_RANGE}}
    primary = campaign(CROSS, seed=24, anemometer=True).assign(latitude_deg=np.nan,
                                                                longitude_deg=np.nan)
    ref = run_cases(primary, known, [LOW], overrides=over)[f"{LOW}.road_load"][
        "reference_conditions"]
    assert ref["inputs"]["crosswind_rms_mps"] == pytest.approx(5.0, abs=0.3)
    assert ref["factors"]["crosswind_n"] > 20.0
    assert ref["inputs"]["wind_source"] == "on-board anemometer"
    assert ref["factors"]["w1_n"] == 0.0 and any("w1 does not apply" in n for n in ref["notes"])
