"""Road-load pipelines, shared mining and evaluation: velocity-domain points from the
per-segment contributions, the robust quadratic fit, the results-contract model, the comparison
with reference models, the filter funnel table and the bootstrap over segments."""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.fitting.quadratic import QuadraticFitError, fit_quadratic
from onroad.fitting.robust_quadratic import CoefficientPrior, aero_f2_n_per_kmh2, fit_quadratic_robust
from onroad.physics.road_load import RoadLoad
from onroad.rlc.data import (
    FUNNEL_COLUMNS,
    COMPARISON_COLUMNS,
    MODEL_KEYS,
    InsufficientPointsError,
    RoadLoadParameterError,
    RlcData,
    require,
)

log = logging.getLogger(__name__)


def aggregate_points(contrib: pd.DataFrame, weights: Mapping[Any, float] | None = None) -> pd.DataFrame:
    """Velocity-domain points from per-segment contributions: per ``group`` the (weighted) mean
    speed and force, the spread of the force across segments and the number of segments.

    Columns: ``group, speed_kmh, force_n, force_std_n, n_segments``. ``weights`` maps segment ->
    multiplicity (bootstrap); absent segments count 0.
    """
    c = contrib
    w = np.ones(len(c)) if weights is None else c["segment"].map(weights).fillna(0.0).to_numpy()
    m = w > 0
    if not m.any():
        return pd.DataFrame(columns=["group", "speed_kmh", "force_n", "force_std_n", "n_segments"])
    grp = c["group"].to_numpy()[m]
    w = w[m]
    v = c["speed_kmh"].to_numpy(dtype=float)[m]
    f = c["force_n"].to_numpy(dtype=float)[m]
    keys, inv = np.unique(grp, return_inverse=True)
    sw = np.bincount(inv, weights=w)
    mv = np.bincount(inv, weights=w * v) / sw
    mf = np.bincount(inv, weights=w * f) / sw
    var = np.bincount(inv, weights=w * (f - mf[inv]) ** 2) / sw
    n = np.bincount(inv, weights=w)
    out = pd.DataFrame({"group": keys, "speed_kmh": mv, "force_n": mf,
                        "force_std_n": np.sqrt(var), "n_segments": n.astype(float)})
    if "n_samples" in c.columns:
        out["n_samples"] = np.bincount(inv, weights=w * c["n_samples"].to_numpy(float)[m])
    return out


ROBUST_FITS = ("none", "huber")
"""``fit_road_load.robust``: least squares (with the seed's optional outlier cut) or Huber."""


def coefficient_prior(params: Mapping[str, Any], vehicle: Mapping[str, Any] | None, label: str):
    """The :class:`~onroad.fitting.robust_quadratic.CoefficientPrior` of ``fit_road_load.prior``:
    ``f2: aero`` = ``0.5 rho c_w A`` from vehicle.yml's ``drag_coefficient`` and
    ``frontal_area_m2`` at ``air_density_kg_m3``, with relative standard deviation
    ``f2_rel_std``; ``f1_n_per_kmh`` / ``f1_std_n_per_kmh`` a prior on f1 (null = none)."""
    spec = dict(params.get("prior") or {})
    f2 = f2_std = None
    source = str(spec.get("f2", "none"))
    if source == "aero":
        need = [k for k in ("drag_coefficient", "frontal_area_m2") if not (vehicle or {}).get(k)]
        if need:
            raise RoadLoadParameterError(
                f"{label}: fit_road_load.prior.f2 is aero, but vehicle.yml lacks {need}; add them "
                "or set prior.f2: none")
        f2 = aero_f2_n_per_kmh2(float(vehicle["drag_coefficient"]), float(vehicle["frontal_area_m2"]),
                                float(spec.get("air_density_kg_m3", 1.2)))
        f2_std = float(spec.get("f2_rel_std", 0.25)) * f2
    elif source != "none":
        raise RoadLoadParameterError(f"{label}: fit_road_load.prior.f2 must be aero or none, got {source!r}")
    f1 = spec.get("f1_n_per_kmh")
    f1_std = spec.get("f1_std_n_per_kmh")
    return CoefficientPrior(None if f1 is None else float(f1), None if f1_std is None else float(f1_std),
                            f2, f2_std)


