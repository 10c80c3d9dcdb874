"""Shared parts of the two road-load pipelines (``rlc_coastdown``, ``rlc_constant_speed``).

The data that flows through both chains is :class:`RlcData`: the selected samples (one row per
primary-table sample inside a segment, ordered by segment and time), the filter funnel so far,
notes/warnings for the results, and after the transformation step the per-segment
*contributions* ``(segment, group, speed_kmh, force_n)`` from which the velocity-domain points
are aggregated. Keeping contributions per segment lets the bootstrap resample whole segments
without rerunning the chain. Every stage returns a new object; none mutates its input (the
sweep engine reuses a stage's output for many branches).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.fitting.quadratic import QuadraticFitError, fit_quadratic
from onroad.physics.road_load import RoadLoad
from onroad.schema import SAMPLE_RATE_HZ
from onroad.signals.filters import normalise_spec, smooth_by_segment

log = logging.getLogger(__name__)

FUNNEL_COLUMNS = ("step", "kdd_step", "n_segments", "n_samples", "duration_s", "note")
COMPARISON_COLUMNS = ("case", "method", "reference", "rmse_n")
MODEL_KEYS = (
    "case", "method", "f0_n", "f1_n_per_kmh", "f2_n_per_kmh2", "v_min_kmh", "v_max_kmh",
    "n_segments", "ci90",
)


class RoadLoadError(ValueError):
    """Base class of the road-load pipelines' input and data errors."""


class NoSegmentsError(RoadLoadError):
    """A selection or filter step removed every remaining segment."""


class CaseNotFoundError(RoadLoadError):
    """The case asks for a suspension level / drive mode that no drive has."""


class SignalUnavailableError(RoadLoadError):
    """A required signal is missing (or NaN) on every selected drive."""


class InsufficientPointsError(RoadLoadError):
    """Too few velocity-domain points for the quadratic fit."""


class RoadLoadParameterError(RoadLoadError):
    """A stage parameter is missing or out of range."""


@dataclass(frozen=True)
class RlcData:
    """What flows between the stages of a road-load chain.

    Attributes:
        case, method: the namespace's case name and ``"coastdown"`` / ``"constant_speed"``.
        samples: selected samples ordered by ``segment`` then ``time_s``; units in column names.
        raw: the segments as first selected (before smoothing and filters), for Figure 5.1.
        sample_rate_hz: sample rate of ``samples`` estimated from ``time_s``.
        funnel: one record per selection/filter step (see :data:`FUNNEL_COLUMNS`).
        notes: warnings that belong in the results (fallbacks, skipped corrections).
        contributions: after the transformation step, ``segment, group, speed_kmh, force_n``.
        bin_width_kmh: speed-bin width of the coastdown transformation (None for constant speed).
    """

    case: str
    method: str
    samples: pd.DataFrame
    raw: pd.DataFrame
    sample_rate_hz: float
    funnel: tuple[dict[str, Any], ...] = ()
    notes: tuple[str, ...] = ()
    contributions: pd.DataFrame | None = None
    bin_width_kmh: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def n_segments(self) -> int:
        return int(self.samples["segment"].nunique()) if len(self.samples) else 0


def declared_cases(parameters: Mapping[str, Any], section: str) -> list[str]:
    """The cases of ``section`` in already-loaded ``parameters``, by the rule of
    :func:`onroad.project_config.cases` (mappings whose key does not start with ``_``); lets a
    ``create_pipeline`` load the configuration once instead of once per section."""
    block = parameters.get(section) or {}
    return [k for k, v in block.items() if isinstance(v, Mapping) and not str(k).startswith("_")]


def require(params: Mapping[str, Any], key: str, stage: str) -> Any:
    """``params[key]`` or a :class:`RoadLoadParameterError` naming the stage's conf block."""
    if key not in params:
        raise RoadLoadParameterError(
            f"parameter {key!r} is missing from the {stage!r} block (conf/base/parameters_rlc_*.yml)"
        )
    return params[key]


def estimate_sample_rate_hz(frame: pd.DataFrame) -> float:
    """Sample rate from the median time step within drives (the primary table is 10 Hz; a
    1 Hz table must not be mistaken for 10 Hz)."""
    if len(frame) < 2:
        return SAMPLE_RATE_HZ
    t = frame["time_s"].to_numpy(dtype=float)
    d = frame["drive"].to_numpy()
    dt = np.diff(t)[(d[1:] == d[:-1])]
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(1.0 / np.median(dt)) if dt.size else SAMPLE_RATE_HZ


