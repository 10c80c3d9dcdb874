"""Unit labels of logged signals and their conversion to the canonical units.

A DBC gives every signal a unit string (``"km/h"``, ``"mph"``, ``"Unit_KiloMeterPerHour"``,
``"hPa"``), and the headers of exported tables often carry one in brackets
(``"Speed [mph]"``). The raw-data contract fixes one canonical unit per signal (km/h, 1/min,
N m, deg, A, V, %, W, degC, kPa); a map that forgets the scale of a signal logged in another
unit is this field's classic bug. :func:`label_conversion` reads such a label and gives the
linear conversion ``canonical = value * scale + offset``, or says that it does not know the
label. Nothing here knows of CAN or Kedro.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from onroad.physics.units import KMH_PER_KNOT, KMH_PER_MPH, KMH_PER_MPS, RPM_PER_RADPS

_IDENTITY = (1.0, 0.0)

# canonical unit -> ((scale, offset), normalised labels). Labels are compared after
# :func:`normalise_label`; ``unit*`` are the ASAM-style names of VW-group DBCs.
_LABELS: dict[str, tuple[tuple[tuple[float, float], tuple[str, ...]], ...]] = {
    "km/h": (
        (_IDENTITY, ("km/h", "kmh", "kph", "km/hr", "kmph", "kmperh", "unitkilometerperhour")),
        ((KMH_PER_MPH, 0.0), ("mph", "mi/h", "miles/h", "unitmileperhour", "unitmilesperhour")),
        ((KMH_PER_MPS, 0.0), ("m/s", "mps", "unitmeterpersecon", "unitmeterpersecond")),
        ((KMH_PER_KNOT, 0.0), ("kn", "kt", "kts", "knot", "knots")),
    ),
    "1/min": (
        (_IDENTITY, ("1/min", "rpm", "/min", "min-1", "min^-1", "u/min", "r/min", "rev/min",
                     "unitminutinver")),
        ((RPM_PER_RADPS, 0.0), ("rad/s", "unitradianpersecon")),
        ((60.0, 0.0), ("1/s", "rps", "rev/s", "hz", "unithertz")),
    ),
    "N m": (
        (_IDENTITY, ("nm", "newtonmeter", "newtonmetre", "unitnewtometer")),
        ((0.01, 0.0), ("cnm", "unitcentinewtometer")),
        ((1000.0, 0.0), ("knm",)),
        ((1.3558179483314004, 0.0), ("lbft", "lb-ft", "ftlb", "ft-lb", "lbfft", "ftlbf")),
    ),
    "deg": (
        (_IDENTITY, ("deg", "degree", "degrees", "unitdegreofarc")),
        ((180.0 / math.pi, 0.0), ("rad", "radian", "radians", "unitradian")),
    ),
    "%": ((_IDENTITY, ("%", "pct", "percent", "unitpercent")),),
    "A": (
        (_IDENTITY, ("a", "amp", "amps", "ampere", "unitamper")),
        ((1e-3, 0.0), ("ma",)),
        ((1e3, 0.0), ("ka",)),
    ),
    "V": (
        (_IDENTITY, ("v", "volt", "volts", "unitvolt")),
        ((1e-3, 0.0), ("mv",)),
        ((1e3, 0.0), ("kv",)),
    ),
    "W": (
        (_IDENTITY, ("w", "watt", "watts", "unitwatt")),
        ((1e3, 0.0), ("kw", "kilowatt", "kilowatts", "unitkilowatt")),
    ),
    "degC": (
        (_IDENTITY, ("degc", "c", "celsius", "degcelsius", "degreecelsius", "degreescelsius",
                     "unitdegrecelsi")),
        ((1.0, -273.15), ("k", "kelvin", "unitkelvin")),
        ((5.0 / 9.0, -32.0 * 5.0 / 9.0), ("degf", "f", "fahrenheit")),
    ),
    "kPa": (
        (_IDENTITY, ("kpa", "unitkilopasca", "unitkilopascal")),
        ((0.1, 0.0), ("hpa", "mbar", "unitmillibar", "unithectopasca", "unithectopascal")),
        ((1e-3, 0.0), ("pa", "unitpasca", "unitpascal")),
        ((100.0, 0.0), ("bar", "unitbar")),
        ((6.894757293168361, 0.0), ("psi",)),
    ),
    "m": (
        (_IDENTITY, ("m", "meter", "metre", "meters", "metres", "unitmeter")),
        ((0.3048, 0.0), ("ft", "feet", "foot")),
    ),
    "m/s^2": (
        (_IDENTITY, ("m/s^2", "m/s2", "m/s²", "m/ss", "unitmeterperseconsquar")),
        ((9.80665, 0.0), ("g", "unitforceofgravi")),
    ),
}


@dataclass(frozen=True)
class LabelConversion:
    """How a unit label converts to a canonical unit: ``canonical = value * scale + offset``.

    Attributes:
        label: the label as logged.
        canonical_unit: the unit of the raw-data contract.
        scale, offset: the conversion (identity when the label is the canonical unit).
        known: False when the label is no unit this module knows for ``canonical_unit``
            (``scale``/``offset`` are then the identity: the values are taken as they are).
    """

    label: str
    canonical_unit: str
    scale: float
    offset: float
    known: bool

    @property
    def is_identity(self) -> bool:
        return self.scale == 1.0 and self.offset == 0.0


def normalise_label(label: str) -> str:
    """A unit label in a comparable form: lower case, ``°`` as ``deg``, without spaces, dots,
    underscores, ``*`` and ``·`` (``"N·m"`` -> ``"nm"``,
    ``"°C"`` -> ``"degc"``, ``"Unit_KiloMeterPerHour"`` -> ``"unitkilometerperhour"``)."""
    text = label.strip().lower().replace("°", "deg").replace("º", "deg")
    return re.sub(r"[\s._*·]", "", text)


def label_conversion(canonical_unit: str, label: str | None) -> LabelConversion | None:
    """The conversion of values labelled ``label`` to ``canonical_unit``.

    Returns None when there is nothing to convert: an empty label, or a canonical unit that is
    not a physical unit (enumerations, counts). A label that is no unit known for
    ``canonical_unit`` gives ``known=False`` and the identity.
    """
    text = (label or "").strip()
    if not text or canonical_unit not in _LABELS:
        return None
    key = normalise_label(text)
    for (scale, offset), names in _LABELS[canonical_unit]:
        if key in names:
            return LabelConversion(text, canonical_unit, scale, offset, True)
    return LabelConversion(text, canonical_unit, 1.0, 0.0, False)


AGREE_WITHIN = 0.05
"""Relative size within which an explicit scale agrees with a label's conversion: a
speedometer or sensor correction of a few per cent is a scale of the same unit, a unit factor
(0.621, 3.6, 1000) is not."""


def label_agrees(scale: float, offset: float, conv: LabelConversion) -> bool:
    """Whether an explicit ``scale``/``offset`` fits the label's unit: ``scale: 1.0, offset: 0``
    (the values taken as they are, the override of a wrong label), or ``|scale|`` within
    :data:`AGREE_WITHIN` of the label's scale (a sign is the signal's convention, not a unit)
    and the offset within 1 unit of the label's (degC from K)."""
    if scale == 1.0 and offset == 0.0:
        return True
    return (abs(abs(scale) - conv.scale) <= AGREE_WITHIN * conv.scale
            and abs(offset - conv.offset) <= 1.0)