def fit_points(points: pd.DataFrame, params: Mapping[str, Any], label: str,
               vehicle: Mapping[str, Any] | None = None, funnel=None):
    """Quadratic fit of the points with the ``fit_road_load`` parameters (seed section 3.3.1):
    ``speed_range_kmh``, ``outlier_threshold_std``, ``nonnegative``, ``min_points`` and
    ``weighting`` (``none``: every point counts once, the seed; ``duration``: a point weighs its
    number of samples, so a 60 s cruise hold outweighs a 5 s stub). ``robust: huber`` (with
    ``huber_k``) and ``prior`` (:func:`coefficient_prior`, needs ``vehicle``) select the robust,
    physically anchored fit of :mod:`onroad.fitting.robust_quadratic`; without Huber weights
    the outlier threshold applies to it as to the plain fit. Too few points is an
    :class:`InsufficientPointsError` carrying ``funnel`` (the case is not estimated)."""
    lo, hi = require(params, "speed_range_kmh", "fit_road_load")
    thr = params.get("outlier_threshold_std")
    thr = None if thr in (None, "none", "None") else float(thr)
    weighting = str(params.get("weighting", "none"))
    if weighting not in ("none", "duration"):
        raise RoadLoadParameterError(f"fit_road_load.weighting must be none or duration, got {weighting!r}")
    robust = str(params.get("robust", "none"))
    if robust not in ROBUST_FITS:
        raise RoadLoadParameterError(f"fit_road_load.robust must be one of {ROBUST_FITS}, got {robust!r}")
    weights = None
    if weighting == "duration" and "n_samples" in points.columns:
        weights = points["n_samples"].to_numpy(dtype=float)
    v = points["speed_kmh"].to_numpy(dtype=float)
    f = points["force_n"].to_numpy(dtype=float)
    try:
        if robust == "huber" or params.get("prior"):
            return fit_quadratic_robust(
                v, f, v_min_kmh=lo, v_max_kmh=hi, weights=weights,
                prior=coefficient_prior(params, vehicle, label),
                huber_k=float(params.get("huber_k", 1.345)) if robust == "huber" else None,
                nonnegative=bool(params.get("nonnegative", False)),
                min_points=int(params.get("min_points", 3)),
                outlier_threshold_std=None if robust == "huber" else thr)
        return fit_quadratic(
            v, f, v_min_kmh=lo, v_max_kmh=hi,
            outlier_threshold_std=thr,
            nonnegative=bool(params.get("nonnegative", False)),
            weights=weights,
            min_points=int(params.get("min_points", 3)),
        )
    except QuadraticFitError as exc:
        raise InsufficientPointsError(
            f"{label}: {exc}. Too few speed bins/segments survived the filters in that speed "
            f"range{largest_cut(funnel)}.",
            funnel=list(funnel or ()),
            advice="Record more runs for this case over a wide speed range (the funnel shows "
                   "where they were lost), or lower fit_road_load.min_points.") from exc


CASE_STEPS = ("suspension_level", "drive_mode")
"""Funnel steps that choose the case's samples rather than lose data (not a "cut")."""


def largest_cut(funnel: Any) -> str:
    """``" (the largest cut: <step>, <before> -> <after> samples)"`` for the funnel step that
    removed the largest share of the samples it got (rows with ``step`` and ``n_samples``, in
    order; warning rows with negative counts and the case's own selectors, :data:`CASE_STEPS`,
    are not cuts); "" without one."""
    rows = [r for r in (funnel or ()) if isinstance(r, Mapping)
            and isinstance(r.get("n_samples"), (int, float)) and r["n_samples"] >= 0]
    best, share = None, 0.0
    for before, after in zip(rows, rows[1:]):
        n0, n1 = int(before["n_samples"]), int(after["n_samples"])
        if after.get("step") in CASE_STEPS or n0 <= 0:
            continue
        if (n0 - n1) / n0 > share:
            best, share = (after["step"], n0, n1), (n0 - n1) / n0
    if best is None:
        return ""
    return f" (the largest cut: {best[0]}, {best[1]} -> {best[2]} samples)"