def funnel_row(data_or_frame: RlcData | pd.DataFrame, step: str, kdd_step: str, rate_hz: float,
               note: str = "") -> dict[str, Any]:
    frame = data_or_frame.samples if isinstance(data_or_frame, RlcData) else data_or_frame
    n_seg = int(frame["segment"].nunique()) if len(frame) else 0
    return {"step": step, "kdd_step": kdd_step, "n_segments": n_seg, "n_samples": int(len(frame)),
            "duration_s": float(len(frame) / rate_hz), "note": note}


def check_survivors(case: str, method: str, funnel: list[dict[str, Any]] | tuple) -> None:
    """Raise :class:`NoSegmentsError` naming the step that removed the last segment."""
    last = funnel[-1]
    if last["n_segments"] > 0:
        return
    before = funnel[-2]["n_segments"] if len(funnel) > 1 else 0
    trail = ", ".join(f"{r['step']}: {r['n_segments']}" for r in funnel)
    raise NoSegmentsError(
        f"{method} case {case!r}: step {last['step']!r} removed the last "
        f"{before} segment(s); nothing is left to estimate a road load from "
        f"(segments after each step: {trail}). Relax that step's parameters in "
        f"conf/base/parameters_rlc_{method}.yml or check the drives."
    )


def rate_scaled_spec(spec: Mapping[str, Any] | None, rate_hz: float) -> dict[str, Any]:
    """A smoothing spec written for the 10 Hz primary table, converted to ``rate_hz``.

    Windows (samples at 10 Hz) keep their length in seconds; an EMA keeps its time constant
    (``alpha' = 1 - (1 - alpha) ** (10 Hz / rate)``). So MA80 means 8 s at any rate.
    """
    spec = normalise_spec(spec)
    factor = rate_hz / SAMPLE_RATE_HZ
    if abs(factor - 1.0) < 1e-6 or spec["method"] == "none":
        return spec
    out = dict(spec)
    if spec["method"] == "moving_average":
        out["window"] = max(1, int(round(spec["window"] * factor)))
    elif spec["method"] == "ema":
        out["alpha"] = float(min(1.0, 1.0 - (1.0 - float(spec["alpha"])) ** (1.0 / factor)))
    elif spec["method"] == "savgol":
        w = max(int(round(spec["window"] * factor)), int(spec["polyorder"]) + 1)
        out["window"] = w
    return out


def odd_extension_smooth(x: np.ndarray, spec: Mapping[str, Any], pad: int) -> np.ndarray:
    """Smooth one segment after extending it by ``pad`` samples at both ends with its point
    reflection (``2 x0 - x[k]``): a ramp continues as a ramp, so a causal EMA enters the segment
    already in its steady state and a centred window does not shrink at the ends. Without it the
    EMA's start-up bends the first seconds of every coastdown (slope error ~exp(-t/tau))."""
    from onroad.signals.filters import smooth

    n = x.size
    pad = int(min(pad, n - 1))
    if pad <= 0:
        return smooth(x, spec)
    left = 2.0 * x[0] - x[pad:0:-1]
    right = 2.0 * x[-1] - x[-2:-pad - 2:-1]
    return smooth(np.concatenate((left, x, right)), spec)[pad:pad + n]


def smooth_stage(data: RlcData, params: dict, columns: tuple[str, ...]) -> RlcData:
    """Time-domain smoothing of ``columns`` within each segment (seed section 2.6.1).

    ``params["spec"]`` is a smoothing spec of :mod:`onroad.signals.filters` in samples of the
    10 Hz primary table, rescaled to the data's actual rate (:func:`rate_scaled_spec`);
    ``params["edge_pad_s"]`` (s, default 0) pads each segment end by point reflection
    (:func:`odd_extension_smooth`) so the filter's start-up does not distort the ends.
    """
    spec = rate_scaled_spec(require(params, "spec", "smooth"), data.sample_rate_hz)
    pad = int(round(float(params.get("edge_pad_s", 0.0) or 0.0) * data.sample_rate_hz))
    cols = [c for c in columns if c in data.samples.columns]
    if spec["method"] == "none":
        return data
    if pad <= 0:
        return replace(data, samples=smooth_by_segment(data.samples, cols, spec, by="segment"))
    out = {}
    idx = data.samples.groupby("segment", sort=False).indices
    for col in cols:
        x = data.samples[col].to_numpy(dtype=float)
        y = np.empty_like(x)
        for rows in idx.values():
            seg = x[rows]
            ok = np.isfinite(seg)
            if ok.all():
                y[rows] = odd_extension_smooth(seg, spec, pad)
            elif ok.any():  # smooth the finite part, keep the NaNs
                part = seg.copy()
                part[ok] = odd_extension_smooth(seg[ok], spec, pad)
                y[rows] = part
            else:
                y[rows] = seg
        out[col] = y
    return replace(data, samples=data.samples.assign(**out))


