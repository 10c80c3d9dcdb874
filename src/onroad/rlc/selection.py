"""Road-load pipelines, shared selection of the samples and segments: the sample masks both
methods share (steering angle within a limit, deg; brake not pressed; suspension level and drive
mode of the case; warmed up), the cumulative application of the masks with the filter funnel,
and the cut of the surviving runs into numbered segments.

A filter whose signal a drive does not log is skipped on that drive and its funnel note says
so; a case whose suspension level / drive mode no drive has is not estimated
(:func:`check_levels`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.rlc.data import CaseNotFoundError, RoadLoadParameterError, check_survivors, require
from onroad.rlc.path_curvature import lateral_acceleration_mps2
from onroad.rlc.warm_up import warm_up_mask
from onroad.schema import SAMPLE_RATE_HZ

MaskNote = str | Callable[[np.ndarray], str]
"""A selection step's funnel note: fixed, or computed from the samples that survive the step."""


NOT_LOGGED = "none"
"""``suspension_level`` / ``drive_mode`` selector value for the samples where it is unknown."""
STEERING_CENTRED = "steering_angle_centred_deg"
STEERING_RAW = "steering_wheel_angle_deg"


def _describe_selector(col: str, wanted: Any) -> str:
    return f"no known {col}" if wanted == NOT_LOGGED else f"{col} = {wanted}"


def selector_mask(primary: pd.DataFrame, col: str, wanted: Any) -> np.ndarray | None:
    """Samples matching a case's ``suspension_level`` / ``drive_mode``: a value, ``"none"``
    (the drives that log no value at all and have none in drives.yml) or ``None`` / ``"any"``
    (no filter: returns None)."""
    from onroad.campaign_facts import value_mask

    if wanted in (None, "any"):
        return None
    return value_mask(primary, col, None if wanted == NOT_LOGGED else str(wanted))


def check_levels(primary: pd.DataFrame, params: Mapping[str, Any], case: str, method: str) -> None:
    """A case whose suspension level / drive mode no drive has is not estimated
    (:class:`CaseNotFoundError`, naming the values the drives do have)."""
    for col in ("suspension_level", "drive_mode"):
        wanted = params.get(col)
        mask = selector_mask(primary, col, wanted)
        if mask is None or mask.any():
            continue
        present = sorted({str(x) for x in primary[col].dropna().unique()}) if col in primary else []
        if wanted == NOT_LOGGED:
            msg = (f"{method} case {case!r} covers drives without a known {col}, but every drive "
                   f"has one ({', '.join(present)})")
            advice = f"See the cases of those {col} values."
        else:
            msg = (f"{method} case {case!r}: no drive has {col} = {wanted!r} (values in this "
                   f"campaign: {', '.join(present) or 'none logged'})")
            advice = f"Record {method} runs at {col} {wanted} to estimate this case."
        raise CaseNotFoundError(msg, advice=advice)


def logged_by_drive(primary: pd.DataFrame, column: str) -> np.ndarray:
    """Per sample: True when the sample's drive has the signal at all (any finite value)."""
    if column not in primary.columns:
        return np.zeros(len(primary), dtype=bool)
    finite = primary[column].notna()
    return finite.groupby(primary["drive"]).transform("any").to_numpy(bool)


def unlogged_note(primary: pd.DataFrame, logged: np.ndarray, signal: str) -> str:
    drives = sorted({str(d) for d in primary.loc[~logged, "drive"].unique()})
    if not drives:
        return ""
    shown = ", ".join(drives[:6]) + (f" and {len(drives) - 6} more" if len(drives) > 6 else "")
    return f"; {signal} not logged on {shown}: not filtered there"


def steering_mask(primary: pd.DataFrame, params: Mapping[str, Any], stage: str,
                  rate_hz: float) -> tuple[np.ndarray, str]:
    """|steering angle| within ``max_steering_angle_deg`` (deg), on the zero-offset-corrected,
    lightly smoothed angle of the ingestion (``steering_angle_centred_deg``; the raw angle when
    that column is absent). Excursions no longer than ``max_excursion_s`` (s) between two
    in-limit stretches of a drive are bridged (a driver's correction does not split a run).
    Drives that do not log the angle are not filtered, and the note says so."""
    limit = float(require(params, "max_steering_angle_deg", stage))
    column = _steering_column(primary)
    logged = _steering_logged(primary)
    if not logged.any():
        return np.ones(len(primary), dtype=bool), "steering angle not logged: filter skipped"
    angle = primary[column].to_numpy(float)
    with np.errstate(invalid="ignore"):
        ok = (np.abs(angle) <= limit) | ~logged
    ok, bridge_s = _bridged(ok, primary, params, rate_hz)
    centred = "zero-offset corrected" if column == STEERING_CENTRED else "raw"
    note = (f"|steering| <= {limit:g} deg ({centred}), excursions <= {bridge_s:g} s bridged"
            + unlogged_note(primary, logged, "steering angle"))
    return ok, note


