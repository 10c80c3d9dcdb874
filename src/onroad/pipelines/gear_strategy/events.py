"""Gear-change events from the 10 Hz primary table (pure helpers of the ``gear_strategy`` nodes).

A gear change is a sample whose (valid) gear differs from the previous valid gear of the same
contiguous piece of recording. Its *state* is the operating point that made the controller
decide, not the torque interruption of the shift itself (the gear signal typically changes in
the middle of it, and logger latency and resampling move it by another sample or two). With
``state_method: interruption`` the interruption is found in the torque signal
(:func:`interruption_start`): torque, power and pedal are read at the last undisturbed sample
before the ramp-down, the vehicle speed at the first sample of the ramp (the decision moment).
Where no interruption is visible (a shift at ~0 N m) — and always with
``state_method: fixed_offset`` — torque, power and pedal are read ``pre_shift_s`` and the speed
``speed_pre_shift_s`` before the first sample in the new gear. Events are kept with an ``excluded_reason`` instead of being dropped, so a report can
say how many were found and why some were not used:

* ``dropout`` — the gear changed inside a dropout (``gap`` rows or a NaN gear) or a value of the
  state window is missing;
* ``neutral`` — neutral was engaged in the window;
* ``standstill`` — the vehicle stood (speed below ``min_speed_kmh``), e.g. a gear pre-selected
  when stopping;
* ``start_of_record`` — the recording starts less than ``pre_shift_s`` before the change;
* ``gear_pair`` — an upshift between other gears than the pair being fitted.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

STATE_COLUMNS = (
    "vehicle_speed_kmh",
    "motor_torque_nm",
    "mechanical_power_w",
    "accelerator_pedal_pct",
)
"""The continuous signals recorded as each event's state (units in the names)."""

REQUIRED_COLUMNS = ("drive", "time_s", "gear", "neutral", "brake", "gap", "drive_mode", *STATE_COLUMNS)

EVENT_COLUMNS = (
    "event", "drive", "time_s", "direction", "from_gear", "to_gear", "kind", *STATE_COLUMNS,
    "brake", "state_sample", "speed_sample", "change_sample", "state_from", "excluded_reason",
)


class GearStrategyInputError(ValueError):
    """The primary table or a parameter of the gear-strategy pipeline is unusable."""


def check_columns(frame: pd.DataFrame, where: str = "drives_primary") -> None:
    """Raise :class:`GearStrategyInputError` naming every required column that is missing."""
    missing = [c for c in REQUIRED_COLUMNS if c not in frame.columns]
    if missing:
        raise GearStrategyInputError(
            f"{where} lacks the column(s) {missing} that the gear-strategy pipeline needs "
            "(see onroad.schema.PRIMARY_COLUMNS; re-run the ingestion pipeline)"
        )


def piece_ids(frame: pd.DataFrame) -> np.ndarray:
    """Id of each contiguous piece: a new piece starts with a new drive or where rows of the
    original table are missing (the selection cut the drive, e.g. at a drive-mode switch)."""
    if frame.empty:
        return np.zeros(0, dtype=np.int64)
    drive = frame["drive"].to_numpy()
    src = frame["source_row"].to_numpy()
    new = np.ones(len(frame), dtype=bool)
    new[1:] = (drive[1:] != drive[:-1]) | (src[1:] != src[:-1] + 1)
    return np.cumsum(new) - 1


def _bool(series: pd.Series) -> np.ndarray:
    return series.astype("boolean").fillna(False).to_numpy(dtype=bool)


def sample_period_s(time_s: np.ndarray) -> float:
    """Median sample period (s) of one piece; the primary table is 10 Hz, but never assume."""
    d = np.diff(np.asarray(time_s, float))
    d = d[np.isfinite(d) & (d > 0)]
    return float(np.median(d)) if d.size else float("nan")


def _n_samples(duration_s: float, dt_s: float) -> int:
    """Nearest whole number of samples of ``dt_s`` in ``duration_s`` (halves round up)."""
    return max(0, int(np.floor(duration_s / dt_s + 0.5 + 1e-6)))