def model_dict(case: str, method: str, fit, n_segments: int, half_width_kmh: float = 0.0,
               speed_range_kmh=(0.0, math.inf), **extra: Any) -> dict[str, Any]:
    """The results-contract model (plus ``extra`` diagnostic keys)."""
    lo, hi = float(speed_range_kmh[0]), float(speed_range_kmh[1])
    out = {
        "case": case, "method": method, "status": "estimated",
        "f0_n": fit.f0_n, "f1_n_per_kmh": fit.f1_n_per_kmh, "f2_n_per_kmh2": fit.f2_n_per_kmh2,
        "v_min_kmh": float(max(lo, fit.v_min_kmh - half_width_kmh)),
        "v_max_kmh": float(min(hi, fit.v_max_kmh + half_width_kmh)),
        "n_segments": int(n_segments), "ci90": {},
    }
    out.update(extra)
    return out


def contract_model(model: Mapping[str, Any]) -> dict[str, Any]:
    """Only the results-contract keys of ``model`` (with ``status`` and ``notes``)."""
    out = {k: model[k] for k in MODEL_KEYS}
    out["status"] = model.get("status", "estimated")
    if model.get("notes"):
        out["notes"] = list(model["notes"])
    return out


def road_load_status(namespace: str):
    """The case-status node function of road-load case ``namespace``."""
    from onroad.estimation import status_record

    def case_status(velocity_bins: Any, road_load_fit: Any) -> dict[str, Any]:
        """Estimated (with the notes of the chain: fallbacks, skipped filters) or not
        estimated (with the reason and the funnel)."""
        notes = getattr(velocity_bins, "notes", ())
        return status_record(namespace, road_load_fit, notes)

    case_status.__doc__ = f"Status of {namespace}: estimated or not, and why."
    return case_status


def rmse_against(model: Mapping[str, Any], reference: Mapping[str, Any]) -> float:
    """RMSE in N between a model dict and a reference entry over their speed-range overlap."""
    from onroad.physics.road_load import rmse_between_n

    return rmse_between_n(RoadLoad.from_mapping(dict(model)), RoadLoad.from_mapping(dict(reference)))


def sweep_loss_common(model: Mapping[str, Any], campaign_reference: Mapping[str, Any],
                      loss_params: Mapping[str, Any]) -> float:
    """RMSE in N of ``model`` against the reference model ``loss_params["reference"]``."""
    name = loss_params.get("reference")
    refs = (campaign_reference or {}).get("road_load") or {}
    if name not in refs:
        raise RoadLoadParameterError(
            f"loss reference {name!r} is not in reference/road_load.yml (models: {sorted(refs)})"
        )
    return rmse_against(model, refs[name])


def compare_with_references(model: Mapping[str, Any], campaign_reference: Mapping[str, Any]) -> pd.DataFrame:
    """Comparison table in the style of the seed's Tables 5.2-5.9: RMSE of the model against
    every reference model over the overlap of the speed ranges. Columns of the results
    contract plus ``overlap_min_kmh``/``overlap_max_kmh``; references without overlap are left
    out (logged)."""
    rows = []
    for name, ref in sorted(((campaign_reference or {}).get("road_load") or {}).items()):
        lo = max(float(model["v_min_kmh"]), float(ref.get("v_min_kmh", 0.0)))
        hi = min(float(model["v_max_kmh"]), float(ref.get("v_max_kmh", 250.0)))
        try:
            rmse = rmse_against(model, ref)
        except ValueError as exc:
            log.warning("%s %s vs %s: %s", model["method"], model["case"], name, exc)
            continue
        rows.append({"case": model["case"], "method": model["method"], "reference": name,
                     "rmse_n": rmse, "overlap_min_kmh": lo, "overlap_max_kmh": hi})
    return pd.DataFrame(rows, columns=[*COMPARISON_COLUMNS, "overlap_min_kmh", "overlap_max_kmh"])


