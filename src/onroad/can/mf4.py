"""ASAM MDF4 CAN bus logging (``.mf4``) through asammdf.

Layout as Vector and CSS Electronics loggers write it: one channel group flagged as bus event
(``FLAG_CG_BUS_EVENT``) whose acquisition source is a CAN bus (``SOURCE_BUS``/``BUS_TYPE_CAN``),
with the structure channel ``CAN_DataFrame`` and its members ``.BusChannel`` (1-based),
``.ID`` (bit 31 set for 29-bit IDs), ``.IDE``, ``.DLC`` (DLC code), ``.DataLength`` (bytes),
``.DataBytes``, ``.Dir``, ``.EDL``, ``.BRS``, ``.ESI``. The master channel holds seconds since
the header's start time, so absolute time = ``header.start_time`` + master time.

Two ways back: :func:`read_mf4` returns the raw frames (then :class:`VectorDecoder`), and
:func:`decode_bus_logging` uses asammdf's own vectorised ``extract_bus_logging`` with the DBC.
"""

from __future__ import annotations

import gc
from contextlib import contextmanager
import logging
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from asammdf import MDF, Signal, Source
from asammdf.blocks.v4_constants import BUS_TYPE_CAN, FLAG_CG_BUS_EVENT, SOURCE_BUS
from can.util import len2dlc

from onroad.can.decode import DecodedSignal, physical_values, value_plan
from onroad.can.errors import RecordingError
from onroad.can.frames import CLASSIC_WIDTH, FD_WIDTH, FrameBatch
from onroad.can.signal_map import SIGNAL_UNITS, SignalRef, check_ref

_EXT_FLAG = np.uint32(0x8000_0000)
_P = "CAN_DataFrame."
CHUNK_RECORDS = 1 << 16
"""Records per asammdf read when a group cannot be read in one go (a damaged data block):
only the chunks from the one that holds the damage onwards are lost."""


@contextmanager
def _quiet():
    """Silence asammdf's own error logging; its failures become this module's messages."""
    log = logging.getLogger("asammdf")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        log.setLevel(level)


def _dtype(width: int) -> np.dtype:
    return np.dtype([
        (_P + "BusChannel", "<u1"), (_P + "ID", "<u4"), (_P + "IDE", "<u1"), (_P + "DLC", "<u1"),
        (_P + "DataLength", "<u1"), (_P + "DataBytes", f"({width},)u1"), (_P + "Dir", "<u1"),
        (_P + "EDL", "<u1"), (_P + "BRS", "<u1"), (_P + "ESI", "<u1"),
    ])


def write_mf4(path: Path, frames: FrameBatch, compression: int = 2) -> None:
    """Write a CAN bus logging MF4 (version 4.10; ``compression`` 0 none, 1 deflate, 2 transposed)."""
    n = len(frames)
    start_s = float(np.floor(frames.timestamp_s.min() * 1e6) / 1e6) if n else 0.0
    fd = frames.dlc > CLASSIC_WIDTH
    rec = np.zeros(n, dtype=_dtype(FD_WIDTH if fd.any() else CLASSIC_WIDTH))
    rec[_P + "BusChannel"] = frames.channel + 1
    rec[_P + "ID"] = frames.arbitration_id | np.where(frames.is_extended_id, _EXT_FLAG, 0).astype(np.uint32)
    rec[_P + "IDE"] = frames.is_extended_id
    codes = np.array([len2dlc(i) for i in range(65)], dtype=np.uint8)
    rec[_P + "DLC"] = codes[frames.dlc]
    rec[_P + "DataLength"] = frames.dlc
    rec[_P + "DataBytes"] = frames.data[:, : rec.dtype[_P + "DataBytes"].shape[0]]
    rec[_P + "EDL"] = fd
    rec[_P + "BRS"] = fd
    mdf = MDF(version="4.10")
    try:
        mdf.header.start_time = datetime.fromtimestamp(start_s, timezone.utc)
        source = Source(name="CAN1", path="CAN1", comment="CAN bus", source_type=SOURCE_BUS, bus_type=BUS_TYPE_CAN)
        mdf.append(
            Signal(name="CAN_DataFrame", samples=rec, timestamps=frames.timestamp_s - start_s, source=source),
            acq_name="CAN1", comment="CAN bus logging (onroad)",
        )
        mdf.save(str(path), overwrite=True, compression=compression)
    finally:
        mdf.close()


