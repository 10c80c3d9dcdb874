"""Transformation and reporting nodes of the ``ingestion`` pipeline (KDD steps
*transformation* and *evaluation*): derived signals that every algorithm uses (seed study
eq. 2.10 acceleration, eq. 2.13's mechanical and battery power) and the per-drive ingestion
report (results contract: ``03_primary/ingestion_report.csv``)."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import pandas as pd

from onroad.config.ingestion import DeriveParams, params_block
from onroad.pipelines.ingestion.primary import derive_columns, empty_primary, fill_from_meta
from onroad.schema import CAN_SIGNALS, IMU_SIGNALS, PRIMARY_COLUMNS
from onroad.physics.units import KMH_PER_MPS

log = logging.getLogger(__name__)

REPORT_COLUMNS: tuple[str, ...] = (
    "drive", "duration_s", "distance_km", "n_frames", "signals_missing", "imu_offset_s",
    "imu_correlation", "n_duplicate_timestamps", "n_gaps",
)
"""The results contract's columns, in order (more diagnostics follow them)."""
REPORT_EXTRA_COLUMNS: tuple[str, ...] = (
    "source", "status", "file", "n_expected_frames", "truncated", "problem",
    "n_nonmonotonic_timestamps", "gap_duration_s", "imu_status", "signals_present",
    "signals_derived", "signals_filled_from_drives_yml",
)
DERIVE_LOG_COLUMNS = ("drive", "signals_derived", "signals_filled_from_drives_yml")


def derive_signals(drives_resampled: pd.DataFrame, vehicle: dict[str, Any],
                   drives_meta: dict[str, Any], params: dict[str, Any]
                   ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The primary table: drives.yml fills what a recording lacks, then the derived signals
    (acceleration, motor angular speed, mechanical and battery power, gear ratio in use; a
    single-speed vehicle without gear/motor-speed signals gets gear 1 and a motor speed from
    speed, ratio and wheel radius).

    Returns:
        (``drives_primary`` with exactly :data:`onroad.schema.PRIMARY_COLUMNS`, derive log).
    """
    p = params_block(DeriveParams, params, "derive")
    frames, rows = [], []
    for drive, frame in drives_resampled.groupby("drive", sort=True, observed=True):
        drive = str(drive)
        frame, filled = fill_from_meta(frame, drives_meta.get(drive))
        frame, derived = derive_columns(frame, vehicle, p.acceleration)
        if derived:
            log.info("drive %s: %s not logged, derived from vehicle speed, gear ratio and wheel "
                     "radius", drive, " and ".join(derived))
        rows.append({"drive": drive, "signals_derived": ";".join(derived),
                     "signals_filled_from_drives_yml": ";".join(filled)})
        frames.append(frame)
    primary = pd.concat(frames, ignore_index=True) if frames else empty_primary()
    return primary[list(PRIMARY_COLUMNS)], pd.DataFrame(rows, columns=list(DERIVE_LOG_COLUMNS))


def _distance_km(frame: pd.DataFrame) -> float:
    v_mps = np.nan_to_num(frame["vehicle_speed_kmh"].to_numpy(float)) / KMH_PER_MPS
    t = frame["time_s"].to_numpy(float)
    return float(np.trapezoid(v_mps, t) / 1000.0) if t.size > 1 else 0.0


def build_ingestion_report(inventory: pd.DataFrame, decode_log: pd.DataFrame,
                           clock_offsets: pd.DataFrame, resample_log: pd.DataFrame,
                           derive_log: pd.DataFrame, drives_primary: pd.DataFrame) -> pd.DataFrame:
    """One row per drive (results contract columns first, then diagnostics): duration and
    distance on the 10 Hz base, frames read, signals missing (canonical CAN signals, and IMU
    signals of drives with an IMU export, that were not logged), the IMU clock offset and its
    correlation (empty when not aligned), dropped duplicate timestamps, gaps, and where a
    truncated recording broke."""
    dlog = decode_log.set_index("drive")
    clock = clock_offsets.set_index("drive") if len(clock_offsets) else None
    rlog = resample_log.set_index("drive") if len(resample_log) else None
    der = derive_log.set_index("drive") if len(derive_log) else None
    prim = {str(k): g for k, g in drives_primary.groupby("drive", observed=True)}
    rows = []
    for inv in inventory.itertuples(index=False):
        drive = str(inv.drive)
        d = dlog.loc[drive] if drive in dlog.index else None
        present = set(str(d["signals"]).split(",")) if d is not None and pd.notna(d["signals"]) else set()
        r = rlog.loc[drive] if rlog is not None and drive in rlog.index else None
        if r is not None:
            present |= set(str(r["signals_present"]).split(";"))
        expected = list(CAN_SIGNALS) + (list(IMU_SIGNALS) if pd.notna(inv.imu_file) or
                                        present & set(IMU_SIGNALS) else [])
        c = clock.loc[drive] if clock is not None and drive in clock.index else None
        imu_ok = c is not None and str(c["ok"]).strip().lower() in ("true", "1", "1.0")
        frame = prim.get(drive)
        e = der.loc[drive] if der is not None and drive in der.index else None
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
            "source": inv.source,
            "status": d["status"] if d is not None else "not decoded",
            "file": inv.file,
            "n_expected_frames": d["n_expected_frames"] if d is not None else np.nan,
            "truncated": (str(d["truncated"]).strip().lower() in ("true", "1", "1.0")
                          if d is not None else False),
            "problem": d["problem"] if d is not None else None,
            "n_nonmonotonic_timestamps": r["n_nonmonotonic_timestamps"] if r is not None else np.nan,
            "gap_duration_s": r["gap_duration_s"] if r is not None else np.nan,
            "imu_status": ("no export" if c is None else
                           ("aligned" if imu_ok else f"not aligned: {c['reason']}")),
            "signals_present": ";".join(sorted(present)),
            "signals_derived": e["signals_derived"] if e is not None else "",
            "signals_filled_from_drives_yml": (e["signals_filled_from_drives_yml"]
                                               if e is not None else ""),
        })
    report = pd.DataFrame(rows, columns=[*REPORT_COLUMNS, *REPORT_EXTRA_COLUMNS])
    for col in ("n_frames", "n_duplicate_timestamps", "n_gaps", "n_expected_frames",
                "n_nonmonotonic_timestamps"):
        report[col] = pd.to_numeric(report[col], errors="coerce").astype("Int64")
    bad = report[(report["status"] != "ok") | report["truncated"]]
    for row in bad.itertuples(index=False):
        log.warning("ingestion report: drive %s %s: %s", row.drive, row.status, row.problem)
    log.info("ingested %d of %d drive(s): %.2f h, %.1f km", int((report.status == "ok").sum()),
             len(report), np.nansum(report.duration_s) / 3600.0, np.nansum(report.distance_km))
    return report


def plot_ingestion_report(ingestion_report: pd.DataFrame) -> Any:
    """The ingestion report as a plotly figure (``08_reporting/ingestion_report.html``)."""
    from onroad.reporting.ingestion_figures import ingestion_report_figure

    return ingestion_report_figure(ingestion_report)
