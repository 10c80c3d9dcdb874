"""Transformation and reporting nodes of the ``ingestion`` pipeline (KDD steps
*transformation* and *evaluation*): derived signals that every algorithm uses (seed study
eq. 2.10 acceleration, eq. 2.13's mechanical and battery power) and the per-drive ingestion
report (results contract: ``03_primary/ingestion_report.csv``)."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import pandas as pd

from onroad.config.ingestion import DeriveParams, SteeringParams, UnitCheckParams, params_block
from onroad.datasets.errors import NoUsableDriveError
from onroad.physics.units import KMH_PER_MPS
from onroad.pipelines.ingestion.primary import derive_columns, empty_primary, fill_from_meta
from onroad.pipelines.ingestion.steering import steering_zero_offset
from onroad.pipelines.ingestion.unit_checks import IDLE, CheckResult, check_drive
from onroad.pipelines.ingestion.unit_findings import apply_findings, propagate_by_source
from onroad.schema import (
    CAN_SIGNALS,
    CANONICAL_TO_PRIMARY,
    IMU_SIGNALS,
    PRIMARY_COLUMNS,
    SAMPLE_RATE_HZ,
)

log = logging.getLogger(__name__)

REPORT_COLUMNS: tuple[str, ...] = (
    "drive", "duration_s", "distance_km", "n_frames", "signals_missing", "imu_offset_s",
    "imu_correlation", "n_duplicate_timestamps", "n_gaps",
)
"""The results contract's columns, in order (more diagnostics follow them)."""
REPORT_EXTRA_COLUMNS: tuple[str, ...] = (
    "status", "problem", "source", "file", "n_expected_frames", "truncated",
    "n_nonmonotonic_timestamps", "n_impossible_timestamps", "gap_duration_s", "imu_status",
    "can_speed_latency_s", "imu_offset_note", "signals_present", "signals_dropped",
    "signals_derived", "signals_filled_from_drives_yml", "ambient_temperature_source",
    "ambient_pressure_source", "steering_offset_deg", "steering_offset_source",
    "speed_ratio_motor", "speed_ratio_gnss", "torque_speeding_up_nm",
    "battery_to_mechanical_power", "unit_status", "unit_problem",
)
"""Diagnostics after the contract columns: ``status`` ok | partial | excluded and ``problem``
(the paragraphs naming the file and what is wrong, empty when ok) first."""
DERIVE_LOG_COLUMNS = ("drive", "signals_derived", "signals_filled_from_drives_yml",
                      "ambient_temperature_source", "ambient_pressure_source",
                      "steering_offset_deg", "steering_offset_source", "speed_ratio_motor",
                      "speed_ratio_gnss", "torque_speeding_up_nm", "battery_to_mechanical_power",
                      "unit_status", "unit_problem")
UNIT_CHECK_COLUMNS = {"speed_vs_motor": "speed_ratio_motor", "speed_vs_gnss": "speed_ratio_gnss",
                      "torque_sign": "torque_speeding_up_nm",
                      "battery_power": "battery_to_mechanical_power"}
"""Derive-log column of each unit check's median (:mod:`.unit_checks`): ratios -, torque N m."""


_DERIVE_DEFAULTS: dict[str, Any] = {
    "signals_derived": "", "signals_filled_from_drives_yml": "",
    "ambient_temperature_source": "none", "ambient_pressure_source": "none",
    "steering_offset_deg": np.nan, "steering_offset_source": "none",
    "speed_ratio_motor": np.nan, "speed_ratio_gnss": np.nan, "torque_speeding_up_nm": np.nan,
    "battery_to_mechanical_power": np.nan, "unit_status": "not_checked", "unit_problem": "",
}
"""Report values of a drive that never reached the primary table."""


def _ambient_source(frame: pd.DataFrame, name: str, filled: list[str]) -> str:
    if name in filled:
        return "drives.yml"
    col = CANONICAL_TO_PRIMARY[name]
    return "logged" if frame[col].notna().any() else "none"


