"""The coastdown chain on a synthetic campaign with a known road load."""

import numpy as np
import pandas as pd
import pytest
import rlc_synthetic as syn

from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.campaign_facts import campaign_facts
from onroad.pipelines.rlc_coastdown.nodes import (
    CHAIN,
    merge_level_cases,
    sweep_loss,
)
from onroad.pipelines.rlc_coastdown.pitch_effect import pitch_correction_effect
from onroad.rlc import (
    CaseNotFoundError,
    InsufficientPointsError,
    NoSegmentsError,
    SignalUnavailableError,
    estimate_uncertainty,
)


def run(primary, params, vehicle, upto=None):
    return CHAIN.run(primary, params, {"vehicle": vehicle, "drives_meta": {}}, upto=upto)


@pytest.mark.parametrize("level", ["very_low", "low", "medium"])
def test_each_level_recovers_the_true_road_load(synthetic_primary, coast_params, vehicle, truth, level):
    model = run(synthetic_primary, coast_params[level], vehicle)
    assert model["case"] == level and model["method"] == "coastdown"
    rmse = rmse_between_n(RoadLoad.from_mapping(model), truth[level])
    assert rmse <= 10.0, f"{level}: RMSE {rmse:.1f} N against the truth"
    assert model["v_min_kmh"] <= 20 and model["v_max_kmh"] >= 155


def test_levels_are_told_apart(synthetic_primary, coast_params, vehicle, truth):
    """The estimate of each level is closer to its own truth than to the other levels'."""
    for level in ("very_low", "medium"):
        rl = RoadLoad.from_mapping(run(synthetic_primary, coast_params[level], vehicle))
        own = rmse_between_n(rl, truth[level])
        others = [rmse_between_n(rl, truth[o]) for o in truth if o != level]
        assert own < min(others)


FACTS = {"moving_speed_kmh": 5.0, "min_duration_s": 60.0, "hold_share": 0.98,
         "levels_by_speed": {"bin_kmh": 1.0, "min_samples": 20, "min_band_kmh": 5.0}}


def test_compound_normal_model_matches_the_auto_levelling_truth(synthetic_primary, coast_params, vehicle):
    """The normal mode's levels by speed are read from its logged level (medium below 65 km/h,
    low above), and the compound of the two level cases matches the auto-levelling truth."""
    facts = campaign_facts(synthetic_primary, vehicle, FACTS)
    bands = facts["drive_modes"]["normal"]["levels_by_speed"]
    assert [b["level"] for b in bands] == ["medium", "low"]
    assert bands[0]["to_kmh"] == pytest.approx(65.0, abs=1.0)
    medium = run(synthetic_primary, coast_params["medium"], vehicle, upto="compute_force")
    low = run(synthetic_primary, coast_params["low"], vehicle, upto="compute_force")
    merged = merge_level_cases(facts, coast_params["compound_normal"]["merge_cases"],
                               medium=medium, low=low)
    switch = bands[0]["to_kmh"]
    c = merged.contributions
    assert c.loc[c.speed_kmh < switch, "segment"].str.startswith("medium").all()
    assert c.loc[c.speed_kmh >= switch, "segment"].str.startswith("low").all()
    model = CHAIN.stages[-1].func(merged, coast_params["low"]["fit_road_load"], vehicle)
    assert model["case"] == "compound_normal"
    v = np.arange(15, 160.5, 0.5)
    err = RoadLoad.from_mapping(model).force_n(v) - syn._road_load("auto", v)
    assert np.sqrt(np.mean(err**2)) <= 12.0


def test_a_mode_on_one_level_has_no_compound(synthetic_primary, coast_params, vehicle):
    """Sport-mode drives keep the level they were set to (very_low, low or medium per drive):
    the mode does not level automatically, so it has no compound, and the reason says so."""
    facts = campaign_facts(synthetic_primary, vehicle, FACTS)
    assert not facts["drive_modes"]["sport"]["auto_levelling"]
    assert facts["drive_modes"]["normal"]["auto_levelling"]
    low = run(synthetic_primary, coast_params["low"], vehicle, upto="compute_force")
    with pytest.raises(CaseNotFoundError, match=r"does not level automatically.*low, medium"):
        merge_level_cases(facts, {"case": "compound_sport", "drive_mode": "sport"}, low=low)


