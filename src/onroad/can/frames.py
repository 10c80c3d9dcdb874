"""A columnar batch of CAN frames: the in-memory form of every recording.

One row per frame. Timestamps are absolute Unix epoch seconds on the *logger's* clock (not the
IMU's, not the computer's that converted the file). Frames keep the order of the file:
duplicated or non-monotonic timestamps are kept as they were logged; the ingestion step sorts,
de-duplicates and counts them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

CLASSIC_WIDTH = 8
"""Payload columns of a classic-CAN batch (bytes)."""
FD_WIDTH = 64
"""Payload columns of a batch that holds CAN FD frames (bytes)."""


def _empty(dtype: type | str, width: int | None = None) -> np.ndarray:
    return np.zeros((0, width) if width else 0, dtype=dtype)


@dataclass
class FrameBatch:
    """Frames as parallel numpy columns.

    Attributes:
        timestamp_s: float64, absolute Unix epoch seconds on the logger's clock.
        arbitration_id: uint32 identifier (11 or 29 bit, without the extended flag).
        is_extended_id: bool, True for 29-bit identifiers.
        dlc: uint8, payload length in *bytes* (0..8 classic, up to 64 for CAN FD).
        data: uint8 payload, shape (n, 8), or (n, 64) when the batch holds CAN FD frames;
            bytes beyond ``dlc`` are zero.
        channel: the bus channel (0-based) the frames were logged on. A recording with several
            channels is merged into one batch and carries its first channel here.
    """

    timestamp_s: np.ndarray = field(default_factory=lambda: _empty(np.float64))
    arbitration_id: np.ndarray = field(default_factory=lambda: _empty(np.uint32))
    is_extended_id: np.ndarray = field(default_factory=lambda: _empty(np.bool_))
    dlc: np.ndarray = field(default_factory=lambda: _empty(np.uint8))
    data: np.ndarray = field(default_factory=lambda: _empty(np.uint8, CLASSIC_WIDTH))
    channel: int = 0

    def __post_init__(self) -> None:
        self.timestamp_s = np.ascontiguousarray(self.timestamp_s, dtype=np.float64)
        self.arbitration_id = np.ascontiguousarray(self.arbitration_id, dtype=np.uint32)
        self.is_extended_id = np.ascontiguousarray(self.is_extended_id, dtype=np.bool_)
        self.dlc = np.ascontiguousarray(self.dlc, dtype=np.uint8)
        data = np.asarray(self.data, dtype=np.uint8)
        if data.size == 0:
            data = np.zeros((len(self.timestamp_s), CLASSIC_WIDTH), dtype=np.uint8)
        elif data.ndim != 2:
            data = data.reshape(len(self.timestamp_s), -1)
        if data.shape[1] < CLASSIC_WIDTH:
            data = np.pad(data, ((0, 0), (0, CLASSIC_WIDTH - data.shape[1])))
        self.data = np.ascontiguousarray(data)
        n = len(self.timestamp_s)
        for name in ("arbitration_id", "is_extended_id", "dlc"):
            if len(getattr(self, name)) != n:
                raise ValueError(
                    f"FrameBatch column {name} has {len(getattr(self, name))} rows, "
                    f"timestamp_s has {n}; all columns must have one row per frame."
                )
        if self.data.shape[0] != n:
            raise ValueError(f"FrameBatch data has {self.data.shape[0]} rows, expected {n}.")

    def __len__(self) -> int:
        return int(self.timestamp_s.shape[0])

    @property
    def width(self) -> int:
        """Payload columns of ``data`` (8 classic, 64 with CAN FD frames)."""
        return int(self.data.shape[1])

    @classmethod
    def concat(cls, batches: Sequence[FrameBatch]) -> FrameBatch:
        """Concatenate batches in the given order (payload widened to the widest batch)."""
        batches = [b for b in batches]
        if not batches:
            return cls()
        width = max(b.width for b in batches)
        data = [
            b.data if b.width == width else np.pad(b.data, ((0, 0), (0, width - b.width)))
            for b in batches
        ]
        return cls(
            timestamp_s=np.concatenate([b.timestamp_s for b in batches]),
            arbitration_id=np.concatenate([b.arbitration_id for b in batches]),
            is_extended_id=np.concatenate([b.is_extended_id for b in batches]),
            dlc=np.concatenate([b.dlc for b in batches]),
            data=np.concatenate(data, axis=0),
            channel=batches[0].channel,
        )

    def take(self, index: np.ndarray) -> FrameBatch:
        """The frames selected by an integer index or boolean mask, in that order."""
        return FrameBatch(
            timestamp_s=self.timestamp_s[index],
            arbitration_id=self.arbitration_id[index],
            is_extended_id=self.is_extended_id[index],
            dlc=self.dlc[index],
            data=self.data[index],
            channel=self.channel,
        )

    def sorted_by_time(self) -> FrameBatch:
        """A copy sorted by timestamp (stable: frames with equal timestamps keep file order)."""
        return self.take(np.argsort(self.timestamp_s, kind="stable"))

    def payload_bytes(self, row: int) -> bytes:
        """The payload of one frame as ``bytes`` of length ``dlc`` (for tests and debugging)."""
        return bytes(self.data[row, : int(self.dlc[row])])