def combine_comparisons(*tables: pd.DataFrame) -> pd.DataFrame:
    """The combined ``road_load_comparison`` (results contract: case, method, reference, rmse_n)."""
    parts = [t.loc[:, list(COMPARISON_COLUMNS)] for t in tables if t is not None and len(t)]
    if not parts:
        return pd.DataFrame(columns=list(COMPARISON_COLUMNS))
    return pd.concat(parts, ignore_index=True)


def funnel_table(data: RlcData, fit_model: Mapping[str, Any]) -> pd.DataFrame:
    """The filter funnel: segments, samples and duration kept after each step, with notes."""
    rows = [dict(r) for r in data.funnel]
    rows.append({"step": "fit_road_load", "kdd_step": "mining",
                 "n_segments": int(fit_model.get("n_segments", 0)),
                 "n_samples": int(fit_model.get("n_points", 0)), "duration_s": float("nan"),
                 "note": f"{fit_model.get('n_points', 0)} points fitted, "
                         f"{fit_model.get('n_outliers', 0)} outliers dropped"})
    for note in data.notes:
        rows.append({"step": "warning", "kdd_step": "", "n_segments": -1, "n_samples": -1,
                     "duration_s": float("nan"), "note": note})
    out = pd.DataFrame(rows, columns=list(FUNNEL_COLUMNS))
    out.insert(0, "method", data.method)
    out.insert(0, "case", data.case)
    return out


def estimate_uncertainty(data: RlcData, fit_model: Mapping[str, Any], params: Mapping[str, Any],
                         fit_params: Mapping[str, Any],
                         vehicle: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The final ``road_load`` (results-contract keys only) with ``ci90``: percentile confidence
    intervals of f0, f1, f2 by a bootstrap over whole segments (``n_resamples``, ``confidence``,
    ``seed``); each replicate re-aggregates the points and refits with the fit's parameters.
    ``n_resamples: 0`` skips it (``ci90`` stays empty)."""
    from onroad.fitting.bootstrap import BootstrapError, bootstrap_segments

    model = contract_model(fit_model)
    if data.notes:
        model["notes"] = list(dict.fromkeys((*model.get("notes", ()), *data.notes)))
    n = int(params.get("n_resamples", 0) or 0)
    if n == 0:
        return model
    segs = np.unique(data.contributions["segment"].to_numpy())

    def estimate(w: np.ndarray) -> np.ndarray:
        pts = aggregate_points(data.contributions, dict(zip(segs.tolist(), w.tolist())))
        return fit_points(pts, fit_params, "bootstrap", vehicle).coefficients

    try:
        res = bootstrap_segments(segs.size, estimate, n, float(params.get("confidence", 0.9)),
                                 int(params.get("seed", 0)))
    except BootstrapError as exc:
        log.warning("%s %s: no confidence interval: %s", data.method, data.case, exc)
        return model
    names = ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2")
    model["ci90"] = {k: [float(lo), float(hi)] for k, lo, hi in zip(names, res.low, res.high)}
    return model


def points_table(data: RlcData, fit_model: Mapping[str, Any]) -> pd.DataFrame:
    """The velocity-domain points with the fitted force: ``speed_kmh, force_n, force_std_n,
    n_segments, fitted_force_n`` (per bin for coastdowns, per segment for constant speed)."""
    pts = aggregate_points(data.contributions)
    if "force_std_within_n" in data.contributions:
        within = data.contributions.groupby("group")["force_std_within_n"].mean()
        pts["force_std_n"] = pts["group"].map(within).to_numpy()
    rl = RoadLoad.from_mapping(dict(fit_model))
    pts["fitted_force_n"] = rl.force_n(pts["speed_kmh"].to_numpy(float))
    pts.insert(0, "method", data.method)
    pts.insert(0, "case", data.case)
    return pts


__all__ = [
    "aggregate_points",
    "fit_points",
    "model_dict",
    "contract_model",
    "road_load_status",
    "rmse_against",
    "sweep_loss_common",
    "compare_with_references",
    "combine_comparisons",
    "funnel_table",
    "estimate_uncertainty",
    "points_table",
]
