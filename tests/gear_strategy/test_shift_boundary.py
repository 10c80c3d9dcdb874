"""Numerics of the boundary: DBSCAN, merging, medoids, the anchored spline."""

import numpy as np
import pytest

from onroad.fitting import shift_boundary as sb


def _line(n=40, seed=0):
    rng = np.random.default_rng(seed)
    x = np.linspace(0, 1, n)
    return np.column_stack([x, 0.5 * x + rng.normal(0, 0.005, n)])


def test_dbscan_flags_a_point_far_off_the_line_only():
    pts = np.vstack([_line(), [[0.5, 0.9]]])
    mask, eps = sb.dbscan_outliers(pts, 0.05, 3)
    assert mask[-1] and mask[:-1].sum() == 0 and eps == 0.05


def test_sparse_data_raise_epsilon_only_with_min_core_share():
    pts = np.vstack([_line(12), [[0.5, 0.9]]])
    mask, _ = sb.dbscan_outliers(pts, 0.05, 4)
    assert mask.all()  # the seed's radius is too small for 12 points: everything is noise
    mask, eps = sb.dbscan_outliers(pts, 0.05, 4, min_core_share=0.8)
    assert eps > 0.05 and mask[-1] and not mask[:-1].any()
    with pytest.raises(sb.ShiftBoundaryError, match="epsilon"):
        sb.dbscan_outliers(pts, 0.0, 4)


def test_merge_keeps_weighted_means_and_never_spans_more_than_the_threshold():
    pts = np.array([[0.0, 0.0], [0.001, 0.0], [0.5, 0.5], [0.5, 0.503], [1.0, 1.0]])
    merged, w, group = sb.merge_close_points(pts, 0.005)
    assert len(merged) == 3 and w.tolist() == [2.0, 2.0, 1.0]
    assert merged[0] == pytest.approx([0.0005, 0.0])
    assert group.tolist() == [0, 0, 1, 1, 2]
    merged0, w0, _ = sb.merge_close_points(pts, 0.0)
    assert len(merged0) == 5 and w0.sum() == 5


def test_medoids_are_member_points_ordered_by_first_coordinate():
    pts = _line(30)
    idx, labels = sb.kmeans_medoids(pts, 5)
    assert len(idx) == 5 and np.all(np.diff(pts[idx, 0]) > 0)
    assert set(labels.tolist()) == set(range(5))
    with pytest.raises(sb.TooFewEventsError, match="found 3 event.*at least 5"):
        sb.kmeans_medoids(pts[:3], 5)


def test_linear_spline_recovers_a_corner_and_holds_the_ends():
    x = np.linspace(0, 1, 41)
    y = np.where(x < 0.5, 0.2, 0.2 + (x - 0.5) * 1.2)  # flat, then rising: a corner at 0.5
    fit = sb.fit_anchored_spline(x, y, np.ones_like(x), x[::8], y[::8], order=1, n_knots=1,
                                 fit_emphasis=0.3, knot_placement="uniform")
    assert fit.interior_knots.tolist() == [0.5]
    assert np.max(np.abs(fit(x) - y)) < 1e-9
    noisy = y + np.random.default_rng(1).normal(0, 0.02, x.size)
    fit = sb.fit_anchored_spline(x, noisy, np.ones_like(x), x[::8], noisy[::8], order=2, n_knots=3)
    assert fit(np.array([0.0]))[0] == pytest.approx(noisy[0])  # anchored exactly at both ends
    assert fit(np.array([1.0]))[0] == pytest.approx(noisy[-1])


def test_fit_emphasis_pulls_the_spline_towards_the_medoids():
    x = np.linspace(0, 1, 30)
    y = np.full_like(x, 0.5)
    mx, my = np.array([0.3, 0.6]), np.array([0.7, 0.7])
    low = sb.fit_anchored_spline(x, y, np.ones_like(x), mx, my, order=1, n_knots=2, fit_emphasis=0.1)
    high = sb.fit_anchored_spline(x, y, np.ones_like(x), mx, my, order=1, n_knots=2, fit_emphasis=0.9)
    assert high(np.array([0.45]))[0] > low(np.array([0.45]))[0] + 0.05


def test_unsupported_knots_are_reduced_and_too_few_points_is_an_error():
    x = np.array([0.0, 0.01, 0.02, 0.98, 0.99, 1.0])
    fit = sb.fit_anchored_spline(x, x, np.ones_like(x), x[:0], x[:0], order=1, n_knots=5,
                                 fit_emphasis=0.0, knot_placement="uniform")
    assert fit.diagnostics["n_knots_used"] < 5
    with pytest.raises(sb.TooFewEventsError, match="found 3 event"):
        sb.fit_anchored_spline(x[:3], x[:3], np.ones(3), x[:0], x[:0], order=2)
    with pytest.raises(sb.ShiftBoundaryError, match="same abscissa"):
        sb.fit_anchored_spline(np.ones(6), x, np.ones(6), x[:0], x[:0])


def test_robust_location_ignores_a_gross_outlier():
    v = np.array([54.0, 54.3, 53.8, 54.1, 53.9, 20.0])
    loc, n = sb.robust_location(v)
    assert loc == pytest.approx(54.0, abs=0.1) and n == 5


def test_weighted_kmeans_finds_separated_clusters_and_respects_weights():
    rng = np.random.default_rng(3)
    centres = np.array([[0.1, 0.1], [0.5, 0.9], [0.9, 0.2]])
    pts = np.vstack([c + rng.normal(0, 0.01, (10, 2)) for c in centres])
    found, labels, j = sb.weighted_kmeans(pts, 3, random_state=1)
    assert np.allclose(np.sort(found[:, 0]), np.sort(centres[:, 0]), atol=0.02)
    assert len(set(labels[:10])) == 1 and len(set(labels)) == 3
    # a heavy point pulls its cluster's mean towards it (eq. 2.27 with weights)
    two = np.array([[0.0, 0.0], [1.0, 0.0]])
    c, _, _ = sb.weighted_kmeans(two, 1, np.array([3.0, 1.0]))
    assert c[0] == pytest.approx([0.25, 0.0])