@dataclass
class Mf4Read:
    frames: FrameBatch
    n_expected: int | None
    problem: str | None


def _open(path: Path) -> MDF:
    """Open read-only; a file asammdf cannot open becomes a RecordingError naming it."""
    reason = None
    hook = sys.unraisablehook
    sys.unraisablehook = lambda _unraisable: None  # asammdf's __del__ fails on half-built objects
    try:
        try:
            with _quiet():
                return MDF(str(path), process_bus_logging=False)
        except Exception as exc:  # asammdf raises ValueError/OSError/struct.error/... here
            reason = f"{type(exc).__name__}: {exc}"
        gc.collect()
    finally:
        sys.unraisablehook = hook
    size = path.stat().st_size if path.exists() else 0
    hint = " (a block points beyond the end of the file: it is truncated)" if "out of range" in reason else ""
    raise RecordingError(
        f"Recording {path} ({size} bytes) cannot be opened as MDF4 by asammdf ({reason}){hint}. "
        "The file is not an MF4 or is truncated/corrupt in its block structure, so no frame can be "
        "recovered from it; re-copy it from the logger or let the logger's tool finalise it."
    )


def _frame_groups(mdf: MDF) -> list[int]:
    out = []
    for idx, grp in enumerate(mdf.groups):
        names = {ch.name for ch in grp.channels}
        if grp.channel_group.flags & FLAG_CG_BUS_EVENT and "CAN_DataFrame" in names:
            out.append(idx)
    return out


def _data_bytes(col: np.ndarray, length: np.ndarray) -> np.ndarray:
    if col.ndim == 2 and col.dtype == np.uint8:
        data = col
    else:  # variable-length (VLSD) byte arrays: one bytes object per frame
        rows = [bytes(v)[:64] for v in col]
        width = CLASSIC_WIDTH if not rows or max(map(len, rows)) <= CLASSIC_WIDTH else FD_WIDTH
        data = np.frombuffer(b"".join(r.ljust(width, b"\0") for r in rows), np.uint8).reshape(len(rows), width)
    fd = data.shape[1] > CLASSIC_WIDTH and len(length) and int(length.max()) > CLASSIC_WIDTH
    width = FD_WIDTH if fd else CLASSIC_WIDTH
    data = np.ascontiguousarray(data[:, :width]) if data.shape[1] >= width else np.pad(
        data, ((0, 0), (0, width - data.shape[1])))
    short = length < width
    if short.any():  # bytes beyond the payload length are zero in a FrameBatch
        data[short] = np.where(np.arange(width) < length[short, None], data[short], 0)
    return data


def _read_group(mdf: MDF, idx: int, cycles: int, chunk: int) -> tuple[Signal | None, str | None]:
    """The CAN_DataFrame records of one group: in one read, or, if that fails on a damaged
    data block, chunk by chunk up to the first chunk that cannot be read."""
    try:
        with _quiet():
            return mdf.get("CAN_DataFrame", idx, raw=True), None
    except Exception:  # zlib/isal/struct errors of a damaged data block: salvage what reads
        pass
    samples, times, problem = [], [], None
    for offset in range(0, max(cycles, 1), chunk):
        try:
            with _quiet():
                part = mdf.get("CAN_DataFrame", idx, raw=True, record_offset=offset, record_count=chunk)
        except Exception as exc:
            problem = (
                f"the data of channel group {idx} cannot be read from record {offset} on "
                f"({type(exc).__name__}: {exc})"
            )
            break
        samples.append(part.samples)
        times.append(np.asarray(part.timestamps, dtype=np.float64))
        if len(part.samples) < chunk:
            break
    if not samples:
        return None, problem
    return Signal(np.concatenate(samples), np.concatenate(times), name="CAN_DataFrame"), problem


