"""Distances between two shift-boundary polylines in the speed–torque plane.

A boundary is a polyline of points ``(vehicle_speed_kmh, motor_torque_nm)`` in order along the
line. Four measures compare an estimated boundary with a reference one (docs/gear_strategy.md
gives the formulas):

* :func:`horizontal_deviation_kmh` — at each torque level of the common torque range, the speed
  difference (km/h) between the curves; mean and max. This is how an engineer reads a shift map:
  "at 100 N m the car shifts 3 km/h later".
* :func:`hausdorff_distance` and :func:`discrete_frechet_distance` — shape distances in the
  *normalised* plane (speed / speed scale, torque / torque scale; dimensionless).
* :func:`parametric_rmse` — the seed study's "parametric RMSE" (section 4.3): both curves are
  resampled at equal arc-length steps and the RMSE of the point-to-point distances is taken. In
  the raw (km/h, N m) plane this mixes units (the seed's 13.45 / 9.96 are such numbers); in the
  normalised plane it is dimensionless.

Knows nothing about Kedro.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "CurveMetricError",
    "as_polyline",
    "orient_by",
    "resample_by_arc_length",
    "speeds_at_torque",
    "common_range",
    "clip_to_range",
    "horizontal_deviation_kmh",
    "hausdorff_distance",
    "discrete_frechet_distance",
    "parametric_rmse",
]


class CurveMetricError(ValueError):
    """A curve that cannot be compared (too few points, NaN, no common range)."""


def as_polyline(speed_kmh: np.ndarray, torque_nm: np.ndarray, name: str = "curve") -> np.ndarray:
    """Stack a polyline as an ``(n, 2)`` array ``[speed_kmh, torque_nm]``, NaN rows removed."""
    pts = np.column_stack([np.asarray(speed_kmh, float), np.asarray(torque_nm, float)])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if len(pts) < 2:
        raise CurveMetricError(f"{name}: a polyline needs at least 2 finite points, got {len(pts)}")
    return pts


def orient_by(points: np.ndarray, column: int = 1) -> np.ndarray:
    """Return the polyline running from its low end to its high end in ``column`` (default
    torque), so that two curves are traversed in the same direction."""
    return points if points[0, column] <= points[-1, column] else points[::-1].copy()


def resample_by_arc_length(points: np.ndarray, n_points: int) -> np.ndarray:
    """``n_points`` points at equal arc-length steps along the polyline (ends included)."""
    if n_points < 2:
        raise CurveMetricError(f"n_points must be >= 2, got {n_points}")
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate(([0.0], np.cumsum(seg)))
    if s[-1] <= 0.0:
        return np.repeat(points[:1], n_points, axis=0)
    target = np.linspace(0.0, s[-1], n_points)
    return np.column_stack([np.interp(target, s, points[:, k]) for k in range(points.shape[1])])


def common_range(a: np.ndarray, b: np.ndarray, column: int = 1) -> tuple[float, float]:
    """Overlap ``(lo, hi)`` of the two curves' ranges in ``column`` (default torque)."""
    lo = max(a[:, column].min(), b[:, column].min())
    hi = min(a[:, column].max(), b[:, column].max())
    if not hi > lo:
        raise CurveMetricError(
            f"the curves have no common range in column {column} (estimated "
            f"{a[:, column].min():.1f}..{a[:, column].max():.1f}, reference "
            f"{b[:, column].min():.1f}..{b[:, column].max():.1f})"
        )
    return float(lo), float(hi)


def clip_to_range(points: np.ndarray, lo: float, hi: float, column: int = 1) -> np.ndarray:
    """The parts of the polyline with ``lo <= points[:, column] <= hi``, in order (segments
    crossing a limit are cut at it)."""
    out: list[np.ndarray] = []
    for p, q in zip(points[:-1], points[1:]):
        a, b = p[column], q[column]
        if a == b:
            if lo <= a <= hi:
                out += [p, q]
            continue
        f0, f1 = sorted(((lo - a) / (b - a), (hi - a) / (b - a)))
        f0, f1 = max(f0, 0.0), min(f1, 1.0)
        if f1 < f0:
            continue
        out += [p + f0 * (q - p), p + f1 * (q - p)]
    if len(out) < 2:
        raise CurveMetricError(f"no part of the curve lies in {lo:.1f}..{hi:.1f}")
    arr = np.asarray(out)
    keep = np.concatenate(([True], np.any(np.diff(arr, axis=0) != 0, axis=1)))
    return arr[keep] if keep.sum() >= 2 else arr[:2]


def speeds_at_torque(points: np.ndarray, torque_nm: float) -> np.ndarray:
    """All speeds (km/h) where the polyline crosses the torque level ``torque_nm``.

    A horizontal segment lying exactly on the level contributes both of its end speeds.
    """
    v, t = points[:, 0], points[:, 1]
    out: list[float] = []
    for k in range(len(points) - 1):
        t0, t1 = t[k], t[k + 1]
        lo, hi = min(t0, t1), max(t0, t1)
        if not lo <= torque_nm <= hi:
            continue
        if t1 == t0:
            out.extend([v[k], v[k + 1]])
        else:
            f = (torque_nm - t0) / (t1 - t0)
            out.append(v[k] + f * (v[k + 1] - v[k]))
    return np.asarray(out, dtype=float)


