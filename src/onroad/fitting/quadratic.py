"""Quadratic road-load fit F(v) = f0 + f1*v + f2*v^2 with outlier rejection (seed section 3.3.1).

v in km/h, F in N. The fit uses the points inside a speed range; optionally it drops the points
farther from a first fit than ``outlier_threshold_std`` standard deviations of the residuals and
refits once (the seed's "outlier threshold", Table 3.4 ID 8 / Table 3.5 ID 7; ``None`` keeps
every point). Coefficients may be bounded to be non-negative (rolling resistance, its speed
dependence and aerodynamic drag cannot be negative), which the seed's fit evidently did
(Table 5.8: f1 = 0.0000). Plain numerics; nothing here knows about Kedro.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import lsq_linear

MIN_POINTS_QUADRATIC = 3
"""A quadratic has three coefficients: fewer points cannot determine it."""


class QuadraticFitError(ValueError):
    """The points cannot determine a quadratic (too few, all at one speed, not finite)."""


@dataclass(frozen=True)
class QuadraticFit:
    """Result of :func:`fit_quadratic`.

    Attributes:
        f0_n, f1_n_per_kmh, f2_n_per_kmh2: coefficients (N, N/(km/h), N/(km/h)^2).
        v_min_kmh, v_max_kmh: speed range of the points the fit used.
        n_points: points used; n_outliers: points dropped as outliers.
        residual_std_n: standard deviation of the residuals of the used points, N.
        inliers: boolean mask over the input points (False outside the range or outlier).
    """

    f0_n: float
    f1_n_per_kmh: float
    f2_n_per_kmh2: float
    v_min_kmh: float
    v_max_kmh: float
    n_points: int
    n_outliers: int
    residual_std_n: float
    inliers: np.ndarray

    @property
    def coefficients(self) -> np.ndarray:
        return np.array([self.f0_n, self.f1_n_per_kmh, self.f2_n_per_kmh2])

    def force_n(self, speed_kmh) -> np.ndarray:
        v = np.asarray(speed_kmh, dtype=float)
        return self.f0_n + self.f1_n_per_kmh * v + self.f2_n_per_kmh2 * v * v


def solve_scaled(design: np.ndarray, rhs: np.ndarray, nonnegative: bool) -> np.ndarray:
    """Least squares ``design @ coef = rhs`` with columns scaled so the bounded solver is well
    conditioned (v^2 reaches ~5e4); ``nonnegative``: bounded to >= 0 (BVLS) when the free
    solution has a negative coefficient."""
    scale = np.maximum(np.abs(design).max(axis=0), 1e-12)
    coef, *_ = np.linalg.lstsq(design / scale, rhs, rcond=None)
    coef = coef / scale
    if nonnegative and np.any(coef < 0):
        res = lsq_linear(design / scale, rhs, bounds=(0.0, np.inf), method="bvls")
        coef = res.x / scale
    return coef


def _solve(v: np.ndarray, f: np.ndarray, w: np.ndarray | None, nonnegative: bool) -> np.ndarray:
    design = np.column_stack((np.ones_like(v), v, v * v))
    rhs = f
    if w is not None:
        sw = np.sqrt(w)
        design, rhs = design * sw[:, None], f * sw
    return solve_scaled(design, rhs, nonnegative)


def outlier_inliers(v: np.ndarray, resid: np.ndarray, use: np.ndarray, threshold_std: float,
                    need: int, min_speeds: int) -> np.ndarray | None:
    """The seed's outlier rule: the ``use`` points within ``threshold_std`` standard deviations
    of the residuals (``resid`` of a first fit, N, over all points). None when nothing is to be
    dropped or too few points (< ``need``) or distinct speeds (< ``min_speeds``) would remain:
    then the first fit stands. Raises :class:`QuadraticFitError` for a threshold <= 0."""
    thr = float(threshold_std)
    if thr <= 0:
        raise QuadraticFitError(f"outlier_threshold_std must be > 0 or None, got {thr}")
    sd = float(np.std(resid[use]))
    if not sd > 0:
        return None
    keep = use & (np.abs(resid) <= thr * sd)
    if keep.sum() == use.sum() or keep.sum() < need or np.unique(v[keep]).size < min_speeds:
        return None
    return keep


def fit_quadratic(
    speed_kmh,
    force_n,
    v_min_kmh: float | None = None,
    v_max_kmh: float | None = None,
    outlier_threshold_std: float | None = None,
    nonnegative: bool = False,
    weights=None,
    min_points: int = MIN_POINTS_QUADRATIC,
) -> QuadraticFit:
    """Least-squares quadratic through (speed_kmh, force_n) inside ``[v_min_kmh, v_max_kmh]``.

    Raises :class:`QuadraticFitError` when fewer than ``max(3, min_points)`` finite points lie in
    the range or they span fewer than three distinct speeds.
    """
    v = np.asarray(speed_kmh, dtype=float)
    f = np.asarray(force_n, dtype=float)
    if v.shape != f.shape:
        raise QuadraticFitError(f"speed ({v.shape}) and force ({f.shape}) differ in shape")
    w = None if weights is None else np.asarray(weights, dtype=float)
    lo = -np.inf if v_min_kmh is None else float(v_min_kmh)
    hi = np.inf if v_max_kmh is None else float(v_max_kmh)
    use = np.isfinite(v) & np.isfinite(f) & (v >= lo) & (v <= hi)
    if w is not None:
        use &= np.isfinite(w) & (w > 0)
    need = max(MIN_POINTS_QUADRATIC, int(min_points))
    if use.sum() < need or np.unique(v[use]).size < MIN_POINTS_QUADRATIC:
        raise QuadraticFitError(
            f"{int(use.sum())} point(s) at {np.unique(v[use]).size} distinct speed(s) lie in "
            f"[{lo:g}, {hi:g}] km/h, but the quadratic fit needs at least {need} points at "
            f"{MIN_POINTS_QUADRATIC} distinct speeds"
        )
    coef = _solve(v[use], f[use], None if w is None else w[use], nonnegative)
    n_out = 0
    if outlier_threshold_std is not None:
        resid = f - (coef[0] + coef[1] * v + coef[2] * v * v)
        keep = outlier_inliers(v, resid, use, outlier_threshold_std, need, MIN_POINTS_QUADRATIC)
        if keep is not None:
            n_out = int(use.sum() - keep.sum())
            use = keep
            coef = _solve(v[use], f[use], None if w is None else w[use], nonnegative)
    resid = f[use] - (coef[0] + coef[1] * v[use] + coef[2] * v[use] ** 2)
    return QuadraticFit(
        f0_n=float(coef[0]),
        f1_n_per_kmh=float(coef[1]),
        f2_n_per_kmh2=float(coef[2]),
        v_min_kmh=float(v[use].min()),
        v_max_kmh=float(v[use].max()),
        n_points=int(use.sum()),
        n_outliers=n_out,
        residual_std_n=float(np.std(resid)),
        inliers=use,
    )