def read_mf4(path: Path, chunk_records: int = CHUNK_RECORDS) -> Mf4Read:
    """Raw CAN data frames of every CAN_DataFrame group (read-only), in time order per group."""
    mdf = _open(path)
    try:
        start_s = mdf.header.start_time.timestamp()
        batches, expected, problem = [], 0, None
        groups = _frame_groups(mdf)
        if not groups:
            problem = "the file has no CAN bus logging channel group (CAN_DataFrame)"
        for idx in groups:
            expected += int(mdf.groups[idx].channel_group.cycles_nr)
            sig, problem_here = _read_group(mdf, idx, int(mdf.groups[idx].channel_group.cycles_nr), chunk_records)
            problem = problem or problem_here
            if sig is None:
                continue
            s = sig.samples
            length = s[_P + "DataLength"].astype(np.uint8) if _P + "DataLength" in s.dtype.names else s[_P + "DLC"]
            ident = s[_P + "ID"].astype(np.uint32)
            ext = (ident & _EXT_FLAG) != 0
            if _P + "IDE" in s.dtype.names:
                ext |= s[_P + "IDE"].astype(bool)
            chan = int(s[_P + "BusChannel"][0]) - 1 if _P + "BusChannel" in s.dtype.names and len(s) else 0
            batches.append(FrameBatch(
                timestamp_s=start_s + np.asarray(sig.timestamps, dtype=np.float64),
                arbitration_id=ident & np.uint32(0x1FFF_FFFF),
                is_extended_id=ext,
                dlc=length,
                data=_data_bytes(s[_P + "DataBytes"], length),
                channel=max(chan, 0),
            ))
        frames = FrameBatch.concat(batches)
        if len(batches) > 1:
            frames = frames.sorted_by_time()
        if problem is None and len(frames) < expected:
            problem = f"the channel groups announce {expected} frames but only {len(frames)} are in the file"
        return Mf4Read(frames, expected if groups else None, problem)
    finally:
        mdf.close()


def decode_bus_logging(
    path: Path,
    dbc_paths: Sequence[Path | str],
    dbs: Sequence,
    refs: Mapping[str, SignalRef],
) -> dict[str, DecodedSignal]:
    """Decode the mapped signals with asammdf's vectorised ``extract_bus_logging``.

    Same output as ``VectorDecoder(dbs, refs).decode(read_mf4(path).frames)`` (tested): absolute
    Unix seconds, canonical units, enumerations as canonical names. ``dbs`` are the cantools
    databases of ``dbc_paths`` (for the value tables and the map checks).
    """
    mdf = _open(path)
    try:
        start_s = mdf.header.start_time.timestamp()
        with _quiet():
            out = mdf.extract_bus_logging({"CAN": [(str(p), 0) for p in dbc_paths]})
    finally:
        mdf.close()
    try:
        result: dict[str, DecodedSignal] = {}
        for canonical, ref in refs.items():
            _msg, sig = check_ref(ref, dbs, canonical, f"decode_bus_logging({path})")
            unit = SIGNAL_UNITS.get(canonical, sig.unit or "")
            group = next((i for i, g in enumerate(out.groups)
                          if f"message {ref.message} " in (g.channel_group.comment or "")
                          and any(c.name == ref.signal for c in g.channels)), None)
            if group is None:  # message not in the recording
                result[canonical] = DecodedSignal(np.zeros(0), np.zeros(0), unit, ref.source)
                continue
            s = out.get(ref.signal, group, raw=True)
            t = start_s + np.asarray(s.timestamps, dtype=np.float64)
            table, codes, _sentence = value_plan(canonical, sig, ref)
            raw = np.asarray(s.samples)
            if table is not None:
                uniq, inverse = np.unique(raw.astype(np.int64), return_inverse=True)
                names = np.empty(len(uniq), dtype=object)
                names[:] = [table.get(int(u)) for u in uniq]
                values = names[inverse.reshape(-1)]
            else:
                values = physical_values(raw, float(sig.scale), float(sig.offset), ref, codes)
            result[canonical] = DecodedSignal(t, values, unit, ref.source)
        return result
    finally:
        out.close()
