"""The robust, physically anchored road-load fit (onroad.fitting.robust_quadratic) and the
constant-speed grade policy (drives without any grade source)."""

import numpy as np
import pytest
import rlc_synthetic as syn

from onroad.fitting.quadratic import fit_quadratic
from onroad.fitting.robust_quadratic import (
    CoefficientPrior,
    aero_f2_n_per_kmh2,
    fit_quadratic_robust,
)
from onroad.physics.road_load import RoadLoad
from onroad.rlc import NoSegmentsError
from onroad.pipelines.rlc_constant_speed.nodes import CHAIN

TRUE = RoadLoad(190.0, 0.15, 0.0260)
PRIOR = CoefficientPrior(0.0, 1.0, 0.0237, 0.25 * 0.0237)  # c_w A of a 0.22 x 2.33 m^2 car


def _rmse(fit, v):
    return float(np.sqrt(np.mean((fit.force_n(v) - TRUE.force_n(v)) ** 2)))


def test_aero_prior_is_half_rho_cw_a_in_kmh():
    # 0.5 * 1.2 kg/m^3 * 0.22 * 2.33 m^2 = 0.3076 N/(m/s)^2 = 0.02373 N/(km/h)^2
    assert aero_f2_n_per_kmh2(0.22, 2.33, 1.2) == pytest.approx(0.3076 / 12.96, rel=1e-3)


@pytest.mark.parametrize("seed", range(5))
def test_a_narrow_speed_range_stays_physical_with_the_prior(seed):
    """Five points between 27 and 55 km/h (a level only held at low speed), 25 N scatter.
    Inside that range least squares and the anchored fit agree (<= 12 N); beyond it least
    squares swings f2 between 0 and 1.6x the truth (68-96 N RMSE over 15-130 km/h for four of
    these five seeds), the anchored fit stays within 40 N with f2 near c_w A."""
    rng = np.random.default_rng(seed)
    v = np.array([27.0, 34.0, 44.0, 45.0, 54.0])
    f = TRUE.force_n(v) + rng.normal(0.0, 25.0, v.size)
    anchored = fit_quadratic_robust(v, f, prior=PRIOR, huber_k=1.345, nonnegative=True)
    assert _rmse(anchored, np.linspace(27, 54, 28)) <= 12.0
    assert _rmse(anchored, np.linspace(15, 130, 50)) <= 40.0
    assert 0.75 * PRIOR.f2_n_per_kmh2 <= anchored.f2_n_per_kmh2 <= 1.25 * PRIOR.f2_n_per_kmh2


def test_least_squares_extrapolates_a_narrow_range_badly():
    """The case the prior exists for (the seed-0 draw of the test above)."""
    rng = np.random.default_rng(0)
    v = np.array([27.0, 34.0, 44.0, 45.0, 54.0])
    f = TRUE.force_n(v) + rng.normal(0.0, 25.0, v.size)
    assert _rmse(fit_quadratic(v, f, nonnegative=True), np.linspace(15, 130, 50)) > 60.0


def test_the_prior_does_not_override_wide_speed_data():
    """25 points over 30-150 km/h: a prior 25 % off (one of its own standard deviations) moves
    f2 by less than 3 % of the truth."""
    rng = np.random.default_rng(1)
    v = np.linspace(30, 150, 25)
    f = TRUE.force_n(v) + rng.normal(0.0, 10.0, v.size)
    free = fit_quadratic(v, f, nonnegative=True)
    off = CoefficientPrior(0.0, 1.0, 0.75 * TRUE.f2_n_per_kmh2, 0.25 * TRUE.f2_n_per_kmh2)
    anchored = fit_quadratic_robust(v, f, prior=off, huber_k=None)
    assert abs(anchored.f2_n_per_kmh2 - free.f2_n_per_kmh2) <= 0.03 * TRUE.f2_n_per_kmh2


def test_huber_weighs_a_drafting_segment_down():
    """One segment behind a truck (-180 N) among 15: least squares bends the curve by more than
    10 N at its speed; the Huber fit by less than a third of that."""
    rng = np.random.default_rng(2)
    v = np.linspace(30, 150, 15)
    f = TRUE.force_n(v) + rng.normal(0.0, 5.0, v.size)
    f[10] -= 180.0
    plain = fit_quadratic(v, f)
    huber = fit_quadratic_robust(v, f, huber_k=1.345, nonnegative=False)
    bend_plain = abs(plain.force_n(v[10]) - TRUE.force_n(v[10]))
    bend_huber = abs(huber.force_n(v[10]) - TRUE.force_n(v[10]))
    assert bend_plain > 10.0 and bend_huber < bend_plain / 3.0
    assert huber.n_outliers >= 1


