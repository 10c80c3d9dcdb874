"""Per-drive bookkeeping of the ingestion nodes: what could be used of each drive and why not
(no Kedro, no I/O).

Every drive ends with a status: ``ok`` (everything read), ``partial`` (decoded as far as
possible: a truncated file, a dropped signal, impossible timestamps, an unusable IMU export) or
``excluded`` (nothing usable: unreadable, no frames, no ``vehicle_speed``, no time). ``problem``
is one paragraph per issue naming the file and what is wrong (empty when ok).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from onroad.config.errors import one_paragraph
from onroad.signals.resample import plausible_time_span

STATUSES = ("ok", "partial", "excluded")

DECODE_LOG_COLUMNS = ("drive", "source", "file", "status", "n_frames", "n_expected_frames",
                      "truncated", "problem", "origin_unix_s", "origin_absolute", "signals",
                      "signals_dropped", "n_impossible_timestamps", "speed_missing",
                      "speed_hint", "signal_notes")
"""Columns of ``decode_log``: ``status`` ok|partial|excluded, ``problem`` the sentences,
``signals_dropped`` the canonical signals left out (``;``), ``speed_missing`` True when the drive
was excluded because no ``vehicle_speed`` is mapped/found (``speed_hint`` says where it was
searched, with close matches), ``signal_notes`` the sentences on how signals were decoded:
converted by the unit their DBC or column header names, a unit label that disagrees with the
map or is unknown, the codes a DBC value table leaves out."""


def log_row(drive: str, source: str, file: str, **kw: Any) -> dict[str, Any]:
    """A fresh ``decode_log`` row (status ok)."""
    row = dict.fromkeys(DECODE_LOG_COLUMNS)
    row.update({"drive": drive, "source": source, "file": file, "status": "ok",
                "truncated": False, "origin_absolute": True, "signals_dropped": "",
                "n_impossible_timestamps": 0, "speed_missing": False, "signal_notes": ""}, **kw)
    return row


def add_problem(row: dict[str, Any], text: str, status: str) -> None:
    """Add one problem paragraph to ``row`` and raise its status to ``status`` (never lowers:
    excluded > partial > ok)."""
    text = one_paragraph(text)
    row["problem"] = f"{row['problem']} {text}" if row.get("problem") else text
    if STATUSES.index(status) > STATUSES.index(str(row.get("status") or "ok")):
        row["status"] = status


def drop_signals(row: dict[str, Any], dropped: Mapping[str, str]) -> None:
    """Record signals left out of a drive (``partial``; ``vehicle_speed`` is handled by the
    caller, it excludes the drive)."""
    names = [n for n in dropped if n != "vehicle_speed"]
    if not names:
        return
    row["signals_dropped"] = ";".join(sorted({*filter(None, str(row["signals_dropped"] or "")
                                                      .split(";")), *names}))
    for name in names:
        add_problem(row, f"{name} is left out: {dropped[name]}", "partial")


def drop_impossible_times(
    signals: dict[str, tuple[np.ndarray, np.ndarray, str]], max_jump_s: float
) -> tuple[dict[str, tuple[np.ndarray, np.ndarray, str]], int, tuple[float, float]]:
    """Keep only the samples inside the bulk of the drive's timestamps
    (:func:`onroad.signals.resample.plausible_time_span` over every signal).

    Returns:
        (signals without the impossible samples, number of distinct impossible timestamps,
        i.e. frames or rows, the kept span in Unix s).
    """
    if not signals:
        return signals, 0, (float("nan"), float("nan"))
    lo, hi = plausible_time_span(np.concatenate([np.asarray(s[0], float)
                                                 for s in signals.values()]), max_jump_s)
    out, bad = {}, []
    for name, (t, v, src) in signals.items():
        t = np.asarray(t, dtype=float)
        keep = (t >= lo) & (t <= hi)
        if not keep.all():
            bad.append(t[~keep])
            out[name] = (t[keep], np.asarray(v)[keep], src)
        else:
            out[name] = (t, v, src)
    n_bad = int(np.unique(np.concatenate(bad)).size) if bad else 0
    return {k: s for k, s in out.items() if len(s[0])}, n_bad, (lo, hi)


def impossible_times_sentence(file: str, n_bad: int, span: tuple[float, float],
                              max_jump_s: float) -> str:
    """The problem sentence for dropped impossible timestamps."""
    import pandas as pd

    lo, hi = (pd.Timestamp(x, unit="s", tz="UTC").strftime("%Y-%m-%d %H:%M:%S") for x in span)
    return (f"{file} has {n_bad} sample(s) with impossible timestamps (more than "
            f"{max_jump_s:g} s away from the drive's bulk, {lo} to {hi} UTC, or not a number); "
            "they are dropped (ingestion.recordings.max_time_jump_s).")


def group_reasons(rows: list[Mapping[str, Any]]) -> str:
    """``"d01 (can/d01.blf), d02 (...): <reason>; d03 (...): <reason>"`` with drives of the same
    reason together."""
    by_reason: dict[str, list[str]] = {}
    for r in rows:
        name = f"{r['drive']} ({r['file']})"
        by_reason.setdefault(one_paragraph(r.get("problem") or "no reason recorded"),
                             []).append(name)
    return "; ".join(f"{', '.join(names)}: {reason}" for reason, names in by_reason.items())


def note_signals(row: dict[str, Any], notes: Mapping[str, str], warned: set[str], source: str,
               logger: Any) -> None:
    """Record the decoding sentences of a drive's signals in its ``signal_notes``; each one is
    logged once per campaign (``warned`` holds the ``source:signal`` keys already logged)."""
    for name, text in notes.items():
        row["signal_notes"] = f"{row['signal_notes']} {text}".strip()
        if f"{source}:{name}" not in warned:
            warned.add(f"{source}:{name}")
            logger.warning("%s", text)
