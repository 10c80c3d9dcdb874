"""Decoding nodes of the ``ingestion`` pipeline (KDD step *selection*): CAN recordings and
decoded tables -> long per-signal samples, one drive at a time, never letting one bad drive
stop the campaign.

A drive that cannot be read, has no frames, no time or no ``vehicle_speed`` is ``excluded``; a
truncated file, a dropped signal or impossible timestamps make it ``partial``. The campaign
stops (:func:`collect_decoded_signals`) only when no drive is usable, with one paragraph that
names the defect (:class:`SpeedSignalMissingError` when ``vehicle_speed`` is missing
everywhere, else :class:`NoUsableDriveError` listing each drive and why).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from onroad.config.errors import InputError
from onroad.config.ingestion import RecordingParams, params_block
from onroad.datasets.errors import IngestionError, NoUsableDriveError, SpeedSignalMissingError
from onroad.datasets.lazy import LazyFiles
from onroad.pipelines.ingestion.drive_log import (
    DECODE_LOG_COLUMNS,
    add_problem,
    drop_impossible_times,
    drop_signals,
    group_reasons,
    impossible_times_sentence,
    log_row,
    note_signals,
)
from onroad.pipelines.ingestion.tables import concat_long, read_columns, signals_to_long
from onroad.schema import CAN_SIGNALS

log = logging.getLogger(__name__)

SPEED = "vehicle_speed"
_SPEED_HINTS = ("speed", "geschw", "velo", "_v_", "kmh")


def _progress(items: list, desc: str):
    return tqdm(items, desc=desc, unit="drive", disable=None, leave=False)


def _error_text(exc: Exception, file: str) -> str:
    """The paragraph of an input error, or a sentence naming the file for anything else."""
    if isinstance(exc, InputError):
        return str(exc)
    return (f"{file} could not be read ({type(exc).__name__}: {exc}). Check that the file is "
            "complete and in the format its suffix says, or remove it from the campaign.")


def _exclude(row: dict[str, Any], message: str, policy: str = "skip",
             exc: Exception | None = None) -> None:
    if policy == "raise":
        raise IngestionError(message) from exc
    add_problem(row, message, "excluded")
    log.info("drive %s is excluded: %s", row["drive"], message)


def _can_speed_hint(can_files: LazyFiles) -> str:
    """Where ``vehicle_speed`` was searched in can/ and what resembles it."""
    from onroad.can.dbc import load_dbcs
    from onroad.can.signal_map import close_signal_names

    dbc_files = list(can_files.extras.get("dbc_files") or [])
    smap = can_files.extras.get("signal_map")
    try:
        close = close_signal_names(SPEED, load_dbcs(dbc_files), hints=_SPEED_HINTS)
    except InputError:
        close = []
    where = (f"{smap} has no entry for it (or sets it to null)" if smap else
             f"there is no {Path(can_files.folder) / 'signal_map.yml'}")
    return (f"no DBC in can/ ({', '.join(Path(f).name for f in dbc_files) or 'none'}) defines a "
            f"signal named {SPEED} and {where} (close matches in the DBCs: "
            f"{', '.join(close) or 'none'}); map it in signal_map.yml "
            f"(`{SPEED}: Message.Signal`, km/h)")


def _problems(drives: pd.DataFrame) -> list[str | None]:
    """The inventory's per-drive problem (two files for one drive, no DBC), or None."""
    if "problem" not in drives.columns:
        return [None] * len(drives)
    return [None if pd.isna(x) else str(x) for x in drives["problem"]]


def _can_signals(rec: Any) -> dict[str, tuple[np.ndarray, np.ndarray, str]]:
    return {n: (s.time_s, s.values, s.source) for n, s in rec.signals.items() if len(s.time_s)}