def trim_stage(data: RlcData, params: dict, kdd_step: str = "preprocessing") -> RlcData:
    """Cut ``trim_s`` seconds from both ends of every segment (transients, filter start-up),
    then drop segments shorter than ``min_duration_s``. Lengths are times, not sample counts."""
    trim_s = float(require(params, "trim_s", "trim_segments") or 0.0)
    min_dur = float(params.get("min_duration_s", 0.0) or 0.0)
    if trim_s < 0 or min_dur < 0:
        raise RoadLoadParameterError(f"trim_s ({trim_s}) and min_duration_s ({min_dur}) must be >= 0")
    s = data.samples
    t = s["time_s"].to_numpy(dtype=float)
    g = s.groupby("segment", sort=False)["time_s"]
    t0 = g.transform("min").to_numpy(dtype=float)
    t1 = g.transform("max").to_numpy(dtype=float)
    keep = (t - t0 >= trim_s - 1e-9) & (t1 - t >= trim_s - 1e-9)
    kept = s.loc[keep]
    if min_dur > 0 and len(kept):
        gk = kept.groupby("segment", sort=False)["time_s"]
        dur = (gk.transform("max") - gk.transform("min")).to_numpy(dtype=float) + 1.0 / data.sample_rate_hz
        kept = kept.loc[dur >= min_dur - 1e-9]
    row = funnel_row(kept, "trim_segments", kdd_step, data.sample_rate_hz,
                     f"trim {trim_s:g} s per end, min duration {min_dur:g} s")
    funnel = (*data.funnel, row)
    check_survivors(data.case, data.method, funnel)
    return replace(data, samples=kept, funnel=funnel)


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


def fit_points(points: pd.DataFrame, params: Mapping[str, Any], label: str):
    """Quadratic fit of the points with the ``fit_road_load`` parameters (seed section 3.3.1):
    ``speed_range_kmh``, ``outlier_threshold_std``, ``nonnegative``, ``min_points`` and
    ``weighting`` (``none``: every point counts once, the seed; ``duration``: a point weighs its
    number of samples, so a 60 s cruise hold outweighs a 5 s stub)."""
    lo, hi = require(params, "speed_range_kmh", "fit_road_load")
    thr = params.get("outlier_threshold_std")
    weighting = str(params.get("weighting", "none"))
    if weighting not in ("none", "duration"):
        raise RoadLoadParameterError(f"fit_road_load.weighting must be none or duration, got {weighting!r}")
    weights = None
    if weighting == "duration" and "n_samples" in points.columns:
        weights = points["n_samples"].to_numpy(dtype=float)
    try:
        return fit_quadratic(
            points["speed_kmh"].to_numpy(dtype=float), points["force_n"].to_numpy(dtype=float),
            v_min_kmh=lo, v_max_kmh=hi,
            outlier_threshold_std=None if thr in (None, "none", "None") else float(thr),
            nonnegative=bool(params.get("nonnegative", False)),
            weights=weights,
            min_points=int(params.get("min_points", 3)),
        )
    except QuadraticFitError as exc:
        raise InsufficientPointsError(f"{label}: {exc}. Too few speed bins/segments survived the "
                                      "filters in that speed range.") from exc


def model_dict(case: str, method: str, fit, n_segments: int, half_width_kmh: float = 0.0,
               speed_range_kmh=(0.0, math.inf), **extra: Any) -> dict[str, Any]:
    """The results-contract model (plus ``extra`` diagnostic keys)."""
    lo, hi = float(speed_range_kmh[0]), float(speed_range_kmh[1])
    out = {
        "case": case, "method": method,
        "f0_n": fit.f0_n, "f1_n_per_kmh": fit.f1_n_per_kmh, "f2_n_per_kmh2": fit.f2_n_per_kmh2,
        "v_min_kmh": float(max(lo, fit.v_min_kmh - half_width_kmh)),
        "v_max_kmh": float(min(hi, fit.v_max_kmh + half_width_kmh)),
        "n_segments": int(n_segments), "ci90": {},
    }
    out.update(extra)
    return out


def contract_model(model: Mapping[str, Any]) -> dict[str, Any]:
    """Only the results-contract keys of ``model``."""
    return {k: model[k] for k in MODEL_KEYS}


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