def interruption_start(
    abs_torque_nm: np.ndarray, lo: int, hi: int, min_drop: float, tol_nm: float,
    ramp_rel: float = 0.05,
) -> int | None:
    """Last undisturbed sample before the torque interruption of a shift, or None.

    In ``abs_torque_nm[lo:hi]`` (|torque| around the gear change) the trough is the sample of
    smallest |torque|; walking back from it, every sample still at the bottom (within
    ``tol_nm``) and every step on which |torque| still rises by more than ``tol_nm`` and more
    than ``ramp_rel`` of its value belong to the interruption (the slow fall of a power-limited
    full-pedal torque with speed is not a ramp); the sample where it stops is the
    operating point the controller decided on. It counts as an interruption only if the trough
    is at least ``min_drop`` (0..1) of that torque below it; NaN samples give None.
    """
    seg = abs_torque_nm[lo:hi]
    if seg.size < 3 or not np.all(np.isfinite(seg)):
        return None
    k = int(np.argmin(seg))
    bottom = float(seg[k])
    # back through the flat bottom of the interruption, then up the ramp-down
    while k > 0 and (seg[k - 1] - seg[k] > max(tol_nm, ramp_rel * seg[k - 1])
                     or seg[k - 1] <= bottom + tol_nm):
        k -= 1
    if k == 0 and lo > 0:  # the ramp runs past the window: no clean pre-shift state
        return None
    if seg[k] <= 0 or (seg[k] - seg.min()) < min_drop * seg[k]:
        return None
    return lo + k


def find_events(samples: pd.DataFrame, params: dict[str, Any]) -> pd.DataFrame:
    """Every gear change of ``samples`` with its pre-shift state and exclusion reason.

    Args:
        samples: the mode's rows of the primary table plus ``piece`` and ``source_row``.
        params: ``pre_shift_s`` (s), ``speed_pre_shift_s`` (s), ``guard_s`` (s), ``min_speed_kmh`` (km/h),
            ``brake_window_s`` (s), ``coast_pedal_pct`` (%), ``kickdown_pedal_pct`` (%),
            ``upshift_from_gear`` (int).
    """
    pre_s, guard_s = float(params["pre_shift_s"]), float(params["guard_s"])
    brake_s = float(params["brake_window_s"])
    method = str(params.get("state_method", "interruption"))
    if method not in ("interruption", "fixed_offset"):
        raise GearStrategyInputError(
            f"extract_shift_events.state_method {method!r} is unknown; use 'interruption' or "
            "'fixed_offset'"
        )
    use_dip = method == "interruption"
    search_s = float(params.get("interruption_search_s", 1.0))
    min_drop = float(params.get("interruption_min_drop", 0.5))
    tol_nm = float(params.get("ramp_tolerance_nm", 2.0))
    ramp_rel = float(params.get("ramp_min_step", 0.05))
    rows: list[dict[str, Any]] = []
    gear_all = pd.to_numeric(samples["gear"], errors="coerce").to_numpy(dtype=float)
    gap_all = _bool(samples["gap"])
    neutral_all = _bool(samples["neutral"])
    brake_all = _bool(samples["brake"])
    state_all = {c: samples[c].to_numpy(dtype=float) for c in STATE_COLUMNS}
    time_all = samples["time_s"].to_numpy(dtype=float)
    torque_all = np.abs(state_all["motor_torque_nm"])
    drive_all = samples["drive"].to_numpy()
    pieces = samples["piece"].to_numpy()
    bounds = np.flatnonzero(np.concatenate(([True], pieces[1:] != pieces[:-1], [True])))
    for a, b in zip(bounds[:-1], bounds[1:]):
        dt = sample_period_s(time_all[a:b])
        if not np.isfinite(dt):
            continue
        # at least pre_shift_s before the change (ceil): never inside the torque interruption
        n_pre = max(1, int(np.ceil(pre_s / dt - 1e-6)))
        n_pre_v = _n_samples(float(params["speed_pre_shift_s"]), dt)
        n_guard = _n_samples(guard_s, dt)
        n_brake = _n_samples(brake_s, dt)
        n_search = _n_samples(search_s, dt)
        gear = gear_all[a:b].copy()
        gear[gap_all[a:b]] = np.nan
        valid = np.flatnonzero(np.isfinite(gear))
        if valid.size < 2:
            continue
        changed = np.flatnonzero(gear[valid[1:]] != gear[valid[:-1]])
        for c in changed:
            i_prev, i = valid[c], valid[c + 1]
            ia = a + i  # absolute row of the first sample in the new gear
            g0, g1 = int(gear[i_prev]), int(gear[i])
            j, jv = ia - n_pre, ia - n_pre_v
            found = use_dip and i == i_prev + 1 and (
                dip := interruption_start(torque_all, max(a, ia - n_search), min(b, ia + 2),
                                          min_drop, tol_nm, ramp_rel)) is not None
            if found:
                j, jv = dip, min(dip + 1, ia)
            lo, hi = max(a, j - n_guard), min(b, ia + n_guard + 1)
            reason = ""
            if i != i_prev + 1:
                reason = "dropout"
            elif j < a:
                reason = "start_of_record"
            elif gap_all[lo:hi].any() or not all(np.isfinite(state_all[s][j]) for s in STATE_COLUMNS) \
                    or not np.isfinite(state_all["vehicle_speed_kmh"][max(a, jv)]):
                reason = "dropout"
            elif neutral_all[lo:hi].any():
                reason = "neutral"
            elif min(state_all["vehicle_speed_kmh"][j], state_all["vehicle_speed_kmh"][ia]) \
                    < float(params["min_speed_kmh"]):
                reason = "standstill"
            jj = min(max(j, a), b - 1)
            jv = min(max(jv, a), b - 1)
            braking = bool(brake_all[max(a, ia - n_brake) : ia + 1].any())
            row = {
                "drive": drive_all[ia], "time_s": time_all[ia],
                "direction": "up" if g1 > g0 else "down", "from_gear": g0, "to_gear": g1,
                **{s: state_all[s][jj] for s in STATE_COLUMNS},
                "vehicle_speed_kmh": state_all["vehicle_speed_kmh"][jv],
                "brake": braking, "state_sample": jj, "speed_sample": jv, "change_sample": ia,
                "state_from": "interruption" if found else "fixed_offset",
                "excluded_reason": reason,
            }
            pedal_win = state_all["accelerator_pedal_pct"][jj : ia + 1]
            pedal_max = float(np.nanmax(pedal_win)) if np.isfinite(pedal_win).any() else np.nan
            row["kind"] = classify(row, params, pedal_max)
            if not reason and row["direction"] == "up" and g0 != int(params["upshift_from_gear"]):
                row["excluded_reason"] = "gear_pair"
            rows.append(row)
    events = pd.DataFrame(rows, columns=[c for c in EVENT_COLUMNS if c != "event"])
    events.insert(0, "event", np.arange(len(events), dtype=np.int64))
    return events.astype({"from_gear": "int64", "to_gear": "int64", "brake": "bool",
                          "state_sample": "int64", "speed_sample": "int64", "change_sample": "int64"})