def _steering_offsets(frames: dict[str, pd.DataFrame], p: SteeringParams
                      ) -> dict[str, tuple[float, str]]:
    """drive -> (steering zero offset in deg, its source: ``campaign median`` (``scope:
    campaign``, the default: one zero for the sensor) | ``drive`` (its own estimate: ``scope:
    drive``, or a drive farther than ``max_drive_deviation_deg`` from the campaign's) |
    ``campaign median (<why not its own>)`` | ``not logged`` | ``not estimated: <why>``)."""
    own = {d: steering_zero_offset(f["steering_wheel_angle_deg"].to_numpy(float),
                                   f["vehicle_speed_kmh"].to_numpy(float), p.min_speed_kmh,
                                   p.window_deg, p.bandwidth_deg,
                                   int(p.min_straight_s * SAMPLE_RATE_HZ))
           for d, f in frames.items()}
    good = [o.offset_deg for o in own.values() if np.isfinite(o.offset_deg)]
    campaign = float(np.median(good)) if good else float("nan")
    near = [g for g in good if abs(g - campaign) <= p.max_drive_deviation_deg]
    if near:  # the sensor's zero from the drives that agree (a re-zeroed drive does not pull it)
        campaign = float(np.median(near))
    out: dict[str, tuple[float, str]] = {}
    for drive, o in own.items():
        if np.isfinite(o.offset_deg) and p.scope == "campaign" and \
                abs(o.offset_deg - campaign) <= p.max_drive_deviation_deg:
            out[drive] = (campaign, "campaign median")
        elif np.isfinite(o.offset_deg):
            out[drive] = (o.offset_deg, "drive")
        elif not frames[drive]["steering_wheel_angle_deg"].notna().any():
            out[drive] = (float("nan"), "not logged")
        elif np.isfinite(campaign):
            out[drive] = (campaign, f"campaign median ({o.reason})")
        else:
            out[drive] = (float("nan"), f"not estimated: {o.reason}")
    return out