def _steering_column(primary: pd.DataFrame) -> str:
    return STEERING_CENTRED if STEERING_CENTRED in primary.columns else STEERING_RAW


def _steering_logged(primary: pd.DataFrame) -> np.ndarray:
    """Per sample: its drive logs the steering angle (centred, else raw)."""
    return logged_by_drive(primary, _steering_column(primary))


def _bridged(ok: np.ndarray, primary: pd.DataFrame, params: Mapping[str, Any],
             rate_hz: float) -> tuple[np.ndarray, float]:
    """``ok`` with the excursions of up to ``max_excursion_s`` (s) between two in-limit stretches
    of a drive bridged, and that duration."""
    from onroad.signals.segments import bridge_short_gaps

    bridge_s = float(params.get("max_excursion_s", 0.0) or 0.0)
    return bridge_short_gaps(ok, primary["drive"].to_numpy(), int(round(bridge_s * rate_hz))), bridge_s


LATERAL_SCOPES = ("without_steering", "all")
"""``lateral_acceleration_drives``: the drives the GNSS-track lateral-acceleration limit applies to."""


def lateral_mask(primary: pd.DataFrame, params: Mapping[str, Any],
                 rate_hz: float) -> tuple[np.ndarray, str] | None:
    """On the drives that log no steering angle (``lateral_acceleration_drives:
    without_steering``, default) or on every drive (``all``: a steering-angle limit is the same
    angle at any speed, the lateral acceleration it allows grows with v^2): |lateral
    acceleration| of the GNSS track within ``max_lateral_acceleration_mps2`` (m/s^2; the path's curvature over
    ``curvature_window_m`` of road times v^2, :mod:`onroad.rlc.path_curvature`), excursions
    of up to ``max_excursion_s`` bridged as for the steering angle. None (no step) when the
    limit is null, or with ``without_steering`` when every drive logs the angle; drives with neither an angle nor positions,
    and drives whose track is too noisy for a curvature (its median sample above half the
    limit: metre-scale GNSS scatter, not curves), are not filtered, and the note says so."""
    limit = params.get("max_lateral_acceleration_mps2")
    if limit is None:
        return None
    scope = str(params.get("lateral_acceleration_drives", "without_steering"))
    if scope not in LATERAL_SCOPES:
        raise RoadLoadParameterError(
            f"lateral_acceleration_drives must be one of {LATERAL_SCOPES}, got {scope!r} "
            "(the segment selection's block in conf/base/parameters_rlc_*.yml)")
    steered = _steering_logged(primary)
    without = ~steered if scope == "without_steering" else np.ones(len(primary), dtype=bool)
    if not without.any():
        return None
    limit, window = float(limit), float(params.get("curvature_window_m", 100.0))
    a_lat = lateral_acceleration_mps2(primary, window)
    by_drive = pd.Series(np.abs(a_lat)).groupby(primary["drive"].to_numpy())
    tracked = by_drive.transform(lambda x: x.notna().any()).to_numpy(bool)
    # a track whose median sample reads half the limit is position noise, not curves (a
    # consumer GNSS fix scatters by metres: ~0.8 m/s^2 at 100 km/h over 100 m): not used
    noisy = by_drive.transform("median").to_numpy(float) > 0.5 * limit
    applied = without & tracked & ~noisy
    with np.errstate(invalid="ignore"):
        ok = ~applied | ~np.isfinite(a_lat) | (np.abs(a_lat) <= limit)
    ok, _ = _bridged(ok, primary, params, rate_hz)
    names = sorted({str(d) for d in primary.loc[applied, "drive"].unique()})
    rough = sorted({str(d) for d in primary.loc[without & tracked & noisy, "drive"].unique()})
    note = (("no steering angle" if scope == "without_steering" else "every drive with positions")
            + f": |lateral acceleration| <= {limit:g} m/s^2 (GNSS track "
            f"curvature over {window:g} m x v^2) on {len(names)} drive(s)"
            + unlogged_note(primary, steered | tracked, "steering angle nor position")
            + (f"; track too noisy for its curvature on {', '.join(rough)} (median above "
               f"{0.5 * limit:g} m/s^2): not filtered there" if rough else ""))
    return ok, note