def test_pitch_correction_lowers_the_per_bin_spread(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    p["select_coast_segments"].update(suspension_level=None, drive_mode="normal")
    smoothed = run(synthetic_primary, p, vehicle, upto="smooth")
    effect = pitch_correction_effect(smoothed, p["choose_speed_signal"], p["trim_segments"],
                                     p["filter_by_derivative"], p["bin_by_speed"],
                                     p["compute_force"], vehicle)
    spread = effect.groupby("variant")["force_std_n"].mean()
    assert spread["pitch_corrected"] < 0.6 * spread["uncorrected"]


def test_a_1_hz_recording_gives_the_same_coefficients(synthetic_primary, coast_params, vehicle):
    slow = syn.resample_1hz(synthetic_primary)
    for level in ("low", "medium"):
        fast_m = run(synthetic_primary, coast_params[level], vehicle)
        slow_d = run(slow, coast_params[level], vehicle, upto="compute_force")
        assert slow_d.sample_rate_hz == pytest.approx(1.0)
        slow_m = CHAIN.stages[-1].func(slow_d, coast_params[level]["fit_road_load"], vehicle)
        diff = rmse_between_n(RoadLoad.from_mapping(fast_m), RoadLoad.from_mapping(slow_m))
        assert diff <= 6.0, f"{level}: 1 Hz differs from 10 Hz by {diff:.1f} N RMSE"
        # trimming 5 s is 5 s at both rates (not 5 samples): similar kept duration
        fast_d = run(synthetic_primary, coast_params[level], vehicle, upto="trim_segments")
        slow_t = run(slow, coast_params[level], vehicle, upto="trim_segments")
        assert slow_t.funnel[-1]["duration_s"] == pytest.approx(fast_d.funnel[-1]["duration_s"], rel=0.05)


def test_bootstrap_ci_brackets_the_estimate(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    bins = run(synthetic_primary, p, vehicle, upto="compute_force")
    fit = CHAIN.stages[-1].func(bins, p["fit_road_load"], vehicle)
    model = estimate_uncertainty(bins, fit, {"n_resamples": 60, "confidence": 0.9, "seed": 1},
                                 p["fit_road_load"], vehicle)
    assert set(model) - {"notes"} == {"case", "method", "status", "f0_n", "f1_n_per_kmh", "f2_n_per_kmh2",
                          "v_min_kmh", "v_max_kmh", "n_segments", "ci90"}
    assert model["status"] == "estimated"
    for key in ("f0_n", "f2_n_per_kmh2"):
        lo, hi = model["ci90"][key]
        assert lo <= model[key] <= hi and hi > lo


def test_funnel_and_the_error_naming_the_emptying_step(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    d = run(synthetic_primary, p, vehicle, upto="compute_force")
    steps = [r["step"] for r in d.funnel]
    assert steps[:3] == ["neutral", "speed_above_threshold", "steering_within_limit"]
    assert "filter_by_derivative" in steps and "bin_by_speed" in steps
    counts = [r["n_samples"] for r in d.funnel if r["kdd_step"] == "selection"]
    assert counts == sorted(counts, reverse=True)
    p["filter_by_derivative"]["derivative_max_kmh_per_s"] = -2.9
    with pytest.raises(NoSegmentsError, match="step 'filter_by_derivative' removed the last"):
        run(synthetic_primary, p, vehicle)


def test_no_neutral_gear_at_all_is_its_own_error(synthetic_primary, coast_params, vehicle):
    no_coast = synthetic_primary.assign(neutral=False)
    with pytest.raises(NoSegmentsError, match="no sample of the campaign is in neutral"):
        run(no_coast, coast_params["low"], vehicle)


def test_a_suspension_level_no_drive_has(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    p["select_coast_segments"]["suspension_level"] = "high"
    with pytest.raises(CaseNotFoundError, match=r"suspension_level = 'high'.*low, medium, very_low"):
        run(synthetic_primary, p, vehicle)


def test_fewer_speed_bins_than_a_quadratic_needs(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    p["fit_road_load"]["speed_range_kmh"] = [40.0, 52.0]
    with pytest.raises(InsufficientPointsError, match="coastdown case 'low'.*needs at least"):
        run(synthetic_primary, p, vehicle)


def test_too_few_bins_name_the_largest_cut_and_keep_the_funnel(synthetic_primary, coast_params,
                                                               vehicle):
    """Segments cut short by a filter leave too few bins: the reason names the step that cut
    the largest share of its samples, and the case keeps its funnel up to there (before, a case
    not estimated in normalise_conditions had an empty one)."""
    p = coast_params["low"]
    p["trim_segments"]["trim_s"] = 100.0  # trims longer than most coast runs
    with pytest.raises(InsufficientPointsError) as info:
        run(synthetic_primary, p, vehicle)
    assert "the largest cut: trim_segments" in str(info.value)
    steps = [row["step"] for row in info.value.funnel]
    assert steps[:2] == ["neutral", "speed_above_threshold"] and "trim_segments" in steps


def test_the_largest_cut_skips_the_cases_own_selectors():
    from onroad.rlc.models import largest_cut

    funnel = [{"step": "neutral", "n_samples": 1000}, {"step": "suspension_level", "n_samples": 200},
              {"step": "trim_segments", "n_samples": 150}, {"step": "warning", "n_samples": -1},
              {"step": "bin_by_speed", "n_samples": 60}]
    assert largest_cut(funnel) == " (the largest cut: bin_by_speed, 150 -> 60 samples)"
    assert largest_cut([]) == "" and largest_cut(None) == ""


def test_fallbacks_without_imu_are_reported(synthetic_primary, coast_params, vehicle):
    no_alt = synthetic_primary.assign(altitude_m=np.nan)
    d = run(no_alt, coast_params["very_low"], vehicle, upto="choose_speed_signal")
    assert any("NOT pitch-corrected" in n for n in d.notes)
    assert any("CAN speed used" in n for n in d.notes)
    d2 = run(synthetic_primary, coast_params["very_low"], vehicle, upto="choose_speed_signal")
    assert set(d2.extra["grade_sources"].values()) == {"gnss_altitude"}


def test_asking_strictly_for_a_signal_no_drive_has_is_an_error(synthetic_primary, coast_params, vehicle):
    p = coast_params["very_low"]
    p["choose_speed_signal"]["fallback"] = False
    with pytest.raises(SignalUnavailableError, match="none of its drives"):
        run(synthetic_primary, p, vehicle)
    # strict on a level where some drives have an IMU: those without it are dropped
    p = coast_params["low"]
    p["choose_speed_signal"]["fallback"] = False
    d = run(synthetic_primary, p, vehicle, upto="choose_speed_signal")
    assert not d.samples["drive"].isin(["spoiled_steer", "spoiled_brake"]).any()


def test_stages_do_not_mutate_their_input(synthetic_primary, coast_params, vehicle):
    p = coast_params["low"]
    before = synthetic_primary.copy()
    smoothed = run(synthetic_primary, p, vehicle, upto="smooth")
    snap = smoothed.samples.copy()
    for sig in ("can_raw", "gnss_pitch_corrected"):
        CHAIN.run_stage(2, smoothed, {**p, "choose_speed_signal": {**p["choose_speed_signal"],
                                                                    "speed_signal": sig}},
                        {"vehicle": vehicle, "drives_meta": {}})
    pd.testing.assert_frame_equal(smoothed.samples, snap)
    pd.testing.assert_frame_equal(synthetic_primary, before)


def test_sweep_loss_is_the_rmse_against_the_named_reference(synthetic_primary, coast_params, vehicle, truth):
    model = run(synthetic_primary, coast_params["low"], vehicle)
    ref = {"road_load": {"low": {"f0": truth["low"].f0_n, "f1": truth["low"].f1_n_per_kmh,
                                 "f2": truth["low"].f2_n_per_kmh2, "v_min_kmh": 15, "v_max_kmh": 160}}}
    loss = sweep_loss(model, ref, {"reference": "low"})
    assert loss == pytest.approx(rmse_between_n(RoadLoad.from_mapping(model), truth["low"]))
    with pytest.raises(ValueError, match="not in reference"):
        sweep_loss(model, ref, {"reference": "epa"})


def test_warm_up_step_leaves_out_the_start_of_each_drive(synthetic_primary, coast_params, vehicle):
    """``min_time_since_drive_start_s`` removes exactly the samples recorded earlier in their
    drive (each drive has its own clock), the funnel says when the kept samples began, and a
    limit longer than every drive names the step that emptied the case."""
    from onroad.rlc.warm_up import time_since_drive_start_s, warm_up_mask

    since = time_since_drive_start_s(synthetic_primary)
    first = synthetic_primary.groupby("drive")["time_s"].transform("min")
    assert np.allclose(since, synthetic_primary["time_s"] - first) and (since >= 0).all()
    keep, note = warm_up_mask(synthetic_primary, {"min_time_since_drive_start_s": 600.0})
    assert (keep == (since >= 600.0)).all() and "600 s" in note(keep)
    assert warm_up_mask(synthetic_primary, {"min_time_since_drive_start_s": 0})[0].all()

    base = run(synthetic_primary, coast_params["medium"], vehicle, upto="select_coast_segments")
    params = {**coast_params["medium"],
              "select_coast_segments": {**coast_params["medium"]["select_coast_segments"],
                                        "min_time_since_drive_start_s": 600.0}}
    late = run(synthetic_primary, params, vehicle, upto="select_coast_segments")
    row = {r["step"]: r for r in late.funnel}["warmed_up"]
    assert "median" in row["note"] and "after their drive's start" in row["note"]
    assert 0 < len(late.samples) < len(base.samples)
    t_start = synthetic_primary.groupby("drive")["time_s"].min()
    assert (late.samples["time_s"] - late.samples["drive"].map(t_start) >= 600.0).all()

    longest = float(since.max())
    params["select_coast_segments"]["min_time_since_drive_start_s"] = longest + 1.0
    with pytest.raises(NoSegmentsError, match="warmed_up"):
        run(synthetic_primary, params, vehicle, upto="select_coast_segments")


def test_runs_that_end_at_60_kmh_keep_a_physical_curve_below_them(coast_params, vehicle, truth):
    """Split runs 110 -> 60 km/h only (a short track, or a campaign that skips the low run):
    the bins span ~70-105 km/h, and each run carries its own disturbance (wind, cold tyres:
    10 N per run, 10 N per bin, eight draws). Over 20-150 km/h the chain's anchored fit (f2
    about c_w A, f1 about 0; conf ``fit_road_load.prior``) stays within 20 N RMSE of the truth
    with f2 within 25 % of the truth in every draw; the same bins fitted without the anchors
    trade f2 against f1 (f2 below half the truth in some draw) and leave the curve below the
    bins to chance."""
    from dataclasses import replace

    rng = np.random.default_rng(0)
    scen = [syn.Scenario(f"short_{k}", "low", [("coast", 110.0, 60.0)] * 2, drive_mode="sport")
            for k in range(2)]
    primary = pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)
    p = coast_params["low"]
    bins = run(primary, p, vehicle, upto="balance_directions")
    c = bins.contributions
    assert c["speed_kmh"].min() >= 60 and c["speed_kmh"].max() <= 110
    fit = CHAIN.stages[-1].func
    v = np.arange(20.0, 150.0, 1.0)
    anchored_rmse, free_f2 = [], []
    for seed in range(8):
        r = np.random.default_rng(100 + seed)
        per_run = dict(zip(c["segment"].unique(), r.normal(0.0, 10.0, c["segment"].nunique())))
        d = replace(bins, contributions=c.assign(
            force_n=c["force_n"] + c["segment"].map(per_run) + r.normal(0.0, 10.0, len(c))))
        anchored = fit(d, p["fit_road_load"], vehicle)
        free = fit(d, {**p["fit_road_load"], "prior": None}, vehicle)
        anchored_rmse.append(rmse_between_n(RoadLoad.from_mapping({**anchored, "v_min_kmh": 20.0,
                                                                    "v_max_kmh": 150.0}),
                                            truth["low"]))
        assert abs(anchored["f2_n_per_kmh2"] / truth["low"].f2_n_per_kmh2 - 1.0) <= 0.25
        free_f2.append(free["f2_n_per_kmh2"] / truth["low"].f2_n_per_kmh2)
    assert max(anchored_rmse) <= 20.0, anchored_rmse
    assert min(free_f2) < 0.5, free_f2