def classify(event: dict[str, Any], params: dict[str, Any], pedal_max_pct: float = np.nan) -> str:
    """Kind of a gear change: ``upshift``; for downshifts ``braking`` (brake pressed within
    ``brake_window_s`` before the change), ``kick_down`` (pedal at or above
    ``kickdown_pedal_pct`` at any sample from the state to the change: a kick-down is a pedal
    stab that the shift follows), ``free_deceleration`` (pedal at or below ``coast_pedal_pct``,
    no brake) or ``part_load`` (anything else)."""
    if event["direction"] == "up":
        return "upshift"
    pedal = event["accelerator_pedal_pct"]
    if event["brake"]:
        return "braking"
    peak = np.nanmax([pedal, pedal_max_pct]) if np.isfinite([pedal, pedal_max_pct]).any() else np.nan
    if np.isfinite(peak) and peak >= float(params["kickdown_pedal_pct"]):
        return "kick_down"
    if np.isfinite(pedal) and pedal <= float(params["coast_pedal_pct"]):
        return "free_deceleration"
    return "part_load"


def reread_states(events: pd.DataFrame, samples: pd.DataFrame) -> pd.DataFrame:
    """Events with their state columns read again from (smoothed) ``samples``."""
    out = events.copy()
    if out.empty:
        return out
    idx = out["state_sample"].to_numpy(dtype=np.int64)
    for s in STATE_COLUMNS:
        out[s] = samples[s].to_numpy(dtype=float)[idx]
    out["vehicle_speed_kmh"] = samples["vehicle_speed_kmh"].to_numpy(dtype=float)[
        out["speed_sample"].to_numpy(dtype=np.int64)]
    return out
