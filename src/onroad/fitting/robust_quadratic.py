"""Robust, physically anchored quadratic road-load fit ``F(v) = f0 + f1*v + f2*v^2``.

v in km/h, F in N. Two additions to :func:`onroad.fitting.quadratic.fit_quadratic`:

* **Huber regression** (iteratively reweighted least squares): a point whose residual exceeds
  ``huber_k`` robust standard deviations (1.4826 x the median absolute residual) weighs
  ``huber_k / |u|`` instead of 1, so a segment behind a truck (drafting) or in a gust moves the
  curve little, without the all-or-nothing cut of an outlier threshold.
* **Coefficient priors** (Gaussian, as extra least-squares rows): ``f2`` about the aerodynamic
  drag of the vehicle's drag coefficient and frontal area, ``f1`` about zero. With points over
  a wide speed range the data decide; with a handful of points over a narrow range (a
  suspension level the vehicle only holds below 60 km/h) the three coefficients are not
  identifiable and the prior keeps the curve physical instead of letting ``f0`` and ``f2`` trade
  off by hundreds of newtons. The prior's row weights use the points' own scatter (a robust
  scale of the residuals), so a prior standard deviation means what it says.

Plain numerics; nothing here knows about Kedro.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from onroad.fitting.quadratic import (
    MIN_POINTS_QUADRATIC,
    outlier_inliers,
    QuadraticFit,
    QuadraticFitError,
    solve_scaled,
)

MAD_TO_STD = 1.4826
"""Median absolute deviation to standard deviation of a normal distribution."""


@dataclass(frozen=True)
class CoefficientPrior:
    """Gaussian priors on the coefficients; ``None`` = no prior on that coefficient.

    Attributes:
        f1_n_per_kmh, f1_std_n_per_kmh: mean and standard deviation of f1, N/(km/h).
        f2_n_per_kmh2, f2_std_n_per_kmh2: mean and standard deviation of f2, N/(km/h)^2.
    """

    f1_n_per_kmh: float | None = None
    f1_std_n_per_kmh: float | None = None
    f2_n_per_kmh2: float | None = None
    f2_std_n_per_kmh2: float | None = None

    def rows(self) -> list[tuple[int, float, float]]:
        """(coefficient index, mean, std) of every prior that is set."""
        out = []
        for k, mean, std in ((1, self.f1_n_per_kmh, self.f1_std_n_per_kmh),
                             (2, self.f2_n_per_kmh2, self.f2_std_n_per_kmh2)):
            if mean is not None and std is not None:
                if not std > 0:
                    raise QuadraticFitError(f"prior standard deviation of f{k} must be > 0, got {std}")
                out.append((k, float(mean), float(std)))
        return out


def aero_f2_n_per_kmh2(drag_coefficient: float, frontal_area_m2: float,
                       air_density_kg_m3: float) -> float:
    """Aerodynamic drag coefficient of the road-load curve, N/(km/h)^2:
    ``0.5 rho c_w A`` (N/(m/s)^2) over 3.6^2."""
    return 0.5 * air_density_kg_m3 * drag_coefficient * frontal_area_m2 / 3.6 ** 2


def robust_scale_n(residual_n: np.ndarray, weights: np.ndarray) -> float:
    """Robust standard deviation of the residuals, N: 1.4826 x the weighted median of |r|."""
    r = np.abs(residual_n)
    order = np.argsort(r)
    cw = np.cumsum(weights[order])
    med = r[order][np.searchsorted(cw, 0.5 * cw[-1])]
    return float(MAD_TO_STD * med)


def _weighted_solve(v: np.ndarray, f: np.ndarray, w: np.ndarray, prior: CoefficientPrior,
                    sigma_n: float, nonnegative: bool) -> np.ndarray:
    """Least squares of the points (row weight sqrt(w)/sigma) and the prior rows (1/std)."""
    x = np.column_stack((np.ones_like(v), v, v * v))
    sw = np.sqrt(w / np.mean(w)) / sigma_n
    design, rhs = [x * sw[:, None]], [f * sw]
    for k, mean, std in prior.rows():
        row = np.zeros((1, 3))
        row[0, k] = 1.0 / std
        design.append(row)
        rhs.append(np.array([mean / std]))
    return solve_scaled(np.vstack(design), np.concatenate(rhs), nonnegative)


def fit_quadratic_robust(
    speed_kmh,
    force_n,
    v_min_kmh: float | None = None,
    v_max_kmh: float | None = None,
    weights=None,
    prior: CoefficientPrior | None = None,
    huber_k: float | None = 1.345,
    nonnegative: bool = True,
    min_points: int = MIN_POINTS_QUADRATIC,
    min_scale_n: float = 1.0,
    max_iterations: int = 30,
    outlier_threshold_std: float | None = None,
) -> QuadraticFit:
    """Huber quadratic with coefficient priors through the points in ``[v_min_kmh, v_max_kmh]``.

    ``huber_k`` None = plain (weighted) least squares with the priors. ``min_scale_n`` bounds the
    points' robust scale from below (N) so a perfect fit cannot make the prior vanish.
    ``n_outliers`` counts the points that ended down-weighted below one half.
    ``outlier_threshold_std`` (the seed's outlier threshold, as in
    :func:`~onroad.fitting.quadratic.fit_quadratic`): the points farther from the fit than this
    many standard deviations of its residuals are dropped and the fit is repeated once; they
    count in ``n_outliers`` and are False in ``inliers``.

    Raises :class:`QuadraticFitError` when fewer than ``min_points`` finite points lie in the
    range. With a prior on f2, two distinct speeds suffice; without, three.
    """
    v = np.asarray(speed_kmh, dtype=float)
    f = np.asarray(force_n, dtype=float)
    if v.shape != f.shape:
        raise QuadraticFitError(f"speed ({v.shape}) and force ({f.shape}) differ in shape")
    prior = prior or CoefficientPrior()
    w = np.ones_like(v) if weights is None else np.asarray(weights, dtype=float)
    lo = -np.inf if v_min_kmh is None else float(v_min_kmh)
    hi = np.inf if v_max_kmh is None else float(v_max_kmh)
    use = np.isfinite(v) & np.isfinite(f) & (v >= lo) & (v <= hi) & np.isfinite(w) & (w > 0)
    need_speeds = MIN_POINTS_QUADRATIC - len(prior.rows())
    need = max(need_speeds, int(min_points))
    if use.sum() < need or np.unique(v[use]).size < max(1, need_speeds):
        raise QuadraticFitError(
            f"{int(use.sum())} point(s) at {np.unique(v[use]).size} distinct speed(s) lie in "
            f"[{lo:g}, {hi:g}] km/h, but the fit needs at least {need} points (at "
            f"{max(1, need_speeds)} distinct speed(s) or more)")
    vu, fu, wu = v[use], f[use], w[use]
    # start where the priors dominate (a huge point scale), so the first residuals measure the
    # points' scatter about a physical curve, not an over-fit; then iterate scale and weights
    coef = _weighted_solve(vu, fu, wu, prior, 1e6, nonnegative)
    hub = np.ones_like(vu)
    n_free = MIN_POINTS_QUADRATIC - len(prior.rows())
    dof = np.sqrt(vu.size / max(vu.size - n_free, 1))
    sigma = min_scale_n
    for _ in range(max_iterations):
        resid = fu - (coef[0] + coef[1] * vu + coef[2] * vu * vu)
        sigma = max(dof * robust_scale_n(resid, wu), min_scale_n)
        if huber_k is not None:
            u = np.abs(resid) / (float(huber_k) * sigma)
            hub = np.where(u > 1.0, 1.0 / np.maximum(u, 1e-12), 1.0)
        new = _weighted_solve(vu, fu, wu * hub, prior, sigma, nonnegative)
        if np.allclose(new, coef, rtol=1e-6, atol=1e-9):
            coef = new
            break
        coef = new
    resid = fu - (coef[0] + coef[1] * vu + coef[2] * vu * vu)
    fit = QuadraticFit(
        f0_n=float(coef[0]), f1_n_per_kmh=float(coef[1]), f2_n_per_kmh2=float(coef[2]),
        v_min_kmh=float(vu.min()), v_max_kmh=float(vu.max()), n_points=int(use.sum()),
        n_outliers=int((hub < 0.5).sum()), residual_std_n=float(np.std(resid)), inliers=use,
    )
    if outlier_threshold_std is None:
        return fit
    keep = outlier_inliers(v, f - fit.force_n(v), use, outlier_threshold_std, need,
                           max(1, need_speeds))
    if keep is None:
        return fit
    refit = fit_quadratic_robust(
        v, np.where(keep, f, np.nan), v_min_kmh, v_max_kmh, w, prior, huber_k, nonnegative,
        min_points, min_scale_n, max_iterations)
    return replace(refit, n_outliers=refit.n_outliers + int(use.sum() - keep.sum()))
