"""Selection nodes of the ``ingestion`` pipeline (KDD step *selection*, seed study section 2.5):
read and validate the campaign, discover its drives, decode the CAN recordings and the decoded
tables, read the IMU exports. Pure functions: data and parameters in, data out; the raw files
are read through the campaign datasets of :mod:`onroad.datasets`.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from onroad.can.errors import RecordingError
from onroad.config import parse_drives, parse_vehicle
from onroad.config.ingestion import ImuParams, RecordingParams, params_block
from onroad.datasets.errors import CampaignError, ImuFormatError, IngestionError, ReferenceDataError
from onroad.datasets.lazy import LazyFiles
from onroad.pipelines.ingestion.tables import apply_columns_spec, concat_long, signals_to_long
from onroad.schema import CAN_SIGNALS, IMU_SIGNALS

log = logging.getLogger(__name__)

DECODE_LOG_COLUMNS = ("drive", "source", "file", "status", "n_frames", "n_expected_frames",
                      "truncated", "problem", "origin_unix_s", "origin_absolute", "signals")


def _progress(items: list, desc: str):
    return tqdm(items, desc=desc, unit="drive", disable=None, leave=False)


# --------------------------------------------------------------------------- selection
def validate_vehicle(raw_vehicle: Any, raw_dir: str) -> dict[str, Any]:
    """Validate ``vehicle.yml`` (:class:`onroad.config.VehicleSpec`) into the ``vehicle`` dict."""
    spec = parse_vehicle(raw_vehicle, Path(raw_dir) / "vehicle.yml")
    log.info("vehicle %r: %d gear(s) %s, test mass %.0f kg, rotating mass %.1f kg%s",
             spec.name, spec.n_gears, spec.gear_ratios, spec.test_mass_kg,
             spec.rotating_mass_effective_kg, "" if spec.rotating_mass_kg is not None else
             " (WLTP allowance)")
    return spec.to_dict()


def read_drive_metadata(raw_drives: Any, raw_dir: str) -> dict[str, dict[str, Any]]:
    """Validate ``drives.yml`` (optional) into ``drives_meta``: drive -> {drive_mode, ...}."""
    return parse_drives(raw_drives, Path(raw_dir) / "drives.yml").to_dict()


def validate_reference(raw_reference: dict[str, Any], vehicle: dict[str, Any]) -> dict[str, Any]:
    """Check the laboratory references against the vehicle (gears exist) into
    ``campaign_reference`` (``road_load``, ``efficiency``, ``shift_strategy``)."""
    eff = raw_reference.get("efficiency") or {}
    bad = [g for g in eff if not 1 <= int(g) <= int(vehicle["n_gears"])]
    if bad:
        raise ReferenceDataError(
            f"reference/efficiency_gear{bad[0]}.csv is for gear {bad[0]}, but vehicle.yml lists "
            f"{vehicle['n_gears']} gear(s). Rename the file to the gear it was measured in or fix "
            "gear_ratios in vehicle.yml."
        )
    ref = {"road_load": dict(raw_reference.get("road_load") or {}),
           "efficiency": {int(g): f for g, f in eff.items()},
           "shift_strategy": raw_reference.get("shift_strategy")}
    log.info("reference: road-load models %s, efficiency maps for gears %s, shift strategy %s",
             sorted(ref["road_load"]), sorted(ref["efficiency"]),
             "present" if ref["shift_strategy"] is not None else "absent")
    return ref


def discover_drives(can_files: LazyFiles, decoded_files: LazyFiles, imu_files: LazyFiles,
                    drives_meta: dict[str, Any], raw_dir: str) -> pd.DataFrame:
    """The drives of the campaign: one row per drive with its source and files.

    A drive is a recording in ``can/`` or a table in ``decoded/`` (the CAN recording wins when
    both exist). Raises :class:`CampaignError` when there is no drive at all or recordings come
    without a DBC.
    """
    for where, files in (("can/", can_files), ("decoded/", decoded_files), ("imu/", imu_files)):
        for name, why in files.ignored.items():
            log.warning("%s/%s%s is ignored: %s", raw_dir, where, name, why)
    for files in (can_files, decoded_files):
        for drive, paths in (files.extras.get("duplicates") or {}).items():
            raise CampaignError(
                f"Drive {drive!r} has {len(paths)} files in {files.folder}: "
                f"{', '.join(Path(p).name for p in paths)}. Keep exactly one per drive (the "
                "drive name is the file stem); move or rename the others."
            )
    if len(can_files) == 0 and len(decoded_files) == 0:
        raise CampaignError(
            f"The campaign {raw_dir} has no drive: {can_files.folder} holds no recording "
            f"(.blf .asc .log .trc .mf4) and {decoded_files.folder} holds no decoded table "
            "(.csv .parquet). Put one recording per drive into can/ (with the DBC) or the "
            "decoded tables into decoded/, or point raw_dir at the right folder "
            "(kedro run --params raw_dir=/path/to/campaign)."
        )
    if len(can_files) and not can_files.extras.get("dbc_files"):
        raise CampaignError(
            f"{can_files.folder} holds {len(can_files)} recording(s) but no .dbc file, so no "
            "signal can be decoded. Copy the vehicle's DBC file(s) into can/."
        )
    rows = []
    for drive in sorted(set(can_files.paths) | set(decoded_files.paths)):
        if drive in can_files and drive in decoded_files:
            log.warning("drive %s has a CAN recording and a decoded table: the recording is "
                        "used, %s is ignored", drive, decoded_files.paths[drive])
        source = "can" if drive in can_files else "decoded"
        rows.append({
            "drive": drive,
            "source": source,
            "file": (can_files if source == "can" else decoded_files).paths[drive],
            "imu_file": imu_files.paths.get(drive),
            "in_drives_yml": drive in drives_meta,
        })
    for drive in sorted(set(imu_files.paths) - {r["drive"] for r in rows}):
        log.warning("%s has no drive of that name in can/ or decoded/: it is ignored",
                    imu_files.paths[drive])
    for drive in sorted(set(drives_meta) - {r["drive"] for r in rows}):
        log.warning("drives.yml lists %s, which has no recording or table: it is ignored", drive)
    inventory = pd.DataFrame(rows).astype({"drive": "string", "source": "string",
                                           "file": "string", "imu_file": "string"})
    log.info("campaign %s: %d drive(s) (%d CAN, %d decoded), %d with IMU", raw_dir,
             len(inventory), int((inventory.source == "can").sum()),
             int((inventory.source == "decoded").sum()), int(inventory.imu_file.notna().sum()))
    return inventory


def _log_row(drive: str, source: str, file: str, **kw: Any) -> dict[str, Any]:
    row = dict.fromkeys(DECODE_LOG_COLUMNS)
    row.update({"drive": drive, "source": source, "file": file, "status": "ok",
                "truncated": False, "origin_absolute": True}, **kw)
    return row


def _unusable(row: dict[str, Any], message: str, policy: str, exc: Exception | None = None):
    if policy == "raise":
        raise IngestionError(message) from exc
    log.error("%s The drive is skipped (ingestion.recordings.on_unreadable: skip).", message)
    row.update(status="skipped", problem=message)


def decode_recordings(can_files: LazyFiles, inventory: pd.DataFrame,
                      params: dict[str, Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Decode every CAN recording (DBC + signal map) into long per-signal samples.

    Truncated recordings keep what was readable; the CAN layer's sentence about where the file
    broke goes to the log and the decode log. A recording that cannot be read or has no frames
    is skipped (or raises, ``on_unreadable: raise``). Map/DBC mismatches always raise.

    Returns:
        (long samples, decode log): ``time_s`` is relative to each drive's first CAN sample,
        whose Unix time is ``origin_unix_s`` in the log.
    """
    p = params_block(RecordingParams, params, "recordings")
    parts, logs = [], []
    drives = inventory[inventory["source"] == "can"]
    for drive, file in _progress(list(zip(drives["drive"], drives["file"])), "decode"):
        row = _log_row(drive, "can", file)
        logs.append(row)
        try:
            rec = can_files.load(drive)
        except RecordingError as exc:
            _unusable(row, str(exc), p.on_unreadable, exc)
            continue
        row.update(n_frames=int(rec.n_frames), n_expected_frames=rec.n_expected,
                   truncated=bool(rec.truncated), problem=rec.problem)
        if rec.truncated:
            log.warning("drive %s: %s Decoded what was readable (%d frames).", drive,
                        rec.problem or f"{file} is truncated.", rec.n_frames)
        if rec.n_frames == 0:
            _unusable(row, f"Recording {file} has no CAN frames at all. Check that the logger "
                      "recorded the bus (right channel, bitrate) or remove the file from can/.",
                      p.on_unreadable)
            continue
        sigs = {n: (s.time_s, s.values, s.source) for n, s in rec.signals.items() if len(s.time_s)}
        if not sigs:
            _unusable(row, f"Recording {file} has {rec.n_frames} frames but none carries a mapped "
                      "signal. Check that the DBC in can/ describes this vehicle's messages and "
                      "that signal_map.yml points at them.", p.on_unreadable)
            continue
        can_times = [s[0] for n, s in sigs.items() if n in CAN_SIGNALS] or [s[0] for s in sigs.values()]
        origin = float(min(np.nanmin(t) for t in can_times))
        row.update(origin_unix_s=origin, signals=",".join(sorted(sigs)))
        parts.append(signals_to_long(drive, sigs, origin))
    return concat_long(parts), pd.DataFrame(logs, columns=list(DECODE_LOG_COLUMNS))