def brake_mask(primary: pd.DataFrame) -> tuple[np.ndarray, str]:
    """Brake not pressed; drives that do not log the brake are not filtered (noted)."""
    logged = logged_by_drive(primary, "brake")
    if not logged.any():
        return np.ones(len(primary), dtype=bool), "brake not logged: filter skipped"
    pressed = primary["brake"].astype("boolean").fillna(True).to_numpy(bool)
    return ~pressed | ~logged, "brake not pressed" + unlogged_note(primary, logged, "brake")


def base_masks(primary: pd.DataFrame, params: Mapping[str, Any], stage: str,
               rate_hz: float = SAMPLE_RATE_HZ) -> list[tuple[str, np.ndarray, MaskNote]]:
    """The selection steps both methods share, in order: steering limit (on drives without the
    angle: the GNSS track's lateral acceleration, :func:`lateral_mask`), no brake, suspension
    level, drive mode, warm-up (each as a sample mask with its funnel note; the caller adds its
    own first steps). A filter whose signal is not logged is skipped, and its note says so."""
    steer, note = steering_mask(primary, params, stage, rate_hz)
    out = [("steering_within_limit", steer, note)]
    lateral = lateral_mask(primary, params, rate_hz)
    if lateral is not None:
        out.append(("lateral_acceleration_within_limit", *lateral))
    if params.get("exclude_brake", True):
        out.append(("no_brake", *brake_mask(primary)))
    for col in ("suspension_level", "drive_mode"):
        wanted = params.get(col)
        mask = selector_mask(primary, col, wanted)
        if mask is not None:
            out.append((col, mask, _describe_selector(col, wanted)))
    out.append(("warmed_up", *warm_up_mask(primary, params)))
    return out


def run_masks(primary: pd.DataFrame, masks: list[tuple[str, np.ndarray, MaskNote]], rate_hz: float,
              case: str, method: str, kdd_step: str = "selection") -> tuple[np.ndarray, list[dict]]:
    """Apply cumulative sample masks; record segments/samples after each. A step's note is a
    string, or a function of the samples that survived the step (the funnel note of
    ``warmed_up`` reports when they were recorded). Returns the final mask and the funnel rows;
    raises :class:`NoSegmentsError` at the step that empties it."""
    from onroad.signals.segments import label_segments

    cum = np.ones(len(primary), dtype=bool)
    rows: list[dict] = []
    for name, mask, note in masks:
        cum = cum & mask
        labels = label_segments(primary, cum, min_samples=1)
        n_seg = int(labels.max() + 1) if len(labels) else 0
        if callable(note):  # a note that reports on what survived the step
            note = note(cum)
        rows.append({"step": name, "kdd_step": kdd_step, "n_segments": n_seg,
                     "n_samples": int(cum.sum()), "duration_s": float(cum.sum() / rate_hz),
                     "note": note})
        check_survivors(case, method, rows)
    return cum, rows


def take_segments(primary: pd.DataFrame, mask: np.ndarray, min_samples: int,
                  columns: Mapping[str, str],
                  optional: Mapping[str, str] | None = None) -> pd.DataFrame:
    """The rows of ``mask``'s runs of at least ``min_samples`` samples with a ``segment`` id,
    ``columns`` renamed (primary name -> working name), ordered by segment and time.
    ``optional`` columns are taken when the table has them and are NaN otherwise."""
    from onroad.signals.segments import label_segments

    labels = label_segments(primary, mask, min_samples=max(1, int(min_samples))).to_numpy()
    keep = labels >= 0
    out = select_columns(primary, keep, columns, optional)
    out.insert(0, "segment", labels[keep])
    return out


def select_columns(primary: pd.DataFrame, rows: np.ndarray, columns: Mapping[str, str],
                   optional: Mapping[str, str] | None = None) -> pd.DataFrame:
    """``primary``'s ``rows`` (boolean mask) with ``columns`` and the ``optional`` columns it
    has, renamed (primary name -> working name); absent optional columns are NaN."""
    names = {**dict(columns), **{k: v for k, v in (optional or {}).items() if k in primary.columns}}
    out = primary.loc[rows, list(names)].rename(columns=names).reset_index(drop=True)
    absent = {v: np.nan for k, v in (optional or {}).items() if k not in primary.columns}
    return out.assign(**absent) if absent else out


__all__ = [
    "check_levels",
    "selector_mask",
    "steering_mask",
    "logged_by_drive",
    "unlogged_note",
    "brake_mask",
    "base_masks",
    "NOT_LOGGED",
    "run_masks",
    "take_segments",
    "select_columns",
]
