"""Bit layout of a DBC signal as an 8-byte window: the core of the vectorised codec.

A signal of at most 57 bits (any signal that spans at most 8 bytes) lies inside one window of
8 consecutive payload bytes. The window is read as one 64-bit integer, little-endian for Intel
(``@1``) signals and big-endian for Motorola (``@0``) signals, so that extracting the raw value
of every frame is one shift and one mask over a numpy ``uint64`` column.

Bit numbering follows the DBC convention that cantools uses: ``start`` is the bit index
``byte * 8 + bit_in_byte`` of the least significant bit for Intel signals and of the most
significant bit for Motorola signals.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onroad.can.errors import DbcError

_ALL_ONES = np.uint64(0xFFFF_FFFF_FFFF_FFFF)


@dataclass(frozen=True)
class SignalLayout:
    """Where a signal's raw bits live in the payload.

    Attributes:
        name: ``"Message.Signal"``.
        window_byte: index of the first payload byte of the 8-byte window.
        shift: right shift (bits) of the window integer that aligns the signal's LSB to bit 0.
        length: signal length in bits.
        big_endian: True for Motorola byte order (window read big-endian).
        is_signed: two's complement raw value.
        is_float: IEEE-754 float32/float64 raw value.
        end_byte: one past the last payload byte the signal occupies (minimum frame length).
    """

    name: str
    window_byte: int
    shift: int
    length: int
    big_endian: bool
    is_signed: bool
    is_float: bool
    end_byte: int

    @property
    def mask(self) -> np.uint64:
        if self.length >= 64:
            return _ALL_ONES
        return np.uint64((1 << self.length) - 1)


def signal_layout(message_name: str, signal) -> SignalLayout:  # signal: cantools Signal
    """The window layout of a cantools signal; ``DbcError`` if it spans more than 8 bytes."""
    name = f"{message_name}.{signal.name}"
    start, length = int(signal.start), int(signal.length)
    big_endian = signal.byte_order == "big_endian"
    if big_endian:
        first = (start // 8) * 8 + (7 - start % 8)  # MSB-first linear index of the MSB
        window_byte = first // 8
        last = first + length - 1
        shift = 64 - (first - 8 * window_byte + length)
        end_byte = last // 8 + 1
    else:
        window_byte = start // 8
        shift = start - 8 * window_byte
        end_byte = (start + length - 1) // 8 + 1
    if shift < 0 or shift + length > 64 or length < 1:
        raise DbcError(
            f"Signal {name} (start bit {start}, {length} bits, {signal.byte_order}) spans more "
            "than 8 payload bytes, which the vectorised codec does not support; split the "
            "signal in the DBC or decode this message with cantools."
        )
    return SignalLayout(
        name=name,
        window_byte=window_byte,
        shift=shift,
        length=length,
        big_endian=big_endian,
        is_signed=bool(signal.is_signed),
        is_float=bool(getattr(signal, "is_float", False)),
        end_byte=end_byte,
    )


def _window(data: np.ndarray, window_byte: int) -> np.ndarray:
    """Bytes ``window_byte .. window_byte+7`` of every row as a contiguous (n, 8) uint8 array."""
    stop = window_byte + 8
    if data.shape[1] < stop:
        data = np.pad(data, ((0, 0), (0, stop - data.shape[1])))
    return np.ascontiguousarray(data[:, window_byte:stop])


def extract_raw(data: np.ndarray, layout: SignalLayout) -> np.ndarray:
    """Raw unsigned bits of the signal for every row of ``data`` (uint64)."""
    window = _window(data, layout.window_byte)
    word = window.view(">u8" if layout.big_endian else "<u8").reshape(-1).astype(np.uint64)
    return (word >> np.uint64(layout.shift)) & layout.mask


def raw_to_number(raw: np.ndarray, layout: SignalLayout) -> np.ndarray:
    """Raw bits -> the signal's raw number (int64 or float64 for IEEE float signals)."""
    if layout.is_float:
        if layout.length == 32:
            return raw.astype(np.uint32).view(np.float32).astype(np.float64)
        return raw.view(np.float64).copy()
    if layout.length >= 64:
        return raw.view(np.int64).copy() if layout.is_signed else raw
    value = raw.astype(np.int64)
    if layout.is_signed:
        half = np.int64(1 << (layout.length - 1))
        value = np.where(value >= half, value - np.int64(1 << layout.length), value)
    return value


def number_to_raw(number: np.ndarray, layout: SignalLayout) -> np.ndarray:
    """The inverse of :func:`raw_to_number`: raw numbers -> unsigned bits (uint64)."""
    if layout.is_float:
        if layout.length == 32:
            return number.astype(np.float32).view(np.uint32).astype(np.uint64)
        return np.asarray(number, dtype=np.float64).view(np.uint64)
    value = np.asarray(number).astype(np.int64)
    return value.view(np.uint64) & layout.mask


def insert_raw(data: np.ndarray, raw: np.ndarray, layout: SignalLayout) -> None:
    """OR the signal's raw bits into ``data`` (n, width) in place."""
    word = (raw.astype(np.uint64) & layout.mask) << np.uint64(layout.shift)
    window = word.astype(">u8" if layout.big_endian else "<u8").view(np.uint8).reshape(-1, 8)
    stop = min(layout.window_byte + 8, data.shape[1])
    data[:, layout.window_byte : stop] |= window[:, : stop - layout.window_byte]