def read_decoded_tables(decoded_files: LazyFiles, inventory: pd.DataFrame,
                        drives_meta: dict[str, Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Read the ``decoded/`` tables through ``columns.yml`` (column map, scale/offset, time
    origin) into long per-signal samples, like :func:`decode_recordings`."""
    spec = decoded_files.extras.get("spec")
    parts, logs = [], []
    drives = inventory[inventory["source"] == "decoded"]
    for drive, file in _progress(list(zip(drives["drive"], drives["file"])), "decoded tables"):
        table = decoded_files.load(drive)
        start = (drives_meta.get(drive) or {}).get("start_unix_s")
        if spec.time.origin == "drive_start" and start is None:
            log.warning("drive %s: columns.yml says origin: drive_start but drives.yml has no "
                        "`start` for it; its absolute time is unknown (IMU alignment is refused)",
                        drive)
        sigs, absolute = apply_columns_spec(table, spec, file, start)
        row = _log_row(drive, "decoded", file, n_frames=len(table), origin_absolute=absolute)
        logs.append(row)
        if not sigs or len(table) == 0:
            _unusable(row, f"{file} has no rows or no canonical signal (map them in "
                      "decoded/columns.yml).", "skip")
            continue
        t_all = np.concatenate([s[0] for s in sigs.values()])
        origin = float(np.nanmin(t_all))
        row.update(origin_unix_s=origin, signals=",".join(sorted(sigs)))
        parts.append(signals_to_long(drive, sigs, origin))
    return concat_long(parts), pd.DataFrame(logs, columns=list(DECODE_LOG_COLUMNS))


def collect_decoded_signals(can_long: pd.DataFrame, can_log: pd.DataFrame,
                            table_long: pd.DataFrame, table_log: pd.DataFrame
                            ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One long table ``drives_decoded`` and one decode log for all drives."""
    logs = pd.concat([f for f in (can_log, table_log) if len(f)] or [can_log], ignore_index=True)
    usable = logs[logs["status"] == "ok"]
    if usable.empty:
        raise IngestionError(
            "No drive of the campaign could be decoded: "
            + " ".join(str(x) for x in logs["problem"].dropna()) +
            " Fix or replace the files named above."
        )
    return concat_long([can_long, table_long]), logs.reset_index(drop=True)


def read_imu_exports(imu_files: LazyFiles, inventory: pd.DataFrame,
                     params: dict[str, Any]) -> pd.DataFrame:
    """Read ``imu/<drive>.csv`` of every drive (IMU clock, Unix s) into one table:
    ``drive``, ``time`` (s), and the IMU signals in canonical names and units."""
    import difflib

    p = params_block(ImuParams, params, "imu")
    parts = []
    rows = inventory[inventory["imu_file"].notna()]
    for drive in _progress(list(rows["drive"]), "imu"):
        path = imu_files.paths[drive]
        frame = imu_files.load(drive)
        frame = frame.rename(columns=lambda c: str(c).strip())
        missing = [c for c in p.required_columns if c not in frame.columns]
        if missing:
            close = {m: difflib.get_close_matches(m, list(frame.columns), n=2) for m in missing}
            raise ImuFormatError(
                f"{path} lacks the column(s) {missing} (found {list(frame.columns)}; close "
                f"matches {close}). An IMU export needs the columns {p.required_columns} "
                "(raw-data contract): rename the header or re-export, or remove the file from "
                "imu/ to ingest the drive without IMU."
            )
        cols = ["time", *[c for c in IMU_SIGNALS if c in frame.columns]]
        out = frame[cols].apply(pd.to_numeric, errors="coerce")
        if out["time"].isna().mean() > 0.5 or out["speed_gnss"].isna().mean() > 0.5:
            raise ImuFormatError(
                f"{path}: most values of `time`/`speed_gnss` are not numbers. The export must use "
                "`,` as separator and `.` as decimal mark with Unix seconds in `time`."
            )
        out.insert(0, "drive", drive)
        parts.append(out)
    if not parts:
        return pd.DataFrame({"drive": pd.Series([], dtype="string"), "time": pd.Series([], dtype=float)})
    out = pd.concat(parts, ignore_index=True)
    out["drive"] = out["drive"].astype("string")
    return out