def check_levels(primary: pd.DataFrame, params: Mapping[str, Any], case: str, method: str) -> None:
    """A case asking for a suspension level / drive mode that no drive has is an error
    (:class:`CaseNotFoundError`) that lists the values the drives do have."""
    for col in ("suspension_level", "drive_mode"):
        wanted = params.get(col)
        if wanted in (None, "any"):
            continue
        present = sorted({str(x) for x in primary[col].dropna().unique()})
        if str(wanted) not in present:
            raise CaseNotFoundError(
                f"{method} case {case!r} asks for {col} = {wanted!r}, but no drive has it "
                f"(values present in drives_primary: {present or 'none'}). Remove the case from "
                f"conf/base/parameters_rlc_{method}.yml or record drives at that setting."
            )


def base_masks(primary: pd.DataFrame, params: Mapping[str, Any], stage: str) -> list[tuple[str, np.ndarray, str]]:
    """The selection steps both methods share, in order: steering limit, no brake, suspension
    level, drive mode (each as a sample mask; the caller adds its own first steps)."""
    steer = float(require(params, "max_steering_angle_deg", stage))
    out = [("steering_within_limit",
            (primary["steering_wheel_angle_deg"].abs() <= steer).fillna(False).to_numpy(bool),
            f"|steering| <= {steer:g} deg")]
    if params.get("exclude_brake", True):
        out.append(("no_brake", ~primary["brake"].fillna(True).to_numpy(bool), "brake not pressed"))
    for col, name in (("suspension_level", "suspension_level"), ("drive_mode", "drive_mode")):
        wanted = params.get(col)
        if wanted not in (None, "any"):
            out.append((name, (primary[col] == wanted).fillna(False).to_numpy(bool), f"{col} = {wanted}"))
    return out


def run_masks(primary: pd.DataFrame, masks: list[tuple[str, np.ndarray, str]], rate_hz: float,
              case: str, method: str, kdd_step: str = "selection") -> tuple[np.ndarray, list[dict]]:
    """Apply cumulative sample masks; record segments/samples after each. Returns the final
    mask and the funnel rows; raises :class:`NoSegmentsError` at the step that empties it."""
    from onroad.signals.segments import label_segments

    cum = np.ones(len(primary), dtype=bool)
    rows: list[dict] = []
    for name, mask, note in masks:
        cum = cum & mask
        labels = label_segments(primary, cum, min_samples=1)
        n_seg = int(labels.max() + 1) if len(labels) else 0
        rows.append({"step": name, "kdd_step": kdd_step, "n_segments": n_seg,
                     "n_samples": int(cum.sum()), "duration_s": float(cum.sum() / rate_hz),
                     "note": note})
        check_survivors(case, method, rows)
    return cum, rows


def take_segments(primary: pd.DataFrame, mask: np.ndarray, min_samples: int,
                  columns: Mapping[str, str]) -> pd.DataFrame:
    """The rows of ``mask``'s runs of at least ``min_samples`` samples with a ``segment`` id,
    ``columns`` renamed (primary name -> working name), ordered by segment and time."""
    from onroad.signals.segments import label_segments

    labels = label_segments(primary, mask, min_samples=max(1, int(min_samples))).to_numpy()
    keep = labels >= 0
    out = primary.loc[keep, list(columns)].rename(columns=dict(columns)).reset_index(drop=True)
    out.insert(0, "segment", labels[keep])
    return out


def estimate_uncertainty(data: RlcData, fit_model: Mapping[str, Any], params: Mapping[str, Any],
                         fit_params: Mapping[str, Any]) -> dict[str, Any]:
    """The final ``road_load`` (results-contract keys only) with ``ci90``: percentile confidence
    intervals of f0, f1, f2 by a bootstrap over whole segments (``n_resamples``, ``confidence``,
    ``seed``); each replicate re-aggregates the points and refits with the fit's parameters.
    ``n_resamples: 0`` skips it (``ci90`` stays empty)."""
    from onroad.fitting.bootstrap import BootstrapError, bootstrap_segments

    model = contract_model(fit_model)
    n = int(params.get("n_resamples", 0) or 0)
    if n == 0:
        return model
    segs = np.unique(data.contributions["segment"].to_numpy())

    def estimate(w: np.ndarray) -> np.ndarray:
        pts = aggregate_points(data.contributions, dict(zip(segs.tolist(), w.tolist())))
        return fit_points(pts, fit_params, "bootstrap").coefficients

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
