"""Vectorised encoder: physical signal values -> CAN frames of one DBC message.

Used to write synthetic recordings (the sample campaign, tests, the ingestion benchmark). The
packing is numpy bit arithmetic from the DBC layout (Intel/Motorola byte order, signed, IEEE
float, scale/offset); cantools stays the DBC parser and is the reference the tests compare
against. Multiplexed messages are not supported.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping

import cantools
import numpy as np

from onroad.can.errors import EncodeError
from onroad.can.frames import CLASSIC_WIDTH, FD_WIDTH, FrameBatch
from onroad.can.layout import insert_raw, number_to_raw, signal_layout


def _message(db: cantools.database.Database, message: str):
    try:
        return db.get_message_by_name(message)
    except KeyError:
        names = [m.name for m in db.messages]
        close = difflib.get_close_matches(message, names, n=3)
        raise EncodeError(
            f"Message {message!r} is not in the DBC; close matches: {close or 'none'}. "
            "Use a message name defined by a BO_ line of the DBC."
        ) from None


def _enum_raw(full: str, signal, values: np.ndarray) -> np.ndarray:
    """VAL_ names (strings) -> raw integers."""
    by_name = {str(name): int(raw) for raw, name in (signal.choices or {}).items()}
    names = values.astype(str)
    uniq, inverse = np.unique(names, return_inverse=True)
    raw_uniq = np.empty(len(uniq), dtype=np.int64)
    for i, name in enumerate(uniq):
        if name not in by_name:
            close = difflib.get_close_matches(name, list(by_name), n=3)
            raise EncodeError(
                f"{full}: {name!r} is not a value name of the signal's VAL_ table "
                f"({sorted(by_name)}); close matches: {close or 'none'}. Pass one of the DBC "
                "value names or the raw integer."
            )
        raw_uniq[i] = by_name[name]
    return raw_uniq[inverse.reshape(-1)]


def _physical_to_number(full: str, signal, values: np.ndarray) -> np.ndarray:
    """Physical values -> raw numbers (scale/offset, rounding), with the range checks."""
    phys = values.astype(np.float64)
    if not np.all(np.isfinite(phys)):
        bad = int(np.flatnonzero(~np.isfinite(phys))[0])
        raise EncodeError(f"{full}: value at index {bad} is {phys[bad]}; CAN cannot carry NaN/inf.")
    tol = 1e-9 * max(1.0, float(np.max(np.abs(phys))) if phys.size else 1.0)
    for bound, bad_mask, word in (
        (signal.minimum, lambda b: phys < b - tol, "below the minimum"),
        (signal.maximum, lambda b: phys > b + tol, "above the maximum"),
    ):
        if bound is not None and np.any(bad_mask(bound)):
            i = int(np.flatnonzero(bad_mask(bound))[0])
            raise EncodeError(
                f"{full}: physical value {phys[i]!r} at index {i} is {word} {bound} "
                f"{signal.unit or ''} of the DBC signal range [{signal.minimum}, "
                f"{signal.maximum}]; clip the input or widen the range in the DBC."
            )
    if getattr(signal, "is_float", False):
        return (phys - float(signal.offset)) / float(signal.scale)
    return np.round((phys - float(signal.offset)) / float(signal.scale)).astype(np.int64)


def _check_raw_fits(full: str, signal, number: np.ndarray) -> None:
    if getattr(signal, "is_float", False):
        return
    length = int(signal.length)
    lo, hi = (-(1 << (length - 1)), (1 << (length - 1)) - 1) if signal.is_signed else (0, (1 << length) - 1)
    bad = (number < lo) | (number > hi)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        phys_lo = lo * signal.scale + signal.offset
        phys_hi = hi * signal.scale + signal.offset
        raise EncodeError(
            f"{full}: value at index {i} needs raw {int(number[i])}, outside the {length}-bit "
            f"{'signed' if signal.is_signed else 'unsigned'} range [{lo}, {hi}] (physical "
            f"[{min(phys_lo, phys_hi)}, {max(phys_lo, phys_hi)}] {signal.unit or ''}); clip "
            "the input or change the signal's length/scale in the DBC."
        )


def encode_signals(
    db: cantools.database.Database,
    message: str,
    signals: Mapping[str, np.ndarray],
    timestamp_s: np.ndarray,
) -> FrameBatch:
    """Encode one message for every timestamp.

    Args:
        db: the DBC database (cantools).
        message: message name (BO_).
        signals: signal name -> values, one per timestamp (scalars broadcast). Numeric values are
            physical (DBC units; the DBC scale/offset is applied). Enumeration signals (with a
            VAL_ table) also accept the value names as a string array, and integer arrays are
            then taken as raw values. Signals left out are sent as their DBC initial value
            (``GenSigStartValue``) or raw 0.
        timestamp_s: absolute Unix epoch seconds (logger clock), one per frame.

    Returns:
        A :class:`FrameBatch` with one frame per timestamp (payload width 8, or 64 when the
        message is longer than 8 bytes).

    Raises:
        EncodeError: unknown message or signal, a physical value outside the signal's DBC range
            or its raw bit range, an unknown value name, or a multiplexed message.
    """
    msg = _message(db, message)
    if msg.is_multiplexed():
        raise EncodeError(f"Message {message} is multiplexed; encode_signals does not support it.")
    t = np.asarray(timestamp_s, dtype=np.float64).reshape(-1)
    n = len(t)
    by_name = {s.name: s for s in msg.signals}
    unknown = [k for k in signals if k not in by_name]
    if unknown:
        close = difflib.get_close_matches(unknown[0], list(by_name), n=3)
        raise EncodeError(
            f"{message}.{unknown[0]} is not a signal of message {message} (signals: "
            f"{sorted(by_name)}); close matches: {close or 'none'}."
        )
    width = CLASSIC_WIDTH if msg.length <= CLASSIC_WIDTH else FD_WIDTH
    data = np.zeros((n, width), dtype=np.uint8)
    for sig in msg.signals:
        full = f"{message}.{sig.name}"
        if sig.name in signals:
            values = np.asarray(signals[sig.name])
            if values.ndim == 0:
                values = np.full(n, values[()])
            values = values.reshape(-1)
            if len(values) != n:
                raise EncodeError(
                    f"{full}: {len(values)} values for {n} timestamps; give one value per frame."
                )
            if values.dtype.kind in "USO":
                number = _enum_raw(full, sig, values)
            elif sig.choices and values.dtype.kind in "iub":
                number = values.astype(np.int64)
            else:
                number = _physical_to_number(full, sig, values)
        else:
            initial = getattr(sig, "raw_initial", None)
            number = np.full(n, int(initial) if isinstance(initial, (int, np.integer)) else 0,
                             dtype=np.float64 if getattr(sig, "is_float", False) else np.int64)
        _check_raw_fits(full, sig, number)
        layout = signal_layout(message, sig)
        insert_raw(data, number_to_raw(number, layout), layout)
    return FrameBatch(
        timestamp_s=t,
        arbitration_id=np.full(n, msg.frame_id, dtype=np.uint32),
        is_extended_id=np.full(n, bool(msg.is_extended_frame), dtype=bool),
        dlc=np.full(n, msg.length, dtype=np.uint8),
        data=data,
    )
