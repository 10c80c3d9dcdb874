"""Vectorised decoder: frames -> physical signals in canonical units, per message ID.

For every mapped message the frames with its identifier are selected with one boolean mask;
every signal is then one 64-bit window shift/mask over all of those frames (see ``layout``),
the DBC scale/offset and the map's scale/offset — never a Python call per frame. Enumerations
(VAL_ tables, or the map's ``values``) are looked up once per distinct raw value. cantools
parses the DBC and is the reference the tests compare with (``db.decode_message``).

A value table (VAL_) names the values of the canonical enumerations; for the numeric
canonical signals it only marks codes (``4095 "SNA"`` becomes NaN, a gear signal's ``"Gang_1"``
gear 1; :mod:`onroad.can.value_tables`), and :attr:`VectorDecoder.notes` says which samples that
leaves out.

Frames too short for a signal (DLC smaller than the signal's last byte) are skipped for that
signal, as cantools refuses to decode them. Multiplexed signals are decoded from the frames
whose multiplexer value selects them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import cantools
import numpy as np

from onroad.can.frames import FrameBatch
from onroad.can.layout import SignalLayout, extract_raw, raw_to_number, signal_layout
from onroad.can.signal_map import SIGNAL_UNITS, SignalRef, check_ref
from onroad.can.value_tables import codes_sentence, is_numeric_canonical, numeric_codes


@dataclass
class DecodedSignal:
    """One decoded signal.

    Attributes:
        time_s: float64 absolute Unix seconds (logger clock), one per frame carrying the signal,
            in frame order (duplicates / non-monotonic times kept).
        values: float64 physical values in canonical units (DBC scale/offset, then the map's
            scale/offset); for enumerations an object array of canonical names (None for a raw
            value that has no name).
        unit: the canonical unit (raw-data contract) or, for other names, the DBC unit.
        source: ``"Message.Signal"``.
    """

    time_s: np.ndarray
    values: np.ndarray
    unit: str
    source: str

    @property
    def is_enum(self) -> bool:
        return self.values.dtype == object

    def __len__(self) -> int:
        return int(self.time_s.shape[0])


@dataclass
class _Plan:
    canonical: str
    ref: SignalRef
    layout: SignalLayout
    scale: float
    offset: float
    names: dict[int, str | None] | None  # raw value -> canonical name, for enumerations
    codes: dict[int, float] | None  # raw value -> canonical value, for numbers with a VAL_
    unit: str
    mux: tuple[SignalLayout, frozenset[int]] | None


def _enum_table(sig, ref: SignalRef) -> dict[int, str | None] | None:
    choices = {int(k): str(v) for k, v in (sig.choices or {}).items()}
    if not choices and not ref.values:
        return None
    table: dict[int, str | None] = dict(choices)
    for key, canonical in (ref.values or {}).items():
        if isinstance(key, str):
            for raw, name in choices.items():
                if name == key:
                    table[raw] = str(canonical)
        else:
            table[int(key)] = str(canonical)
    return table


def value_plan(canonical: str, sig, ref: SignalRef
               ) -> tuple[dict[int, str | None] | None, dict[int, float] | None, str | None]:
    """How the values of ``sig`` are decoded for ``canonical``: ``(names, codes, sentence)``.

    ``names`` (raw -> name) for an enumeration (a canonical text signal, or a name outside the
    raw-data contract, with a VAL_ table or the map's ``values``); ``codes`` (raw -> value
    replacing the decoded number) for a numeric canonical signal with one
    (:func:`onroad.can.value_tables.numeric_codes`), with the sentence when codes become NaN.
    """
    table = _enum_table(sig, ref)
    if table is None or not is_numeric_canonical(canonical, SIGNAL_UNITS):
        return table, None, None
    codes = numeric_codes(canonical, sig, table, bool(ref.values))
    return None, codes, codes_sentence(canonical, ref.source, table, codes, bool(ref.values))


def physical_values(number: np.ndarray, sig_scale: float, sig_offset: float, ref: SignalRef,
                    codes: dict[int, float] | None) -> np.ndarray:
    """Canonical values of raw field values: the DBC's scale/offset, then the map's, then the
    value table's ``codes`` (which are canonical already)."""
    phys = number.astype(np.float64) * sig_scale + sig_offset
    if ref.scale != 1.0 or ref.offset != 0.0:
        phys = phys * ref.scale + ref.offset
    for raw, value in (codes or {}).items():
        phys[number == raw] = value
    return phys


class VectorDecoder:
    """Decodes the signals of ``refs`` (canonical name -> :class:`SignalRef`) from frames."""

    def __init__(self, dbs: Sequence[cantools.database.Database], refs: Mapping[str, SignalRef]):
        self._by_key: dict[int, list[_Plan]] = {}
        self.notes: dict[str, str] = {}
        """canonical name -> the sentence on the samples its value table leaves out."""
        for canonical, ref in refs.items():
            msg, sig = check_ref(ref, dbs, canonical, "VectorDecoder")
            layout = signal_layout(msg.name, sig)
            mux = None
            if sig.multiplexer_ids:
                mux_sig = next(s for s in msg.signals if s.is_multiplexer and s.name == sig.multiplexer_signal)
                mux = (signal_layout(msg.name, mux_sig), frozenset(int(i) for i in sig.multiplexer_ids))
            unit = SIGNAL_UNITS.get(canonical, sig.unit or "")
            names, codes, sentence = value_plan(canonical, sig, ref)
            if sentence:
                self.notes[canonical] = sentence
            plan = _Plan(canonical, ref, layout, float(sig.scale), float(sig.offset),
                         names, codes, unit, mux)
            self._by_key.setdefault(self._key(msg.frame_id, msg.is_extended_frame), []).append(plan)

    @staticmethod
    def _key(frame_id: int, extended: bool) -> int:
        return int(frame_id) | (1 << 32 if extended else 0)

    @property
    def canonical_names(self) -> list[str]:
        return [p.canonical for plans in self._by_key.values() for p in plans]

    def decode(self, frames: FrameBatch) -> dict[str, DecodedSignal]:
        """Every mapped signal, from the frames of its message (empty arrays if none)."""
        keys = frames.arbitration_id.astype(np.uint64) | (frames.is_extended_id.astype(np.uint64) << np.uint64(32))
        out: dict[str, DecodedSignal] = {}
        for key, plans in self._by_key.items():
            rows = np.flatnonzero(keys == np.uint64(key))
            data, dlc, t = frames.data[rows], frames.dlc[rows], frames.timestamp_s[rows]
            for plan in plans:
                keep = dlc >= plan.layout.end_byte
                if plan.mux is not None:
                    mux_layout, ids = plan.mux
                    mux_raw = raw_to_number(extract_raw(data, mux_layout), mux_layout)
                    keep &= np.isin(mux_raw, np.fromiter(ids, dtype=np.int64))
                d = data if keep.all() else data[keep]
                number = raw_to_number(extract_raw(d, plan.layout), plan.layout)
                out[plan.canonical] = DecodedSignal(
                    time_s=t if keep.all() else t[keep],
                    values=self._physical(plan, number),
                    unit=plan.unit,
                    source=plan.ref.source,
                )
        return out

    @staticmethod
    def _physical(plan: _Plan, number: np.ndarray) -> np.ndarray:
        if plan.names is not None:
            uniq, inverse = np.unique(number, return_inverse=True)
            names = np.empty(len(uniq), dtype=object)
            names[:] = [plan.names.get(int(u)) for u in uniq]
            return names[inverse.reshape(-1)]
        return physical_values(number, plan.scale, plan.offset, plan.ref, plan.codes)
