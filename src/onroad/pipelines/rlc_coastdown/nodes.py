"""Road-load coefficients from coastdowns in neutral (seed study sections 3.3.1, 4.1.1, 5.1.1).

In neutral the traction force is zero, so (eq. 3.1/3.6) ``(m + m_rot) * a = -(F_road + F_climb)``.
The chain, one stage per KDD step (Figure 3.3, Table 3.4):

1. ``select_coast_segments`` (selection): neutral, no gap, speed above a threshold, steering
   within a limit, no brake, the case's suspension level / drive mode, warm-up
   (:mod:`onroad.rlc.warm_up`), minimum length;
2. ``smooth`` (preprocessing): time-domain smoothing of the speeds (and, with the same filter,
   pitch, altitude and acceleration, so a causal filter's delay is the same for all);
3. ``choose_speed_signal`` (preprocessing): CAN or GNSS speed, raw or pitch-corrected
   (eq. 3.2-3.5, :mod:`onroad.physics.pitch`), with the fallbacks for drives without an IMU;
4. ``trim_segments`` (preprocessing): cut a time from both ends of each segment;
5. ``filter_by_derivative`` (preprocessing): reject segments whose speed derivative leaves the
   plausible coasting range (limits in km/h per second, rate independent);
6. ``bin_by_speed`` (transformation): ``transform: speed_bins`` (the seed): per segment and
   speed bin the mean deceleration (slope of a straight line through v(t) in the bin), bins
   fully covered only; ``transform: coastdown_time`` (GTR 15): per run and reference speed the
   deceleration over the coastdown time from v_j + 5 to v_j − 5 km/h (:mod:`.transform`);
7. ``compute_force`` (transformation): ``F = (m + m_rot) * deceleration`` per contribution (m:
   the mean of the weighings before/after the test when vehicle.yml has them, else the test
   mass);
8. ``normalise_conditions`` and ``remove_along_road_wind`` (transformation): each segment's
   force to the case's mean ambient conditions, each run's along-road wind drag removed
   (:mod:`.balance`, :mod:`.wind`);
9. ``screen_ungraded_drives`` (transformation): drives without any grade source are checked
   against the graded drives of the case and left out when their force departs by more than a
   grade's climbing force (:mod:`.screen`);
10. ``balance_directions`` (transformation): remove each drive's direction-antisymmetric force
    (grade the correction missed, along-road wind) estimated jointly with the road load, so a
    bin that lost one direction's runs is not biased by the other's (:mod:`.balance`);
11. ``fit_road_load`` (mining): per bin the mean force over segments, quadratic fit.

Every stage is ``func(data, params, *extras) -> data`` and pure (see :mod:`onroad.stages`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.campaign_facts import flat_drives
from onroad.physics.pitch import correct_speed_kmh, drive_grades
from onroad.physics.road_load import wltp_rotating_mass_kg
from onroad.physics.units import KMH_PER_MPS
from onroad.rlc import (
    CaseNotFoundError,
    NoSegmentsError,
    RlcData,
    RoadLoadParameterError,
    SignalUnavailableError,
    OPTIONAL_COLUMNS,
    aggregate_points,
    base_masks,
    check_levels,
    check_survivors,
    estimate_sample_rate_hz,
    fit_points,
    funnel_row,
    mass_during_test_kg,
    model_dict,
    require,
    run_masks,
    smooth_stage,
    sweep_loss_common,
    take_segments,
    trim_stage,
)
from onroad.pipelines.rlc_coastdown.balance import balance_directions, leg_ids, normalise_conditions
from onroad.pipelines.rlc_coastdown.screen import screen_ungraded_drives
from onroad.pipelines.rlc_coastdown.wind import remove_along_road_wind
from onroad.pipelines.rlc_coastdown.compound import merge_level_cases  # noqa: F401 (API)
from onroad.pipelines.rlc_coastdown.transform import TRANSFORMS, coastdown_time_contributions
from onroad.stages import Chain, Stage

METHOD = "coastdown"
SPEED_SIGNALS = ("can_raw", "can_pitch_corrected", "gnss_raw", "gnss_pitch_corrected")
SAMPLE_COLUMNS = {
    "drive": "drive", "time_s": "time_s", "vehicle_speed_kmh": "speed_can_kmh",
    "speed_gnss_kmh": "speed_gnss_kmh", "pitch_deg": "pitch_deg", "altitude_m": "altitude_m",
    "acceleration_mps2": "acceleration_mps2", "suspension_level": "suspension_level",
    "drive_mode": "drive_mode",
}


def select_coast_segments(primary: pd.DataFrame, params: dict) -> RlcData:
    """Coasting segments: neutral gear, speed above ``min_speed_kmh``, |steering| within
    ``max_steering_angle_deg``, no brake, the case's ``suspension_level`` / ``drive_mode`` (null =
    any), at least ``min_time_since_drive_start_s`` after the drive's start, at least
    ``min_segment_s`` long; ``leg`` numbers the coasting between standstills
    (CAN speed <= ``leg_standstill_kmh``) within a drive (:func:`.balance.leg_ids`). Raises a specific error when there is no neutral
    sample at all, when the case's level exists on no drive, or when a step removes the last
    segment."""
    case = str(params.get("case", "unnamed"))
    missing = [c for c in SAMPLE_COLUMNS if c not in primary.columns]
    if missing or "neutral" not in primary.columns:
        raise SignalUnavailableError(f"drives_primary lacks columns {missing + ['neutral']} needed "
                                     "for coastdowns; was it written by the ingestion pipeline?")
    rate = estimate_sample_rate_hz(primary)
    neutral = primary["neutral"].fillna(False).to_numpy(bool)
    if "gap" in primary.columns:
        neutral = neutral & ~primary["gap"].fillna(False).to_numpy(bool)
    if not neutral.any():
        logged = primary["neutral"].notna().any()
        raise NoSegmentsError(
            f"coastdown case {case!r}: no sample of the campaign is in neutral gear"
            + ("" if logged else " (gear_selected_neutral is not logged)")
            + ": the campaign has no coastdowns, so road load comes from constant-speed driving",
            advice="Record coastdowns in neutral with gear_selected_neutral logged and mapped "
                   "(can/signal_map.yml or decoded/columns.yml).")
    check_levels(primary, params, case, METHOD)
    vmin = float(require(params, "min_speed_kmh", "select_coast_segments"))
    masks = [("neutral", neutral, "neutral gear engaged, no signal gap"),
             ("speed_above_threshold",
              (primary["vehicle_speed_kmh"] > vmin).fillna(False).to_numpy(bool),
              f"CAN speed > {vmin:g} km/h"),
             *base_masks(primary, params, "select_coast_segments", rate)]
    cum, rows = run_masks(primary, masks, rate, case, METHOD)
    min_len = int(np.ceil(float(params.get("min_segment_s", 0.0)) * rate))
    standstill = float(params.get("leg_standstill_kmh", 2.0))
    samples = take_segments(primary.assign(leg=leg_ids(primary, standstill)), cum, min_len,
                            {**SAMPLE_COLUMNS, "leg": "leg"}, OPTIONAL_COLUMNS)
    rows.append(funnel_row(samples, "min_segment_length", "selection", rate,
                           f">= {params.get('min_segment_s', 0)} s"))
    check_survivors(case, METHOD, rows)
    return RlcData(case=case, method=METHOD, samples=samples, raw=samples, sample_rate_hz=rate,
                   funnel=tuple(rows))


SMOOTHED_COLUMNS = ("speed_can_kmh", "speed_gnss_kmh", "pitch_deg", "altitude_m", "acceleration_mps2",
                    "relative_air_speed_kmh")


def smooth(data: RlcData, params: dict) -> RlcData:
    """Smooth the speeds within each segment (``params["spec"]``, samples at 10 Hz), and the
    pitch, altitude, acceleration and an on-board anemometer's air speed with the same filter: a causal filter (EMA) delays the
    speed by ~(1 - alpha)/alpha samples, and the pitch correction must see the slope at the same
    (delayed) instant, or on a hilly road the correction is applied ~2 s off."""
    return smooth_stage(data, params, SMOOTHED_COLUMNS)


def choose_speed_signal(data: RlcData, params: dict, vehicle: dict,
                        drives_meta: dict | None = None) -> RlcData:
    """The working speed ``speed_kmh``: CAN or GNSS, raw or pitch-corrected (eq. 3.2-3.5 with the
    test mass and the effective rotating mass; the integration constant is zero at each segment
    start).

    ``fallback: true``: a drive without GNSS speed uses CAN speed, a drive without pitch uses
    the GNSS-altitude grade, else grade zero if drives.yml declares it ``road_grade: flat`` (a
    test track), else runs uncorrected (``screen_ungraded_drives`` then checks it against the
    graded drives), each with a note in the results.
    ``fallback: false``: drives without the asked signal are dropped (a funnel step), and
    :class:`SignalUnavailableError` when no drive has it.
    """
    signal = str(require(params, "speed_signal", "choose_speed_signal"))
    if signal not in SPEED_SIGNALS:
        raise RoadLoadParameterError(
            f"choose_speed_signal.speed_signal {signal!r} is unknown; use one of {SPEED_SIGNALS}")
    strict = not bool(params.get("fallback", True))
    want_gnss = signal.startswith("gnss")
    want_pitch = signal.endswith("pitch_corrected")
    s = data.samples
    notes = list(data.notes)
    gnss = s["speed_gnss_kmh"].to_numpy(float)
    share = s.assign(_ok=np.isfinite(gnss)).groupby("drive", sort=False)["_ok"].mean()
    no_gnss = sorted(str(d) for d, v in share.items() if v < 0.9)
    grade = np.zeros(len(s))
    sources: dict[str, str] = {}
    if want_pitch:
        grade, sources, gnotes = drive_grades(s, params, "choose_speed_signal",
                                              flat=flat_drives(drives_meta))
        notes += gnotes
    drop: set[str] = set()
    if strict:
        if want_gnss:
            drop |= set(no_gnss)
        if want_pitch:
            drop |= {d for d, src in sources.items() if src != "imu_pitch"}
        if drop and len(drop) == s["drive"].nunique():
            raise SignalUnavailableError(
                f"coastdown case {data.case!r} asks for speed_signal {signal!r} with "
                f"fallback: false, but none of its drives {sorted(drop)} has "
                f"{'GNSS speed' if want_gnss else ''}{' and ' if want_gnss and want_pitch else ''}"
                f"{'an IMU pitch' if want_pitch else ''}. Set fallback: true or choose can_raw.")
    elif want_gnss and no_gnss:
        notes.append(f"drives {no_gnss} have no GNSS speed: CAN speed used for them")
    drive = s["drive"].astype(str).to_numpy()
    use_gnss = want_gnss & ~np.isin(drive, no_gnss) & np.isfinite(gnss)
    speed = np.where(use_gnss, gnss, s["speed_can_kmh"].to_numpy(float))
    measured = speed
    if want_pitch:
        speed = correct_speed_kmh(s["time_s"].to_numpy(float), speed, grade,
                                  s["segment"].to_numpy(), mass_during_test_kg(vehicle),
                                  float(vehicle["rotating_mass_effective_kg"]))
    out = s.assign(speed_kmh=speed, speed_measured_kmh=measured, grade_rad=grade)
    keep = np.isfinite(speed) & ~np.isin(drive, sorted(drop))
    out = out.loc[keep].reset_index(drop=True)
    row = funnel_row(out, "choose_speed_signal", "preprocessing", data.sample_rate_hz,
                     f"{signal}" + (f", dropped drives without it: {sorted(drop)}" if drop else ""))
    funnel = (*data.funnel, row)
    check_survivors(data.case, METHOD, funnel)
    extra = {**data.extra, "speed_signal": signal, "grade_sources": sources}
    return replace(data, samples=out, funnel=funnel, notes=tuple(dict.fromkeys(notes)), extra=extra)


def trim_segments(data: RlcData, params: dict) -> RlcData:
    """Cut ``trim_s`` seconds from both ends of every segment (seed: 5 s)."""
    return trim_stage(data, params)


def speed_derivative_kmh_per_s(samples: pd.DataFrame) -> np.ndarray:
    """Backward difference of ``speed_kmh`` over ``time_s`` in km/h per second within segments
    (NaN at each segment's first sample)."""
    v = samples["speed_kmh"].to_numpy(float)
    t = samples["time_s"].to_numpy(float)
    seg = samples["segment"].to_numpy()
    d = np.full(v.size, np.nan)
    if v.size > 1:
        dt = np.diff(t)
        with np.errstate(divide="ignore", invalid="ignore"):
            d[1:] = np.where((seg[1:] == seg[:-1]) & (dt > 0), np.diff(v) / dt, np.nan)
    return d


def filter_by_derivative(data: RlcData, params: dict) -> RlcData:
    """Reject whole segments whose speed derivative leaves
    ``[derivative_min_kmh_per_s, derivative_max_kmh_per_s]`` anywhere (jumps, faulty
    measurements, non-coasting). Limits are per second, so the sample rate cannot change their
    meaning (the seed's -0.3 / 0 km/h per sample at 10 Hz are -3 / 0 km/h/s)."""
    lo = float(require(params, "derivative_min_kmh_per_s", "filter_by_derivative"))
    hi = float(require(params, "derivative_max_kmh_per_s", "filter_by_derivative"))
    if lo >= hi:
        raise RoadLoadParameterError(f"derivative_min_kmh_per_s ({lo}) must be < max ({hi})")
    s = data.samples
    d = speed_derivative_kmh_per_s(s)
    bad = pd.Series((d < lo) | (d > hi), index=s.index).groupby(s["segment"]).transform("any")
    out = s.loc[~bad.to_numpy(bool)]
    row = funnel_row(out, "filter_by_derivative", "preprocessing", data.sample_rate_hz,
                     f"dv/dt within [{lo:g}, {hi:g}] km/h/s")
    funnel = (*data.funnel, row)
    check_survivors(data.case, METHOD, funnel)
    return replace(data, samples=out, funnel=funnel)


def bin_by_speed(data: RlcData, params: dict) -> RlcData:
    """Time to velocity domain (seed section 3.3.1): split each segment into sub-segments, one
    per speed bin of ``bin_width_kmh`` (bins ``[k*w, (k+1)*w)``); a sub-segment counts only if it
    covers at least ``min_bin_coverage`` of the bin's width. Its mean deceleration is the slope of
    a least-squares line through the working (possibly pitch-corrected) v(t), in m/s^2, positive
    when slowing down.

    Bins are assigned by the *measured* speed (``speed_measured_kmh``), not by the corrected one:
    ``v_corr = v + dv`` of eq. 3.5 drifts from the true speed by the integrated slope effect (tens
    of km/h over a long low-speed coastdown on a hilly road), so binning by it would evaluate the
    road load at the wrong speed. The slope of ``v_corr`` is the slope-free deceleration.

    ``transform: coastdown_time`` replaces the bins by the regulation's coastdown times at
    ``reference_speeds_kmh`` ± ``delta_v_kmh`` (:mod:`onroad.pipelines.rlc_coastdown.transform`);
    ``bin_width_kmh`` is then not used."""
    transform = str(params.get("transform", "speed_bins"))
    if transform not in TRANSFORMS:
        raise RoadLoadParameterError(
            f"bin_by_speed.transform must be one of {TRANSFORMS}, got {transform!r}")
    if transform == "coastdown_time":
        contrib, row = coastdown_time_contributions(data, params)
        funnel = (*data.funnel, row)
        check_survivors(data.case, METHOD, funnel)
        return replace(data, contributions=contrib, funnel=funnel,
                       bin_width_kmh=2.0 * float(params.get("delta_v_kmh", 5.0)))
    width = float(require(params, "bin_width_kmh", "bin_by_speed"))
    cover = float(params.get("min_bin_coverage", 0.9))
    if width <= 0 or not 0 < cover <= 1:
        raise RoadLoadParameterError(f"bin_width_kmh ({width}) must be > 0, min_bin_coverage "
                                     f"({cover}) in (0, 1]")
    s = data.samples
    v = s["speed_kmh"].to_numpy(float)
    vm = s["speed_measured_kmh"].to_numpy(float) if "speed_measured_kmh" in s else v
    t = s["time_s"].to_numpy(float)
    seg = s["segment"].to_numpy()
    if v.size == 0:
        raise NoSegmentsError(f"coastdown case {data.case!r}: no samples left to bin")
    # numpy group sums over (segment, bin): this stage runs ~1e5 times in a full sweep
    starts = np.concatenate(([True], seg[1:] != seg[:-1]))
    t_rel = t - t[np.maximum.accumulate(np.where(starts, np.arange(t.size), 0))]
    vs, vms = v / KMH_PER_MPS, vm / KMH_PER_MPS
    bins = np.floor(vm / width).astype(np.int64)
    b0 = int(bins.min())
    span = int(bins.max()) - b0 + 1
    flat, inv = np.unique(seg.astype(np.int64) * span + (bins - b0), return_inverse=True)
    keys = np.stack((flat // span, flat % span + b0))
    n = np.bincount(inv).astype(float)
    st, sv = np.bincount(inv, t_rel), np.bincount(inv, vs)
    stv, stt = np.bincount(inv, t_rel * vs), np.bincount(inv, t_rel * t_rel)
    vmin = np.full(n.size, np.inf)
    vmax = np.full(n.size, -np.inf)
    np.minimum.at(vmin, inv, vms)
    np.maximum.at(vmax, inv, vms)
    den = stt - st * st / n
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(den > 0, (stv - st * sv / n) / den, np.nan)
    # the samples of a fully crossed bin span its width less one sample step: add that step so
    # the coverage test means the same at 1 Hz and at 10 Hz
    span_kmh = (vmax - vmin) * KMH_PER_MPS + np.abs(np.nan_to_num(slope)) * KMH_PER_MPS / data.sample_rate_hz
    ok = (span_kmh >= cover * width) & (n >= 3) & np.isfinite(slope)
    contrib = pd.DataFrame({
        "segment": keys[0, ok], "group": keys[1, ok], "speed_kmh": (keys[1, ok] + 0.5) * width,
        "deceleration_mps2": -slope[ok], "n_samples": n[ok].astype(np.int64)})
    used = contrib.groupby("segment")["n_samples"].sum()
    row = {"step": "bin_by_speed", "kdd_step": "transformation", "n_segments": int(used.size),
           "n_samples": int(used.sum()), "duration_s": float(used.sum() / data.sample_rate_hz),
           "note": f"{width:g} km/h bins, coverage >= {cover:.0%}; "
                   f"{contrib['group'].nunique()} bins filled"}
    funnel = (*data.funnel, row)
    check_survivors(data.case, METHOD, funnel)
    return replace(data, contributions=contrib, funnel=funnel, bin_width_kmh=width)


def rotating_mass_kg(vehicle: dict, params: dict) -> float:
    """``rotating_mass: vehicle`` (vehicle.yml's value, else the WLTP allowance) or ``wltp``."""
    source = str(params.get("rotating_mass", "vehicle"))
    if source == "vehicle":
        return float(vehicle["rotating_mass_effective_kg"])
    if source == "wltp":
        return float(wltp_rotating_mass_kg(float(vehicle["mass_kg"])))
    raise RoadLoadParameterError(f"compute_force.rotating_mass must be vehicle or wltp, got {source!r}")


def compute_force(data: RlcData, params: dict, vehicle: dict) -> RlcData:
    """Resistive force per contribution, eq. 2.11/3.6: ``F = (m + m_rot) * deceleration``, m the
    mass while driven (:func:`~onroad.rlc.mass_during_test_kg`: m_av of the
    weighings, else the test mass; GTR 15 §4.3.1.4.4)."""
    mass = mass_during_test_kg(vehicle) + rotating_mass_kg(vehicle, params)
    contrib = data.contributions.assign(force_n=mass * data.contributions["deceleration_mps2"])
    return replace(data, contributions=contrib, extra={**data.extra, "inertial_mass_kg": mass})


def fit_road_load(data: RlcData, params: dict, vehicle: dict | None = None) -> dict[str, Any]:
    """Quadratic fit of the per-bin mean force over ``speed_range_kmh``: outlier rejection
    (``outlier_threshold_std``, null = none) and the physical anchors ``prior``
    (:func:`onroad.rlc.coefficient_prior`: f2 about c_w A, f1 about 0), which decide only where
    the bins do not span the speeds. Returns the model dict (results-contract keys plus
    ``n_points``, ``n_outliers``, ``residual_std_n``, ``mean_bin_spread_n``)."""
    points = aggregate_points(data.contributions)
    fit = fit_points(points, params, f"coastdown case {data.case!r}", vehicle, data.funnel)
    used = points.loc[fit.inliers]
    return model_dict(
        data.case, METHOD, fit, n_segments=data.contributions["segment"].nunique(),
        half_width_kmh=0.5 * float(data.bin_width_kmh), speed_range_kmh=params["speed_range_kmh"],
        n_points=fit.n_points, n_outliers=fit.n_outliers, residual_std_n=fit.residual_std_n,
        mean_bin_spread_n=float(used["force_std_n"].mean()),
    )


CHAIN = Chain(
    name="rlc_coastdown",
    description="Road-load coefficients from neutral coastdowns (seed 3.3.1, Figure 3.3)",
    stages=(
        Stage("select_coast_segments", select_coast_segments, "coast_segments", "selection"),
        Stage("smooth", smooth, "coast_smoothed", "preprocessing"),
        Stage("choose_speed_signal", choose_speed_signal, "coast_speed", "preprocessing",
              extras=("vehicle", "drives_meta")),
        Stage("trim_segments", trim_segments, "coast_trimmed", "preprocessing"),
        Stage("filter_by_derivative", filter_by_derivative, "coast_filtered", "preprocessing"),
        Stage("bin_by_speed", bin_by_speed, "coast_bins", "transformation"),
        Stage("compute_force", compute_force, "coast_forces", "transformation",
              extras=("vehicle",)),
        Stage("normalise_conditions", normalise_conditions, "coast_normalised", "transformation"),
        Stage("remove_along_road_wind", remove_along_road_wind, "coast_dewinded",
              "transformation", extras=("drives_meta",)),
        Stage("screen_ungraded_drives", screen_ungraded_drives, "coast_screened",
              "transformation", extras=("vehicle",)),
        Stage("balance_directions", balance_directions, "velocity_bins", "transformation"),
        Stage("fit_road_load", fit_road_load, "road_load_fit", "mining", extras=("vehicle",)),
    ),
)


def sweep_loss(model: dict, campaign_reference: dict, loss_params: dict) -> float:
    """RMSE in N of ``model`` against the reference named ``loss_params["reference"]``, over the
    overlap of their speed ranges (:func:`onroad.physics.road_load.rmse_between_n`)."""
    return sweep_loss_common(model, campaign_reference, loss_params)
