"""Canonical signal names -> DBC signals (``signal_map.yml`` of the raw-data contract).

A map entry is either ``"Message.Signal"`` or a dict
``{message, signal, scale: 1.0, offset: 0.0, values: {raw value or DBC value name: canonical}}``.
``scale``/``offset`` convert the DBC physical value to the canonical unit
(``canonical = dbc_physical * scale + offset``); ``values`` renames an enumeration's values to
the canonical names. Without a map (or for names the map leaves out), a canonical name is
looked up as a DBC signal name.

The DBC's unit of a signal counts (:func:`with_dbc_units`): a map entry that sets neither
``scale`` nor ``offset`` for a signal whose DBC unit is another unit of the same quantity
(``mph``, ``rad/s``, ``kW``, ``hPa``, ``K``) is converted by that unit; an explicit
``scale``/``offset`` is the user's word and is kept.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import cantools
import pydantic
import yaml

from onroad.can.errors import SignalMapError
from onroad.can.value_tables import is_numeric_canonical
from onroad.physics.unit_labels import apply_label, label_conversion
from onroad.schema import IMU_UNITS

CANONICAL_UNITS: dict[str, str] = {
    "vehicle_speed": "km/h",
    "engine_rpm": "1/min",
    "rear_motor_torque": "N m",
    "gear_selected": "",
    "gear_selected_neutral": "",
    "accelerator_pedal": "%",
    "brake_pedal_activated": "",
    "steering_wheel_angle": "deg",
    "hv_battery_current": "A",
    "hv_battery_voltage": "V",
    "hv_battery_soc": "%",
    "dcdc_power_hv": "W",
    "suspension_level": "",
    "drive_mode": "",
    "spoiler_level": "",
    "air_intake_level_1": "%",
    "air_intake_level_2": "%",
    "ambient_temperature": "degC",
    "ambient_pressure": "kPa",
    "relative_air_speed": "km/h",
    "relative_air_angle": "deg",
}
"""Units of the canonical CAN signals (raw-data contract); '' = enumeration, boolean or count."""

SIGNAL_UNITS: dict[str, str] = {**CANONICAL_UNITS, **IMU_UNITS}
"""Units of every canonical signal: the CAN signals and the IMU/GNSS signals (which a vehicle
may log on its bus too)."""


class SignalRef(pydantic.BaseModel):
    """Where a canonical signal lives in the DBC and how to convert it to canonical units."""

    model_config = pydantic.ConfigDict(extra="forbid")

    message: str
    signal: str
    scale: float = 1.0
    offset: float = 0.0
    values: dict[int | str, str | bool | int | float] | None = None

    @property
    def source(self) -> str:
        return f"{self.message}.{self.signal}"


def _close(word: str, options: Sequence[str]) -> str:
    close = difflib.get_close_matches(word, list(options), n=3, cutoff=0.5)
    return ", ".join(close) if close else "none"


def find_message(dbs: Sequence[cantools.database.Database], name: str):
    """The message called ``name`` in the first DBC that defines it, or None."""
    for db in dbs:
        for msg in db.messages:
            if msg.name == name:
                return msg
    return None


def check_ref(ref: SignalRef, dbs: Sequence[cantools.database.Database], canonical: str, where: str):
    """The cantools (message, signal) of ``ref``; ``SignalMapError`` with close matches if absent."""
    msg = find_message(dbs, ref.message)
    if msg is None:
        names = [m.name for db in dbs for m in db.messages]
        owners = [m.name for db in dbs for m in db.messages if any(s.name == ref.signal for s in m.signals)]
        hint = f" The signal {ref.signal} is defined in message {owners[0]}." if owners else ""
        raise SignalMapError(
            f"{where}: {canonical} points at message {ref.message!r}, which no DBC defines. "
            f"Close matches: {_close(ref.message, names)}.{hint} Fix the message name in the map "
            "or add the DBC that defines it to the can/ folder."
        )
    sig = next((s for s in msg.signals if s.name == ref.signal), None)
    if sig is None:
        raise SignalMapError(
            f"{where}: {canonical} points at {ref.source}, but message {msg.name} has no signal "
            f"{ref.signal!r}. Close matches: {_close(ref.signal, [s.name for s in msg.signals])}. "
            "Fix the signal name in the map or use a DBC that defines it."
        )
    if ref.values:
        names = {str(v) for v in (sig.choices or {}).values()}
        for key in ref.values:
            if isinstance(key, str) and key not in names:
                raise SignalMapError(
                    f"{where}: {canonical} maps the value name {key!r}, which is not in the VAL_ "
                    f"table of {ref.source} ({sorted(names) or 'no value table'}). Close "
                    f"matches: {_close(key, sorted(names))}. Use a DBC value name or the raw integer."
                )
    return msg, sig


def parse_entry(canonical: str, entry: Any, where: str) -> SignalRef:
    """One map entry (``"Message.Signal"`` or a dict) -> :class:`SignalRef`."""
    if isinstance(entry, str):
        parts = entry.strip().split(".")
        if len(parts) != 2 or not all(parts):
            raise SignalMapError(
                f"{where}: the value of {canonical} is {entry!r}, which is not of the form "
                "'Message.Signal'. Write it as 'ESP_21.ESP_v_Signal' or as a dict "
                "{message: ..., signal: ..., scale: ..., offset: ...}."
            )
        return SignalRef(message=parts[0], signal=parts[1])
    if isinstance(entry, Mapping):
        try:
            return SignalRef(**entry)
        except (pydantic.ValidationError, TypeError) as exc:
            detail = "; ".join(
                f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in exc.errors()
            ) if isinstance(exc, pydantic.ValidationError) else str(exc)
            raise SignalMapError(
                f"{where}: the entry of {canonical} is invalid ({detail}). Allowed keys: message, "
                "signal, scale, offset, values."
            ) from None
    raise SignalMapError(
        f"{where}: the value of {canonical} is {entry!r} ({type(entry).__name__}); expected "
        "'Message.Signal' or a dict {message: ..., signal: ...}."
    )


def _read_map(path: Path) -> dict[str, Any]:
    try:
        content = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise SignalMapError(f"Signal map {path} is not valid YAML ({exc}); fix its syntax.") from None
    if content is None:
        return {}
    if not isinstance(content, dict):
        raise SignalMapError(
            f"Signal map {path} must be a mapping 'canonical_name: Message.Signal', not a "
            f"{type(content).__name__}."
        )
    return content


def resolve_signal_map(
    path: Path | None,
    dbs: Sequence[cantools.database.Database],
    wanted: Sequence[str],
    strict: bool = True,
) -> tuple[dict[str, SignalRef], dict[str, str]]:
    """Resolve the canonical names in ``wanted`` to DBC signals, strictly or leniently.

    Args:
        path: ``signal_map.yml``; None or a missing file means "no map".
        dbs: the campaign's DBC databases (searched in order).
        wanted: canonical names to resolve; empty means every name of the map.
        strict: raise on the first bad entry (``True``), or drop that canonical signal and
            return its one-paragraph :class:`SignalMapError` text (``False``).

    Returns:
        (canonical name -> :class:`SignalRef` in the order of ``wanted``, dropped canonical
        name -> why). A wanted name that the map does not list and that is no DBC signal name
        is left out without a reason (the vehicle does not log it; the ingestion step reports
        that). Entries set to null in the map are left out too.

    Raises:
        SignalMapError: the map file is not YAML or not a mapping (always); with ``strict``, a
            map value is not "Message.Signal" or a valid dict, a mapped message or signal (or
            value name) is missing from the DBCs (with close matches), or a canonical name
            without map entry matches signals in several messages.
    """
    where = f"Signal map {path}" if path is not None else "Signal lookup (no signal_map.yml)"
    raw = _read_map(Path(path)) if path is not None and Path(path).is_file() else {}
    refs: dict[str, SignalRef] = {}
    dropped: dict[str, str] = {}
    names = [str(n) for n in wanted] if wanted else [str(k) for k in raw]
    for canonical, entry in raw.items():
        if entry is None:
            continue
        try:
            ref = parse_entry(str(canonical), entry, where)
            check_ref(ref, dbs, str(canonical), where)
        except SignalMapError as exc:
            if strict:
                raise
            dropped[str(canonical)] = str(exc)
            continue
        refs[str(canonical)] = ref
    out: dict[str, SignalRef] = {}
    for name in names:
        if name in refs:
            out[name] = refs[name]
            continue
        if name in raw:  # explicitly null, or dropped above
            continue
        owners = [(m.name, s.name) for db in dbs for m in db.messages for s in m.signals if s.name == name]
        unique = list(dict.fromkeys(owners))
        if len(unique) > 1:
            exc = SignalMapError(
                f"{where}: the canonical name {name} matches signals in several messages "
                f"({', '.join(f'{m}.{s}' for m, s in unique)}); add '{name}: Message.Signal' to "
                "signal_map.yml to choose one."
            )
            if strict:
                raise exc
            dropped[name] = str(exc)
            continue
        if unique:
            out[name] = SignalRef(message=unique[0][0], signal=unique[0][1])
    return out, dropped


def load_signal_map(
    path: Path | None,
    dbs: Sequence[cantools.database.Database],
    wanted: Sequence[str],
) -> dict[str, SignalRef]:
    """Resolve the canonical names in ``wanted`` to DBC signals; every bad entry raises.

    The strict form of :func:`resolve_signal_map` (same arguments): a wanted name that the map
    does not list and that is no DBC signal name is left out (the vehicle does not log it);
    entries set to null are left out too.

    Raises:
        SignalMapError: a map value is not "Message.Signal" or a valid dict; a mapped message or
            signal (or value name) is missing from the DBCs (with close matches); a canonical
            name without map entry matches signals in several messages.
    """
    return resolve_signal_map(path, dbs, wanted, strict=True)[0]


def close_signal_names(name: str, dbs: Sequence[cantools.database.Database], n: int = 5,
                       hints: Sequence[str] = ()) -> list[str]:
    """``Message.Signal`` names of the DBCs that resemble ``name`` (difflib on the signal name,
    plus signals whose name contains one of ``hints``, case-insensitive), best first."""
    pairs = [(m.name, s.name) for db in dbs for m in db.messages for s in m.signals]
    by_name: dict[str, list[str]] = {}
    for msg, sig in pairs:
        by_name.setdefault(sig, []).append(f"{msg}.{sig}")
    close = difflib.get_close_matches(name, list(by_name), n=n, cutoff=0.4)
    low = [h.lower() for h in hints]
    close += [s for s in by_name if s not in close and any(h in s.lower() for h in low)]
    return [full for s in close[:n] for full in by_name[s]][:n]


def with_dbc_units(
    refs: Mapping[str, SignalRef], dbs: Sequence[cantools.database.Database]
) -> tuple[dict[str, SignalRef], dict[str, str]]:
    """The map entries with the conversion their DBC unit asks for, and a sentence per signal.

    For a numeric canonical signal with a physical unit (:data:`SIGNAL_UNITS`; a value
    table only marks codes there, :mod:`onroad.can.value_tables`) whose DBC signal has a unit:

    * entry without ``scale``/``offset``, DBC unit another unit of the quantity (``mph`` for
      ``vehicle_speed``): the entry gets that conversion (``scale: 1.609344``), and a sentence
      says so;
    * entry with an explicit ``scale``/``offset``: kept. If it disagrees with the DBC unit's
      conversion (:func:`~onroad.physics.unit_labels.label_agrees`: ``kW`` with ``scale: -1``,
      ``km/h`` with ``scale: 0.621371``; ``scale: -1000`` agrees), a sentence names both;
      ``scale: 1.0`` says "the values are canonical whatever the DBC says", silently;
    * DBC unit that is no unit known for the quantity (``furlong/h``): kept as canonical, a
      sentence says what to set if that is wrong.

    Returns:
        (canonical name -> :class:`SignalRef`, canonical name -> sentence).
    """
    out: dict[str, SignalRef] = {}
    notes: dict[str, str] = {}
    for canonical, ref in refs.items():
        out[canonical] = ref
        unit = SIGNAL_UNITS.get(canonical, "")
        _msg, sig = check_ref(ref, dbs, canonical, "DBC units")
        conv = label_conversion(unit, sig.unit)
        if conv is None or not is_numeric_canonical(canonical, SIGNAL_UNITS):
            continue  # no unit, or decoded as names (onroad.can.value_tables)
        explicit = bool({"scale", "offset"} & ref.model_fields_set)
        what = f"{canonical} ({ref.source}) is in {conv.label!r} in the DBC"
        if not conv.known:
            after = " after the scale/offset of signal_map.yml" if explicit else ""
            notes[canonical] = (
                f"{what}, which is no unit onroad knows for {unit}: its values are taken as "
                f"{unit}{after}. If they are not, set `scale`/`offset` for {canonical} in "
                "signal_map.yml.")
            continue
        scale, offset, note = apply_label(conv, ref.scale, ref.offset, explicit, what,
                                          "signal_map.yml", canonical)
        if note:
            notes[canonical] = note
        if (scale, offset) != (ref.scale, ref.offset):
            out[canonical] = ref.model_copy(update={"scale": scale, "offset": offset})
    return out, notes