def decode_recordings(can_files: LazyFiles, inventory: pd.DataFrame,
                      params: dict[str, Any]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Decode every CAN recording (DBC + signal map) into long per-signal samples.

    Per drive: an unreadable recording or one without frames is ``excluded`` (with
    ``on_unreadable: raise`` it stops with :class:`IngestionError`); a truncated one is
    decoded up to the break (``partial``, the CAN layer's sentence on where it broke); a
    ``signal_map.yml`` entry that no DBC has drops that signal (``partial``, one warning per
    signal listing close matches); a drive without ``vehicle_speed`` is ``excluded``; samples
    with impossible timestamps are dropped (``partial``).

    Returns:
        (long samples, decode log :data:`DECODE_LOG_COLUMNS`): ``time_s`` is relative to each
        drive's first CAN sample, whose Unix time is ``origin_unix_s`` in the log.
    """
    p = params_block(RecordingParams, params, "recordings")
    parts, logs = [], []
    warned: set[str] = set()
    speed_hint: str | None = None
    drives = inventory[inventory["source"] == "can"]
    for drive, file, known in _progress(list(zip(drives["drive"], drives["file"],
                                                 _problems(drives))), "decode"):
        row = log_row(str(drive), "can", str(file))
        logs.append(row)
        if known:
            _exclude(row, known)
            continue
        try:
            rec = can_files.load(drive)
        except Exception as exc:  # one bad drive never stops the campaign
            log.debug("drive %s: %s", drive, exc, exc_info=True)
            _exclude(row, _error_text(exc, file), p.on_unreadable, exc)
            continue
        row.update(n_frames=int(rec.n_frames), n_expected_frames=rec.n_expected,
                   truncated=bool(rec.truncated))
        if rec.n_frames == 0:
            _exclude(row, f"Recording {file} has no CAN frames at all. Check that the logger "
                     "recorded the bus (right channel, bitrate) or remove the file from can/.",
                     p.on_unreadable)
            continue
        if rec.truncated:
            add_problem(row, rec.problem or f"{file} is truncated; the readable part is used.",
                        "partial")
        for name, why in rec.dropped.items():
            if name not in warned:
                warned.add(name)
                log.warning("%s is dropped for every CAN drive: %s", name, why)
        drop_signals(row, rec.dropped)
        note_signals(row, rec.signal_notes, warned, "can", log)
        sigs = _can_signals(rec)
        if SPEED not in sigs:
            if SPEED in rec.dropped:
                hint = rec.dropped[SPEED]
            elif SPEED in rec.signals:
                src = rec.signals[SPEED].source
                _exclude(row, f"Recording {file} has no frame of {src.split('.')[0]}, the "
                         f"message that carries {SPEED} ({src}): without vehicle speed the "
                         "drive cannot be used.")
                continue
            else:
                speed_hint = speed_hint or _can_speed_hint(can_files)
                hint = speed_hint
            row.update(speed_missing=True, speed_hint=hint)
            _exclude(row, f"{file}: {SPEED} is not decoded, so the drive cannot be used: {hint}")
            continue
        sigs = _without_impossible_times(row, file, sigs, p.max_time_jump_s)
        can_times = [s[0] for n, s in sigs.items() if n in CAN_SIGNALS] or [s[0] for s in sigs.values()]
        origin = float(min(np.nanmin(t) for t in can_times))
        row.update(origin_unix_s=origin, signals=",".join(sorted(sigs)))
        parts.append(signals_to_long(str(drive), sigs, origin))
    return concat_long(parts), pd.DataFrame(logs, columns=list(DECODE_LOG_COLUMNS))


def _table_speed_hint(file: str, table: pd.DataFrame, mapped: bool) -> str:
    import difflib

    cols = [str(c) for c in table.columns]
    close = difflib.get_close_matches(SPEED, cols, n=3, cutoff=0.4)
    close += [c for c in cols if c not in close and any(h in c.lower() for h in _SPEED_HINTS)]
    where = ("decoded/columns.yml maps no column to it" if mapped else
             f"there is no decoded/columns.yml and {Path(file).name} has no column {SPEED!r}")
    return (f"{where} (columns of {file} that resemble it: "
            f"{', '.join(repr(c) for c in close[:5]) or 'none'}); add `signals: {{{SPEED}: "
            "{column: ...}}` to decoded/columns.yml")


def read_decoded_tables(decoded_files: LazyFiles, inventory: pd.DataFrame,
                        drives_meta: dict[str, Any], params: dict[str, Any] | None = None
                        ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Read the ``decoded/`` tables through ``columns.yml`` (column map, scale/offset, time
    origin) into long per-signal samples, like :func:`decode_recordings`.

    Per drive: a table that cannot be parsed, lacks its time column or the column mapped to
    ``vehicle_speed`` is ``excluded`` (the problem lists the close matches, e.g.
    ``'Velocty [km/h]'`` for ``'Velocity [km/h]'``); a missing or unusable column of any other
    signal drops that signal for that drive only (``partial``).
    """
    p = params_block(RecordingParams, params, "recordings")
    spec = decoded_files.extras.get("spec")
    parts, logs = [], []
    warned: set[str] = set()
    drives = inventory[inventory["source"] == "decoded"]
    for drive, file, known in _progress(list(zip(drives["drive"], drives["file"],
                                                 _problems(drives))), "decoded tables"):
        drive, file = str(drive), str(file)
        row = log_row(drive, "decoded", file)
        logs.append(row)
        if known:
            _exclude(row, known)
            continue
        start = (drives_meta.get(drive) or {}).get("start_unix_s")
        try:
            table = decoded_files.load(drive)
            row["n_frames"] = len(table)
            sigs, absolute, dropped, notes = read_columns(table, spec, file, start)
        except Exception as exc:  # one bad drive never stops the campaign
            log.debug("drive %s: %s", drive, exc, exc_info=True)
            _exclude(row, _error_text(exc, file))
            continue
        row["origin_absolute"] = absolute
        if spec.time.origin == "drive_start" and start is None:
            log.info("drive %s: columns.yml says origin: drive_start but drives.yml has no "
                     "`start` for it; its absolute time is unknown (IMU alignment is refused)",
                     drive)
        drop_signals(row, dropped)
        note_signals(row, notes, warned, "decoded", log)
        if len(table) == 0:
            _exclude(row, f"{file} has no rows.")
            continue
        if SPEED not in sigs:
            hint = dropped.get(SPEED) or _table_speed_hint(file, table, bool(spec.signals))
            row.update(speed_missing=True, speed_hint=hint)
            _exclude(row, f"{file}: {SPEED} cannot be read, so the drive cannot be used: {hint}"
                     if SPEED not in dropped else f"{hint} Without {SPEED} the drive cannot be "
                     "used.")
            continue
        sigs = _without_impossible_times(row, file, sigs, p.max_time_jump_s)
        t_all = np.concatenate([s[0] for s in sigs.values()])
        origin = float(np.nanmin(t_all))
        row.update(origin_unix_s=origin, signals=",".join(sorted(sigs)))
        parts.append(signals_to_long(drive, sigs, origin))
    return concat_long(parts), pd.DataFrame(logs, columns=list(DECODE_LOG_COLUMNS))


def _speed_missing_everywhere(rows: pd.DataFrame) -> SpeedSignalMissingError:
    hints = list(dict.fromkeys(str(h) for h in rows["speed_hint"].dropna()))
    files = ", ".join(Path(str(f)).name for f in rows["file"])
    return SpeedSignalMissingError(
        f"{SPEED} (vehicle speed, km/h), the signal every algorithm needs, is missing from "
        f"every drive of the campaign ({files}), so nothing can be ingested: "
        + " ".join(h.rstrip(".") + "." for h in hints)
        + " Then run again."
    )


def collect_decoded_signals(can_long: pd.DataFrame, can_log: pd.DataFrame,
                            table_long: pd.DataFrame, table_log: pd.DataFrame
                            ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """One long table ``drives_decoded`` and one decode log for all drives.

    Raises:
        SpeedSignalMissingError: no drive has ``vehicle_speed`` because no DBC/map entry/table
            provides it (the files searched and close matches are named).
        NoUsableDriveError: no drive is usable for other reasons (each drive and why).
    """
    logs = pd.concat([f for f in (can_log, table_log) if len(f)] or [can_log], ignore_index=True)
    usable = logs[logs["status"].isin(["ok", "partial"])]
    if usable.empty:
        speed = logs["speed_missing"].astype(bool)
        if len(logs) and speed.all():
            raise _speed_missing_everywhere(logs)
        raise NoUsableDriveError(
            f"None of the {len(logs)} drive(s) of the campaign can be used, so nothing can be "
            "ingested: " + group_reasons(logs.to_dict("records")).rstrip(".")
            + ". Fix or replace the files named above and run again."
        )
    return concat_long([can_long, table_long]), logs.reset_index(drop=True)


def _without_impossible_times(row: dict, file: str, sigs: dict, max_time_jump_s: float) -> dict:
    """``sigs`` without the samples far from the bulk of the drive (a clock reset, another
    day); counted in ``row`` and named as a problem of ``file`` (the drive is partial)."""
    sigs, n_bad, span = drop_impossible_times(sigs, max_time_jump_s)
    if n_bad:
        row["n_impossible_timestamps"] = n_bad
        add_problem(row, impossible_times_sentence(file, n_bad, span, max_time_jump_s), "partial")
    return sigs
