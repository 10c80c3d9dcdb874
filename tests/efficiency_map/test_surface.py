"""2-D smoothing on the operating plane: each method recovers a known smooth surface."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.fitting.surface import (
    SurfaceSpecError,
    cell_estimates,
    idw,
    normalise_surface_spec,
    smooth_surface,
)


def surface(x, y):
    return 0.85 + 0.08 * x - 0.25 * (y - 0.5) ** 2


@pytest.fixture(scope="module")
def noisy():
    rng = np.random.default_rng(3)
    n = 20_000
    x, y = rng.uniform(0, 1, n), rng.uniform(0, 1, n)
    return x, y, surface(x, y) + rng.normal(0, 0.02, n)


@pytest.mark.parametrize(
    "spec, tol",
    [
        ({"method": "idw", "power": 0.8, "neighbours": 20}, 0.0075),
        ({"method": "gaussian", "sigma_bins": 1.0, "n_bins": 30}, 0.004),
        ({"method": "grid", "interpolation": "linear", "n_bins": 30}, 0.006),
        ({"method": "grid", "interpolation": "cubic", "n_bins": 30}, 0.006),
        ({"method": "grid", "interpolation": "nearest", "n_bins": 30}, 0.008),
        ({"method": "random_forest", "n_estimators": 20, "max_depth": 8}, 0.008),
    ],
)
def test_methods_recover_surface_from_noise(noisy, spec, tol):
    x, y, z = noisy
    out = smooth_surface(x, y, z, spec)
    rmse = np.sqrt(np.mean((out - surface(x, y)) ** 2))
    assert rmse < tol  # noise is 0.02: every method must remove most of it
    assert rmse < 0.5 * np.sqrt(np.mean((z - surface(x, y)) ** 2))


def test_none_is_identity(noisy):
    x, y, z = noisy
    np.testing.assert_array_equal(smooth_surface(x, y, z, {"method": "none"}), z)


def test_gaussian_keeps_a_constant_field_at_the_edges():
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 1, 3000), rng.uniform(0, 1, 3000)
    out = smooth_surface(x, y, np.full(3000, 0.9), {"method": "gaussian", "sigma_bins": 3.0})
    np.testing.assert_allclose(out, 0.9, atol=1e-12)


def test_idw_limits():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [5.0, 5.0]])
    vals = np.array([1.0, 2.0, 3.0, 100.0])
    q = np.array([[0.1, 0.0]])
    assert idw(pts, vals, q, power=2, neighbours=1)[0] == 1.0  # k=1: the nearest value
    assert idw(pts, vals, q, power=0, neighbours=3)[0] == pytest.approx(2.0)  # p=0: the mean
    # higher power is more local: closer to the nearest value
    assert abs(idw(pts, vals, q, 3, 3)[0] - 1.0) < abs(idw(pts, vals, q, 0.8, 3)[0] - 1.0)
    # chunked queries give the same values
    rng = np.random.default_rng(1)
    p = rng.uniform(0, 1, (500, 2))
    v = rng.uniform(0, 1, 500)
    np.testing.assert_allclose(idw(p, v, p, 0.8, 7, chunk_size=37), idw(p, v, p, 0.8, 7))


def test_cell_plane_estimate_is_exact_on_a_plane_off_centre():
    rng = np.random.default_rng(2)
    n = 400
    group = rng.integers(0, 4, n)
    dx, dy = rng.uniform(0.1, 0.5, n), rng.uniform(-0.5, 0.0, n)  # centroid off the node
    z = 0.8 + 0.1 * dx - 0.05 * dy + 0.02 * group
    est, cnt, _ = cell_estimates(group, dx, dy, z, 5)
    np.testing.assert_allclose(est[:4], 0.8 + 0.02 * np.arange(4), atol=1e-10)
    assert np.isnan(est[4]) and cnt[4] == 0 and cnt.sum() == n
    mean, _, _ = cell_estimates(group, dx, dy, z, 5, method="mean")
    assert np.all(np.abs(mean[:4] - est[:4]) > 0.02)  # the plain mean is biased here


@pytest.mark.parametrize(
    "spec, match",
    [
        ({"method": "kriging"}, "unknown"),
        ({"method": "idw", "neighbours": 0}, "neighbours"),
        ({"method": "idw", "radius": 3}, "no parameter"),
        ({"method": "grid", "interpolation": "spline"}, "interpolation"),
        ({"method": "gaussian", "sigma_bins": 0}, "sigma_bins"),
    ],
)
def test_bad_specs(spec, match):
    with pytest.raises(SurfaceSpecError, match=match):
        normalise_surface_spec(spec)


def test_cell_plane_with_min_spread_is_still_exact_on_a_plane():
    rng = np.random.default_rng(4)
    n = 600
    group = rng.integers(0, 3, n)
    dx, dy = rng.uniform(-0.2, 0.8, n), rng.uniform(-0.9, 0.1, n)  # std ~0.29 in both axes
    z = 0.8 + 0.1 * dx - 0.05 * dy + 0.02 * group
    est, _, _ = cell_estimates(group, dx, dy, z, 3, min_spread=0.15)
    np.testing.assert_allclose(est, 0.8 + 0.02 * np.arange(3), atol=1e-10)


def test_cell_plane_does_not_extrapolate_across_one_trajectory():
    """Samples of one trajectory (a line in the plane, here at dy ~ 0.5 with 0.01 jitter): the
    slope across the line is fitted to noise. With ``min_spread`` the estimate is the line's
    value at the node's projection (its slope *along* the line is still used); without, the
    plane extrapolates the noise-slope to the node."""
    rng = np.random.default_rng(7)
    n = 40
    dx = np.linspace(0.1, 0.9, n)  # the node (0, 0) lies off both ends of the line
    dy = 0.5 + rng.normal(0, 0.01, n)
    z = 0.7 + 0.2 * dx + rng.normal(0, 0.01, n)  # no dependence on dy at all
    group = np.zeros(n, dtype=int)
    est, _, _ = cell_estimates(group, dx, dy, z, 1, min_spread=0.15)
    assert est[0] == pytest.approx(0.7, abs=0.01)  # along-line slope kept, none across
    plain, _, _ = cell_estimates(group, dx, dy, z, 1)
    assert abs(plain[0] - 0.7) > 0.03  # the ordinary plane extrapolates a noise slope
    mean, _, _ = cell_estimates(group, dx, dy, z, 1, method="mean")
    assert mean[0] == pytest.approx(0.8, abs=0.01)  # the plain mean ignores the slope
    with pytest.raises(SurfaceSpecError, match="min_spread"):
        cell_estimates(group, dx, dy, z, 1, min_spread=-0.1)
