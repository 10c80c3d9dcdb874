"""Kedro dataset for one CAN recording: file + DBC(s) + signal map -> decoded signals.

Read-only. Use it directly or inside ``partitions.PartitionedDataset`` for a campaign's can/
folder (``filepath`` is given per partition; nest the DBC as ``dbc: {filepath: ...}`` so that
Kedro makes it absolute)::

    can_recordings:
      type: partitions.PartitionedDataset
      path: ${runtime_params:raw_dir}/can
      filename_suffix: .blf
      dataset:
        type: onroad.datasets.can_recording.CanRecordingDataset
        dbc: {filepath: ${runtime_params:raw_dir}/can/vehicle.dbc}
        signal_map: {filepath: ${runtime_params:raw_dir}/can/signal_map.yml}
      metadata: {kedro-viz: {layer: raw}}

Loading returns a :class:`DecodedRecording`; a truncated or corrupt file is *not* an error
(``truncated``/``problem`` say what happened), while an unreadable or frameless file, a bad
DBC or a bad signal map raise the ``onroad.can.errors`` types (Kedro wraps them in a
``DatasetError`` whose ``__cause__`` is the original error).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from kedro.io import AbstractDataset, DatasetError
from kedro.io.core import get_protocol_and_path
from kedro_datasets._typing import TablePreview

from onroad.can.dbc import load_dbcs
from onroad.can.decode import DecodedSignal, VectorDecoder
from onroad.can.errors import RecordingError
from onroad.can.io import read_recording
from onroad.can.signal_map import SignalRef, resolve_signal_map, with_dbc_units
from onroad.schema import CAN_SIGNALS


@dataclass
class DecodedRecording:
    """One decoded CAN recording.

    Attributes:
        path: the recording file.
        signals: canonical name -> :class:`DecodedSignal` (absolute Unix seconds, canonical
            units); signals the DBC/map resolve but whose message never occurs are empty.
        n_frames: CAN data frames read.
        n_expected: frames the file's header announces (BLF, MF4) or None.
        truncated: the file ended early / is corrupt (``signals`` hold the readable part).
        problem: the sentence describing the damage, or None.
        start_time_s: time of the first frame in the file (Unix s, logger clock), None if empty.
        dropped: canonical name -> why its signal_map.yml entry was dropped (only with
            ``on_bad_map_entry="drop"``; the one-paragraph :class:`SignalMapError` text).
        signal_notes: canonical name -> the sentences on how it was decoded: its DBC unit
            (converted by it, in disagreement with the map's scale, or unknown;
            :func:`with_dbc_units`) and the samples its value table leaves out
            (:attr:`VectorDecoder.notes`).
    """

    path: str
    signals: dict[str, DecodedSignal]
    n_frames: int
    n_expected: int | None
    truncated: bool
    problem: str | None
    start_time_s: float | None
    dropped: dict[str, str] = field(default_factory=dict)
    signal_notes: dict[str, str] = field(default_factory=dict)


def _filepaths(spec: Any, what: str) -> list[str]:
    if spec is None:
        return []
    items = spec if isinstance(spec, (list, tuple)) else [spec]
    out = []
    for item in items:
        if isinstance(item, str):
            out.append(item)
        elif isinstance(item, dict) and "filepath" in item:
            out.append(str(item["filepath"]))
        else:
            raise DatasetError(
                f"CanRecordingDataset: {what} must be {{filepath: ...}} (or a list of them), got "
                f"{item!r}; nest the path under 'filepath' so Kedro resolves it."
            )
    return out


def _local(path: str) -> Path:
    protocol, local = get_protocol_and_path(path)
    if protocol != "file":
        raise RecordingError(f"Recording {path}: only local files are supported, not {protocol}://.")
    return Path(local)


class CanRecordingDataset(AbstractDataset[None, DecodedRecording]):
    """A CAN recording (``.blf .asc .log .trc .mf4``) decoded with its DBC(s) and signal map."""

    def __init__(
        self,
        filepath: str,
        dbc: list[dict] | dict,
        signal_map: dict | None = None,
        wanted: list[str] | None = None,
        metadata: dict | None = None,
        on_bad_map_entry: str = "raise",
    ) -> None:
        """
        Args:
            filepath: the recording (local file).
            dbc: ``{filepath: ...}`` or a list of them (searched in order).
            signal_map: ``{filepath: ...}`` of ``signal_map.yml``; a file that does not exist
                means "no map" (canonical names are DBC signal names).
            wanted: canonical names to decode; default: every name of the map plus the
                canonical CAN signals of the raw-data contract found in the DBC.
            metadata: free-form (kedro-viz layer etc.), ignored by the dataset.
            on_bad_map_entry: ``raise`` (a :class:`SignalMapError` for a map entry that no DBC
                has) or ``drop`` (leave that canonical signal out and say why in
                ``DecodedRecording.dropped``; the ingestion pipeline uses this).
        """
        if on_bad_map_entry not in ("raise", "drop"):
            raise DatasetError(
                f"CanRecordingDataset: on_bad_map_entry must be 'raise' or 'drop', got "
                f"{on_bad_map_entry!r}."
            )
        self._on_bad = on_bad_map_entry
        self._filepath = str(filepath)
        self._dbc_paths = _filepaths(dbc, "dbc")
        map_paths = _filepaths(signal_map, "signal_map")
        self._map_path = map_paths[0] if map_paths else None
        self._wanted = list(wanted) if wanted else None
        self.metadata = metadata

    def _refs(self, dbs) -> tuple[dict[str, SignalRef], dict[str, str]]:
        map_path = Path(self._map_path) if self._map_path else None
        strict = self._on_bad == "raise"
        if self._wanted is not None:
            return resolve_signal_map(map_path, dbs, self._wanted, strict)
        refs, dropped = resolve_signal_map(map_path, dbs, [], strict)
        more, more_dropped = resolve_signal_map(map_path, dbs, CAN_SIGNALS, strict)
        for name, ref in more.items():
            refs.setdefault(name, ref)
        return refs, {**dropped, **more_dropped}

    def load(self) -> DecodedRecording:
        path = _local(self._filepath)
        dbs = load_dbcs(self._dbc_paths)
        refs, dropped = self._refs(dbs)
        refs, signal_notes = with_dbc_units(refs, dbs)
        decoder = VectorDecoder(dbs, refs)
        for name, text in decoder.notes.items():  # after the unit's sentence, if any
            signal_notes[name] = f"{signal_notes.get(name, '')} {text}".strip()
        read = read_recording(path)
        t = read.frames.timestamp_s
        return DecodedRecording(
            path=str(path),
            signals=decoder.decode(read.frames),
            n_frames=len(read.frames),
            n_expected=read.n_expected,
            truncated=read.truncated,
            problem=read.problem,
            start_time_s=float(t[0]) if len(t) else None,
            dropped=dropped,
            signal_notes=signal_notes,
        )

    def save(self, data: None) -> None:
        raise DatasetError(
            f"CanRecordingDataset {self._filepath} is read-only: raw recordings are never written "
            "by the pipelines."
        )

    def _exists(self) -> bool:
        try:
            return _local(self._filepath).is_file()
        except RecordingError:
            return False

    def _describe(self) -> dict[str, Any]:
        return {
            "filepath": self._filepath,
            "dbc": self._dbc_paths,
            "signal_map": self._map_path,
            "wanted": self._wanted,
        }

    def preview(self) -> TablePreview:
        """kedro-viz: one row per decoded signal (source, unit, samples, median rate)."""
        rec = self.load()
        rows: list[list[Any]] = []
        for name, sig in rec.signals.items():
            dt = np.diff(np.sort(sig.time_s))
            rate = float(1.0 / np.median(dt)) if len(dt) and np.median(dt) > 0 else None
            rows.append([name, sig.source, sig.unit, len(sig), None if rate is None else round(rate, 2)])
        rows.append(["(all frames)", Path(rec.path).name, "", rec.n_frames,
                     "truncated" if rec.truncated else "complete"])
        return TablePreview({
            "columns": ["signal", "source", "unit", "samples", "rate_hz"],
            "index": list(range(len(rows))),
            "data": rows,
        })