def derive_signals(drives_resampled: pd.DataFrame, vehicle: dict[str, Any],
                   drives_meta: dict[str, Any], params: dict[str, Any],
                   drive_inventory: pd.DataFrame | None = None
                   ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The primary table: drives.yml fills what a recording lacks (enumerations, ambient
    temperature and pressure), then the derived signals (acceleration, motor angular speed,
    mechanical and battery power, gear ratio in use, the centred steering angle, the auxiliary
    power with vehicle.yml's ``unlogged_auxiliary_power_w``; a single-speed
    vehicle without gear/motor-speed signals gets gear 1 and a motor speed from speed, ratio and
    wheel radius), then each drive's unit checks (:mod:`.unit_checks`: a CAN speed in another
    unit leaves the drive out, a GNSS speed, motor speed, torque, battery current or ambient
    signal in another unit or sign is removed from it; a drive too short for a check takes the
    finding its source's other drives share, ``drive_inventory`` naming the sources).

    Raises:
        NoUsableDriveError: every drive's CAN speed is in another unit (the scale to set named).

    Returns:
        (``drives_primary`` with exactly :data:`onroad.schema.PRIMARY_COLUMNS`, derive log with
        :data:`DERIVE_LOG_COLUMNS`).
    """
    p = params_block(DeriveParams, params, "derive")
    parts = {str(d): f for d, f in drives_resampled.groupby("drive", sort=True, observed=True)}
    offsets = _steering_offsets(parts, p.steering)
    derived_drives = {}
    for drive, frame in parts.items():
        frame, filled = fill_from_meta(frame, drives_meta.get(drive))
        frame, derived = derive_columns(frame, vehicle, p.acceleration, offsets[drive][0],
                                        p.steering.smoothing_s)
        if derived:
            log.info("drive %s: %s not logged, derived from vehicle speed, gear ratio and wheel "
                     "radius", drive, " and ".join(derived))
        if np.isfinite(offsets[drive][0]):
            log.info("drive %s: steering zero offset %+.2f deg (%s)", drive, *offsets[drive])
        derived_drives[drive] = (frame, filled, derived)
    findings = _unit_findings(derived_drives, vehicle, drive_inventory, p.unit_checks)
    frames, rows = [], []
    for drive, (frame, filled, derived) in derived_drives.items():
        checks, checked = _unit_outcome(frame, findings.get(drive), p.unit_checks.enabled)
        if checked is not None and checked is not frame:  # a removed ambient signal: drives.yml
            checked, refilled = fill_from_meta(checked, drives_meta.get(drive))
            filled = [*filled, *refilled]
        kept = frame if checked is None else checked
        rows.append({"drive": drive, "signals_derived": ";".join(derived),
                     "signals_filled_from_drives_yml": ";".join(filled),
                     "ambient_temperature_source": _ambient_source(kept, "ambient_temperature",
                                                                   filled),
                     "ambient_pressure_source": _ambient_source(kept, "ambient_pressure", filled),
                     "steering_offset_deg": offsets[drive][0],
                     "steering_offset_source": offsets[drive][1], **checks})
        if checked is not None:
            frames.append(checked)
    if parts and not frames and p.unit_checks.enabled:
        others = ", ".join(r["drive"] for r in rows[1:])
        raise NoUsableDriveError(
            f"Every drive of the campaign ({len(parts)}) has its CAN speed in another unit, so "
            f"nothing can be ingested. {rows[0]['unit_problem']}"
            + (f" Each of {others} has the same kind of finding (the log names it)." if others
               else ""))
    primary = pd.concat(frames, ignore_index=True) if frames else empty_primary()
    unlogged_w = vehicle.get("unlogged_auxiliary_power_w")
    if unlogged_w and primary["aux_power_w"].notna().any():
        log.info("vehicle.yml unlogged_auxiliary_power_w: %.0f W added to the logged auxiliary "
                 "power of every drive", float(unlogged_w))
    elif unlogged_w:
        log.warning("vehicle.yml unlogged_auxiliary_power_w is set, but no drive logs "
                    "dcdc_power_hv, so it has no effect: map dcdc_power_hv in signal_map.yml or "
                    "columns.yml, or remove the key")
    return primary[list(PRIMARY_COLUMNS)], pd.DataFrame(rows, columns=list(DERIVE_LOG_COLUMNS))


def _distance_km(frame: pd.DataFrame) -> float:
    v_mps = np.nan_to_num(frame["vehicle_speed_kmh"].to_numpy(float)) / KMH_PER_MPS
    t = frame["time_s"].to_numpy(float)
    return float(np.trapezoid(v_mps, t) / 1000.0) if t.size > 1 else 0.0


def _truthy(value: Any) -> bool:
    return str(value).strip().lower() in ("true", "1", "1.0")


def _index(frame: pd.DataFrame | None) -> pd.DataFrame | None:
    if frame is None or not len(frame):
        return None
    return frame.drop_duplicates("drive").set_index(frame["drive"].drop_duplicates().astype(str))


def _row(frame: pd.DataFrame | None, drive: str) -> pd.Series | None:
    return frame.loc[drive] if frame is not None and drive in frame.index else None


def _offset_note(latency_s: float) -> str:
    if latency_s == 0.0:
        return ("IMU minus CAN clock offset including the CAN speed latency: "
                "can_speed_latency_s is 0 s (vehicle.yml, default), so the value is the clock "
                "offset minus the latency by which CAN vehicle_speed lags the motion")
    return (f"IMU minus CAN clock offset; the CAN speed latency of {latency_s:g} s "
            "(vehicle.yml can_speed_latency_s) is taken out")


def _imu_part(c: pd.Series | None, m: pd.Series | None) -> tuple[str, str | None, bool]:
    """(imu_status, problem sentence or None, partial?) of one drive."""
    if m is not None and not _truthy(m["imu_usable"]):
        return f"export not used: {m['imu_problem']}", str(m["imu_problem"]), True
    problem = str(m["imu_problem"]) if m is not None and pd.notna(m["imu_problem"]) else None
    if c is None:
        return ("no export" if m is None else "not aligned: the drive could not be decoded",
                problem, problem is not None)
    status = "aligned" if _truthy(c["ok"]) else f"not aligned: {c['reason']}"
    return status, problem, problem is not None


def _unit_findings(derived_drives: dict[str, tuple[pd.DataFrame, list[str], list[str]]],
                   vehicle: dict[str, Any], drive_inventory: pd.DataFrame | None,
                   p: UnitCheckParams) -> dict[str, list[CheckResult]]:
    """drive -> its unit checks (:mod:`.unit_checks`), findings carried over within a source."""
    if not p.enabled:
        return {}
    radius_m = float(vehicle["wheel_radius_m"])
    found = {d: check_drive(d, frame, radius_m, "engine_rpm" not in derived, p, filled)
             for d, (frame, filled, derived) in derived_drives.items()}
    source_of = ({} if drive_inventory is None or "source" not in drive_inventory else
                 dict(zip(drive_inventory["drive"].astype(str), drive_inventory["source"])))
    return propagate_by_source(found, source_of, p.min_drives_to_propagate)


def _unit_outcome(frame: pd.DataFrame, results: list[CheckResult] | None, enabled: bool
                  ) -> tuple[dict[str, Any], pd.DataFrame | None]:
    """The derive-log fields of one drive's unit checks and the drive as it goes on (None:
    left out). Each finding is a warning."""
    if not enabled or results is None:
        return {"unit_status": "not_checked"}, frame
    checked = apply_findings(frame, results)
    problems = [r.problem for r in results if r.problem]
    for text in problems:
        log.warning("%s", text)
    status = ("excluded" if checked is None else
              "partial" if any(r.remove for r in results) else
              "ok" if any(r.verdict not in IDLE for r in results) else "not_checked")
    return ({UNIT_CHECK_COLUMNS[r.check]: r.value for r in results if r.check in UNIT_CHECK_COLUMNS}
            | {"unit_status": status, "unit_problem": " ".join(problems)}), checked


def build_ingestion_report(inventory: pd.DataFrame, decode_log: pd.DataFrame,
                           clock_offsets: pd.DataFrame, resample_log: pd.DataFrame,
                           derive_log: pd.DataFrame, drives_primary: pd.DataFrame,
                           imu_read_log: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per drive of the campaign, usable or not (results contract columns first, then
    :data:`REPORT_EXTRA_COLUMNS`): duration and distance on the 10 Hz base, frames read,
    signals missing (canonical CAN signals, and IMU signals of drives with an IMU export, that
    were not logged), the IMU clock offset and its correlation (empty when not aligned),
    dropped duplicate timestamps, gaps; ``status`` ok | partial | excluded with ``problem``
    naming the file and what is wrong. One warning line per partial or excluded drive."""
    dlog, clock, rlog = _index(decode_log), _index(clock_offsets), _index(resample_log)
    der, ilog = _index(derive_log), _index(imu_read_log)
    prim = {str(k): g for k, g in drives_primary.groupby("drive", observed=True)}
    rows = []
    for inv in inventory.itertuples(index=False):
        drive = str(inv.drive)
        d, r, c = _row(dlog, drive), _row(rlog, drive), _row(clock, drive)
        e, m = _row(der, drive), _row(ilog, drive)
        present = set(str(d["signals"]).split(",")) if d is not None and pd.notna(d["signals"]) else set()
        if r is not None:
            present |= set(str(r["signals_present"]).split(";"))
        expected = list(CAN_SIGNALS) + (list(IMU_SIGNALS) if pd.notna(inv.imu_file) or
                                        present & set(IMU_SIGNALS) else [])
        imu_ok = c is not None and _truthy(c["ok"])
        status = str(d["status"]) if d is not None else "excluded"
        problems = [str(d["problem"])] if d is not None and pd.notna(d["problem"]) else []
        if d is None:
            problems.append(f"{inv.file} was not decoded.")
        if e is not None and e["unit_status"] in ("partial", "excluded") and status != "excluded":
            status = str(e["unit_status"])
            problems.append(str(e["unit_problem"]))
        imu_status, imu_problem, imu_partial = _imu_part(c, m)
        if imu_problem and status != "excluded":
            problems.append(imu_problem)
            status = "partial" if imu_partial else status
        latency = float(c["can_speed_latency_s"]) if c is not None else np.nan
        frame = prim.get(drive)
        rows.append({
            "drive": drive,
            "duration_s": float(r["duration_s"]) if r is not None else np.nan,
            "distance_km": _distance_km(frame) if frame is not None else np.nan,
            "n_frames": d["n_frames"] if d is not None else np.nan,
            "signals_missing": ";".join(s for s in expected if s not in present),
            "imu_offset_s": float(c["offset_s"]) if imu_ok else np.nan,
            "imu_correlation": float(c["correlation"]) if imu_ok else np.nan,
            "n_duplicate_timestamps": r["n_duplicate_timestamps"] if r is not None else np.nan,
            "n_gaps": r["n_gaps"] if r is not None else np.nan,
            "status": status,
            "problem": " ".join(problems),
            "source": inv.source,
            "file": inv.file,
            "n_expected_frames": d["n_expected_frames"] if d is not None else np.nan,
            "truncated": _truthy(d["truncated"]) if d is not None else False,
            "n_nonmonotonic_timestamps": r["n_nonmonotonic_timestamps"] if r is not None else np.nan,
            "n_impossible_timestamps": (int(float(d["n_impossible_timestamps"] or 0)) if d is not None
                                        else 0) + (int(float(m["n_impossible_timestamps"] or 0))
                                                   if m is not None else 0),
            "gap_duration_s": r["gap_duration_s"] if r is not None else np.nan,
            "imu_status": imu_status,
            "can_speed_latency_s": latency,
            "imu_offset_note": _offset_note(latency) if imu_ok else "",
            "signals_present": ";".join(sorted(present)),
            "signals_dropped": str(d["signals_dropped"]) if d is not None and pd.notna(
                d["signals_dropped"]) else "",
            **{k: (e[k] if e is not None else v) for k, v in _DERIVE_DEFAULTS.items()},
        })
        notes = str(d["signal_notes"]) if d is not None and pd.notna(d.get("signal_notes")) else ""
        if notes:  # how signals were decoded: unit labels, value tables (decode_log)
            rows[-1]["unit_problem"] = f"{notes} {rows[-1]['unit_problem'] or ''}".strip()
    report = pd.DataFrame(rows, columns=[*REPORT_COLUMNS, *REPORT_EXTRA_COLUMNS])
    for col in ("n_frames", "n_duplicate_timestamps", "n_gaps", "n_expected_frames",
                "n_nonmonotonic_timestamps", "n_impossible_timestamps"):
        report[col] = pd.to_numeric(report[col], errors="coerce").astype("Int64")
    report["steering_offset_deg"] = pd.to_numeric(report["steering_offset_deg"], errors="coerce")
    for row in report[report["status"] != "ok"].itertuples(index=False):
        log.warning("drive %s (%s) is %s: %s", row.drive, row.file, row.status, row.problem)
    counts = report["status"].value_counts()
    log.info("ingested %d of %d drive(s) (%d partial, %d excluded): %.2f h, %.1f km",
             int(counts.get("ok", 0) + counts.get("partial", 0)), len(report),
             int(counts.get("partial", 0)), int(counts.get("excluded", 0)),
             np.nansum(report.duration_s) / 3600.0, np.nansum(report.distance_km))
    return report


def plot_ingestion_report(ingestion_report: pd.DataFrame) -> Any:
    """The ingestion report as a plotly figure (``08_reporting/ingestion_report.html``)."""
    from onroad.reporting.ingestion_figures import ingestion_report_figure

    return ingestion_report_figure(ingestion_report)
