"""What a DBC value table (``VAL_``) means for a canonical signal.

A value table turns a signal into names. For the canonical enumerations (``suspension_level``,
``drive_mode``, ``spoiler_level``) that is what the raw-data contract wants. Every other
canonical signal is a number, and real DBCs give many of them a table all the same:

* a physical signal names its *marker* codes, e.g. ``VAL_ 599 DI_vehicleSpeed 4095 "SNA"``
  (signal not available), ``"Init"``, ``"Fehler"``: such a code is no measurement and becomes
  NaN; every other code is the number it encodes;
* a boolean names its states (``0 "nicht_betaetigt" 1 "betaetigt"``): the number is the state;
* a gear signal may name gears (``1 "Gang_1"``) or lever positions (``P R N D``): a name with one
  digit 1-9 is that gear, any other name is no gear (NaN).

A signal map entry with ``values:`` overrides the table: for a numeric canonical signal its
canonical names are read as numbers (``true``/``false`` as 1/0; ``"2"`` as 2; anything else
NaN). :func:`numeric_codes` gives, per raw code, the canonical value that replaces the
decoded number; codes it leaves out decode as numbers. Nothing here reads frames.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

from onroad.schema import TEXT_SIGNALS

_GEAR_DIGIT = re.compile(r"(?<!\d)([1-9])(?!\d)")


def is_numeric_canonical(canonical: str, canonical_names: Mapping[str, str]) -> bool:
    """A canonical signal that is a number (everything of ``canonical_names`` but the text
    enumerations); names outside ``canonical_names`` (raw DBC names) are not."""
    return canonical in canonical_names and canonical not in TEXT_SIGNALS


def as_number(name: object) -> float:
    """A canonical name of a ``values:`` map as a number: booleans and ``true``/``false``
    (any case) as 1/0, numeric text as its value, anything else (or None) NaN."""
    if isinstance(name, bool):
        return 1.0 if name else 0.0
    if isinstance(name, (int, float)):
        return float(name)
    text = str(name).strip().lower() if name is not None else ""
    if text in ("true", "yes", "on"):
        return 1.0
    if text in ("false", "no", "off"):
        return 0.0
    try:
        return float(text)
    except ValueError:
        return math.nan


def gear_number(name: str | None) -> float:
    """The gear a value-table name stands for: its one digit 1-9 (``"Gang_1"``, ``"G2"``,
    ``"2nd"``), else NaN (``"P"``, ``"D"``, ``"SNA"``, ``"Gang_10"``)."""
    digits = _GEAR_DIGIT.findall(str(name or ""))
    return float(digits[0]) if len(digits) == 1 else math.nan


def marker_codes(sig) -> list[int]:
    """Raw codes of a cantools signal's value table that are markers, not values: the code's
    physical value lies outside the signal's ``[minimum, maximum]`` (when the DBC gives a
    range), or the code is the all-ones pattern of an unsigned field of 2 bits or more (the
    usual "signal not available")."""
    out = []
    lo, hi = sig.minimum, sig.maximum
    ranged = lo is not None and hi is not None and hi > lo
    all_ones = (1 << int(sig.length)) - 1 if not sig.is_signed and sig.length >= 2 else None
    for raw in (sig.choices or {}):
        phys = int(raw) * float(sig.scale) + float(sig.offset)
        if (ranged and not lo - 1e-9 <= phys <= hi + 1e-9) or int(raw) == all_ones:
            out.append(int(raw))
    return sorted(out)


def numeric_codes(canonical: str, sig, table: Mapping[int, str | None], mapped: bool
                  ) -> dict[int, float]:
    """Raw code -> canonical value for a numeric canonical signal with a value table ``table``
    (raw -> name, the map's ``values:`` applied; ``mapped`` when the map gave ``values:``):
    the map's names as numbers (:func:`as_number`); else the gears of a gear signal's names
    (:func:`gear_number`), or NaN for the marker codes of any other signal
    (:func:`marker_codes`). Codes left out decode as the number they encode."""
    if mapped:
        return {int(raw): as_number(name) for raw, name in table.items()}
    if canonical == "gear_selected":
        return {int(raw): gear_number(name) for raw, name in table.items()}
    return {raw: math.nan for raw in marker_codes(sig)}


def codes_sentence(canonical: str, source: str, table: Mapping[int, str | None],
                   codes: Mapping[int, float], mapped: bool) -> str | None:
    """The sentence for a numeric signal whose value table removes samples (codes to NaN), or
    None when it removes none."""
    lost = {raw: table.get(raw) for raw, v in codes.items() if math.isnan(v)}
    if not lost:
        return None
    named = ", ".join(f"{raw} {name!r}" for raw, name in sorted(lost.items())[:6])
    more = f" and {len(lost) - 6} more" if len(lost) > 6 else ""
    if mapped:
        why = ("signal_map.yml's `values:` gives them no number (give 1/0, true/false or "
               "the number)")
    elif canonical == "gear_selected":
        why = ("they name no gear (a single-speed vehicle is taken in gear 1); map them with "
               "`values: {D: 1}` in signal_map.yml if one of them is a gear")
    else:
        why = "they mark a missing or invalid value, not a measurement"
    return (f"{canonical} ({source}): the DBC's value table names raw {named}{more}; samples "
            f"with those codes are left out (NaN), because {why}.")