def disagreement_sentence(what: str, config: str, scale: float, offset: float,
                          conv: LabelConversion) -> str:
    """The sentence for an explicit ``scale``/``offset`` (of ``config``, e.g. signal_map.yml)
    that does not fit the label ``what`` describes (:func:`label_agrees`)."""
    unit = conv.canonical_unit
    if conv.is_identity:
        return (f"{what}, the canonical unit, but {config} scales it by {scale:g} (offset "
                f"{offset:g}): the values are used so, and are in {unit} only if the label is "
                "wrong. Check the entry.")
    return (f"{what}, which converts to {unit} with scale {conv.scale:g}, offset "
            f"{conv.offset:g}; {config} sets scale {scale:g}, offset {offset:g}, and that is "
            f"used. Check the entry if the values are not in {unit} after it.")


def apply_label(conv: LabelConversion, scale: float, offset: float, explicit: bool, what: str,
                config: str, name: str) -> tuple[float, float, str | None]:
    """``(scale, offset, sentence)`` of a map entry (``config``: its file) for signal ``name``
    whose label ``conv`` is known, ``what`` the sentence's subject: an ``explicit`` scale/offset
    is kept (with :func:`disagreement_sentence` where it does not fit the label,
    :func:`label_agrees`); else the label's conversion, with a sentence when it is not the
    identity. The one rule for a DBC's units and a table header's."""
    if explicit:
        if label_agrees(scale, offset, conv):
            return scale, offset, None
        return scale, offset, disagreement_sentence(what, config, scale, offset, conv)
    if conv.is_identity:
        return scale, offset, None
    return conv.scale, conv.offset, (
        f"{what}: converted to {conv.canonical_unit} (scale {conv.scale:g}, offset "
        f"{conv.offset:g}). If that label is wrong, set `scale: 1.0` for {name} in {config}.")


_HEADER_UNIT = re.compile(r"[\[(]\s*([^\[\]()]+?)\s*[\])]\s*$")


def header_unit(column: str) -> str | None:
    """The unit in a column header's trailing brackets (``"Speed [mph]"`` -> ``"mph"``,
    ``"Speed (km/h)"`` -> ``"km/h"``), or None."""
    match = _HEADER_UNIT.search(str(column))
    return match.group(1) if match else None
