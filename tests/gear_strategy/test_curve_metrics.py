"""Curve metrics: known distances between known polylines."""

import numpy as np
import pytest

from onroad.fitting import curve_metrics as cm

REF = np.array([[75.0, 0.0], [75.0, 175.0], [120.0, 300.0]])


def test_identical_curves_have_zero_distance():
    assert cm.horizontal_deviation_kmh(REF, REF)["mean_kmh"] == pytest.approx(0.0, abs=1e-12)
    assert cm.hausdorff_distance(REF, REF) == pytest.approx(0.0, abs=1e-12)
    assert cm.discrete_frechet_distance(REF, REF) == pytest.approx(0.0, abs=1e-12)
    assert cm.parametric_rmse(REF, REF) == pytest.approx(0.0, abs=1e-12)


def test_a_curve_shifted_in_speed_deviates_by_the_shift_in_kmh():
    shifted = REF + [4.0, 0.0]
    h = cm.horizontal_deviation_kmh(shifted, REF)
    assert h["mean_kmh"] == pytest.approx(4.0, abs=1e-9)
    assert h["max_kmh"] == pytest.approx(4.0, abs=1e-9)
    assert h["signed_mean_kmh"] == pytest.approx(4.0, abs=1e-9)  # estimate shifts later
    assert cm.horizontal_deviation_kmh(REF, shifted)["signed_mean_kmh"] == pytest.approx(-4.0)
    # a km/h vs m/s slip is not a small error: 75 km/h read as 20.8 "km/h"
    slip = REF * [1 / 3.6, 1.0]
    assert cm.horizontal_deviation_kmh(slip, REF)["mean_kmh"] > 40.0


def test_shape_distances_in_the_normalised_plane():
    k = np.array([1 / 150.0, 1 / 357.0])
    shifted = REF + [3.0, 0.0]
    # pure translation: Hausdorff <= shift, Frechet = shift (same parametrisation), RMSE = shift
    assert cm.hausdorff_distance(shifted * k, REF * k) <= 3.0 / 150 + 1e-9
    assert cm.discrete_frechet_distance(shifted * k, REF * k) == pytest.approx(3.0 / 150, rel=1e-6)
    assert cm.parametric_rmse(shifted, REF) == pytest.approx(3.0, rel=1e-9)
    # Frechet >= Hausdorff always
    other = np.array([[70.0, 0.0], [90.0, 150.0], [110.0, 300.0]])
    assert cm.discrete_frechet_distance(other * k, REF * k) >= cm.hausdorff_distance(other * k, REF * k) - 1e-3


def test_orientation_matters_for_parametric_rmse_and_orient_by_fixes_it():
    rev = REF[::-1]
    assert cm.parametric_rmse(rev, REF) > 50
    assert cm.parametric_rmse(cm.orient_by(rev), cm.orient_by(REF)) == pytest.approx(0.0, abs=1e-12)


def test_horizontal_segment_and_turning_curves():
    line = np.array([[60.0, 100.0], [90.0, 100.0], [90.0, 200.0]])
    assert sorted(cm.speeds_at_torque(line, 100.0)) == [60.0, 90.0, 90.0]
    assert cm.speeds_at_torque(line, 150.0).tolist() == [90.0]
    assert cm.speeds_at_torque(line, 250.0).size == 0


def test_no_common_range_is_a_clear_error():
    a = np.array([[70.0, 0.0], [70.0, 100.0]])
    b = np.array([[70.0, 150.0], [80.0, 300.0]])
    with pytest.raises(cm.CurveMetricError, match="no common range"):
        cm.horizontal_deviation_kmh(a, b)
    with pytest.raises(cm.CurveMetricError, match="at least 2"):
        cm.as_polyline([1.0], [np.nan])


def test_clip_to_range_cuts_segments_at_the_limits():
    c = cm.clip_to_range(REF, 100.0, 200.0)
    assert c[:, 1].min() == pytest.approx(100.0)
    assert c[:, 1].max() == pytest.approx(200.0)
    assert c[-1, 0] == pytest.approx(75.0 + 45.0 * 25.0 / 125.0)