def _crossings(points: np.ndarray, levels: np.ndarray) -> np.ndarray:
    """Speeds where the polyline crosses each torque level: ``(n_levels, 2 * n_segments)``,
    NaN where a segment does not cross (vectorised :func:`speeds_at_torque`)."""
    v0, v1 = points[:-1, 0], points[1:, 0]
    t0, t1 = points[:-1, 1], points[1:, 1]
    lv = levels[:, None]
    inside = (lv >= np.minimum(t0, t1)) & (lv <= np.maximum(t0, t1))
    flat = t1 == t0
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(flat, 0.0, (lv - t0) / np.where(flat, 1.0, t1 - t0))
    first = np.where(inside, v0 + f * (v1 - v0), np.nan)
    second = np.where(inside & flat, v1, np.nan)  # a flat segment on the level: both ends
    return np.concatenate([first, second], axis=1)


def horizontal_deviation_kmh(
    estimated: np.ndarray, reference: np.ndarray, n_levels: int = 200
) -> dict[str, float]:
    """Speed deviation (km/h) of ``estimated`` from ``reference`` over their common torque range.

    At ``n_levels`` torque levels ``T_j`` evenly spread over the overlap of the two curves' torque
    ranges, ``d_j = min |v_est(T_j) - v_ref(T_j)|`` over all crossings of both curves with the
    level (a curve that turns back in torque crosses a level more than once); returns
    ``{"mean_kmh", "max_kmh", "signed_mean_kmh", "torque_min_nm", "torque_max_nm", "n_levels"}``.
    ``signed_mean_kmh`` > 0 means the estimate shifts later (at higher speed) than the reference,
    taken at the nearest pair of crossings.
    """
    lo, hi = common_range(estimated, reference, 1)
    # interior levels only: the ends are where the curves are least determined
    levels = np.linspace(lo, hi, n_levels + 2)[1:-1]
    ve, vr = _crossings(estimated, levels), _crossings(reference, levels)
    diff = ve[:, :, None] - vr[:, None, :]  # (level, est crossing, ref crossing), NaN = none
    flat = np.abs(diff).reshape(len(levels), -1)
    ok = np.isfinite(flat).any(axis=1)
    if not ok.any():
        raise CurveMetricError("no torque level is crossed by both curves")
    best = np.nanargmin(np.where(np.isfinite(flat[ok]), flat[ok], np.inf), axis=1)
    absd = flat[ok][np.arange(best.size), best]
    signed = diff.reshape(len(levels), -1)[ok][np.arange(best.size), best]
    a = np.asarray(absd)
    return {
        "mean_kmh": float(a.mean()),
        "max_kmh": float(a.max()),
        "signed_mean_kmh": float(np.mean(signed)),
        "torque_min_nm": float(lo),
        "torque_max_nm": float(hi),
        "n_levels": int(a.size),
    }


def _pairwise(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)


def hausdorff_distance(a: np.ndarray, b: np.ndarray, n_points: int = 200) -> float:
    """Symmetric Hausdorff distance between two polylines, each densified to ``n_points``
    equal arc-length points: ``max(max_a min_b |a-b|, max_b min_a |a-b|)``; in the units of the
    plane the points are given in."""
    ra, rb = resample_by_arc_length(a, n_points), resample_by_arc_length(b, n_points)
    d = _pairwise(ra, rb)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def discrete_frechet_distance(a: np.ndarray, b: np.ndarray, n_points: int = 100) -> float:
    """Discrete Fréchet distance (Eiter & Mannila 1994) between two polylines resampled to
    ``n_points`` equal arc-length points each, traversed in the given directions (orient them
    first with :func:`orient_by`); in the units of the plane."""
    ra, rb = resample_by_arc_length(a, n_points), resample_by_arc_length(b, n_points)
    d = _pairwise(ra, rb)
    n, m = d.shape
    ca = np.empty((n, m))
    ca[0, 0] = d[0, 0]
    for i in range(1, n):
        ca[i, 0] = max(ca[i - 1, 0], d[i, 0])
    for j in range(1, m):
        ca[0, j] = max(ca[0, j - 1], d[0, j])
    for i in range(1, n):
        prev = ca[i - 1]
        row = ca[i]
        for j in range(1, m):
            row[j] = max(min(prev[j], prev[j - 1], row[j - 1]), d[i, j])
    return float(ca[-1, -1])


def parametric_rmse(a: np.ndarray, b: np.ndarray, n_points: int = 100) -> float:
    """The seed's parametric RMSE: both polylines (same orientation) resampled to ``n_points``
    at equal arc-length fractions ``s_k = k/(n-1)``, then
    ``sqrt(mean_k |a(s_k) - b(s_k)|^2)`` — in the units of the plane the points are given in."""
    ra, rb = resample_by_arc_length(a, n_points), resample_by_arc_length(b, n_points)
    return float(np.sqrt(np.mean(np.sum((ra - rb) ** 2, axis=1))))