def test_two_speeds_suffice_with_an_f2_prior_but_not_without():
    v, f = np.array([40.0, 40.0, 60.0]), TRUE.force_n(np.array([40.0, 40.0, 60.0]))
    fit_quadratic_robust(v, f, prior=PRIOR, min_points=3)
    with pytest.raises(ValueError, match="distinct speed"):
        fit_quadratic_robust(v, f, prior=None, min_points=3)


# ------------------------------------------------------------ grade policy (constant speed)

def _run(primary, params, vehicle, drives_meta=None, upto="correct_pitch"):
    return CHAIN.run(primary, params, {"vehicle": vehicle, "drives_meta": drives_meta or {}},
                     upto=upto)


def _without_grade(primary, drives):
    sel = primary["drive"].isin(drives)
    out = primary.copy()
    out.loc[sel, ["pitch_deg", "altitude_m"]] = np.nan
    return out


def test_a_drive_without_grade_source_is_left_out_and_named(synthetic_primary, cruise_params, vehicle):
    """A second copy of the cruise drive without IMU pitch and altitude: its segments leave at
    correct_pitch (the funnel names it), the graded original's stay."""
    import pandas as pd

    p = cruise_params["low"]
    cruise = synthetic_primary[synthetic_primary["drive"] == "cruise_low"]
    blind = _without_grade(cruise.assign(drive="cruise_blind"), ["cruise_blind"])
    primary = pd.concat([synthetic_primary, blind], ignore_index=True)
    d = _run(primary, p, vehicle)
    assert "cruise_blind" not in set(d.samples["drive"].astype(str))
    assert "cruise_low" in set(d.samples["drive"].astype(str))
    row = d.funnel[-1]
    assert row["step"] == "correct_pitch" and "cruise_blind" in row["note"]
    assert d.extra["grade_sources"]["cruise_blind"] == "none"


def test_no_grade_source_anywhere_is_not_estimated_with_advice(synthetic_primary, cruise_params,
                                                               vehicle):
    p = cruise_params["low"]
    primary = _without_grade(synthetic_primary, synthetic_primary["drive"].unique())
    with pytest.raises(NoSegmentsError, match="correct_pitch") as exc:
        _run(primary, p, vehicle)
    assert "road_grade: flat" in exc.value.advice


def test_a_drive_declared_flat_is_kept_with_source_flat(synthetic_primary, cruise_params, vehicle):
    p = cruise_params["low"]
    drives = synthetic_primary["drive"].unique()
    primary = _without_grade(synthetic_primary, drives)
    meta = {str(d): {"road_grade": "flat"} for d in drives}
    d = _run(primary, p, vehicle, meta)
    assert set(d.extra["grade_sources"].values()) == {"flat"}
    assert (d.samples["climb_force_n"] == 0).all()
    p["correct_pitch"]["without_grade_source"] = "keep"
    kept = _run(primary, p, vehicle)
    assert set(kept.extra["grade_sources"].values()) == {"none"} and len(kept.samples) == len(d.samples)


def test_the_outlier_threshold_also_applies_to_the_anchored_fit():
    """The seed's outlier threshold (a sweep factor of the coastdown grid) works with the priors
    too: a bin 300 N off is dropped (counted in n_outliers, False in inliers) and the refit
    equals the anchored fit of the clean points; without a threshold it pulls the curve."""
    rng = np.random.default_rng(2)
    v = np.linspace(20, 150, 23)
    clean = TRUE.force_n(v) + rng.normal(0.0, 5.0, v.size)
    f = clean.copy()
    f[11] += 300.0
    kept = fit_quadratic_robust(v, f, prior=PRIOR, huber_k=None, outlier_threshold_std=2.0)
    reference = fit_quadratic_robust(np.delete(v, 11), np.delete(clean, 11), prior=PRIOR,
                                     huber_k=None)
    assert kept.n_outliers == 1 and not kept.inliers[11] and kept.inliers.sum() == v.size - 1
    np.testing.assert_allclose(kept.coefficients, reference.coefficients, rtol=1e-6, atol=1e-6)
    pulled = fit_quadratic_robust(v, f, prior=PRIOR, huber_k=None)
    assert abs(pulled.force_n(v[11]) - TRUE.force_n(v[11])) > 5.0 * abs(
        kept.force_n(v[11]) - TRUE.force_n(v[11]))
