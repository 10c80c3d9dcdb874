"""Road load at a drive's own ambient conditions.

A road-load estimate holds the resistance *as driven* on the days of its coastdowns (or
constant-speed runs). Replaying a winter drive with a summer road load underestimates it: cold
tyres roll harder (GTR 15: ``1 + K0 (T - 20 degC)``, K0 ~ 8.6e-3 1/K, so 5 degC vs 25 degC is
~17 % of f0) and cold air is denser. Where the estimate also carries its coefficients at
reference conditions (results contract "Additions": ``reference_conditions``), the replay takes
those back to each drive's mean ambient temperature and pressure, the inverse of GTR 15
Sub-Annex 4 section 4.5.5::

    f0_drive = f0_ref / (1 + K0 (T - T_ref)),   f1 likewise
    f2_drive = f2_ref / K2(T, p),              K2 = (T / T_ref) (p_ref / p)

and, where the estimate scaled f0 to the test mass (GTR 15 §4.5.4, ``f0 − K1 = f0·TM/m_av``),
back to the mass the campaign was driven at: ``f0_drive = f0_ref / (1 + K0 (T − T_ref)) ·
m_av / TM``. The wind correction w1 belongs to the day of the estimate's runs and is not put
back: a replayed drive has its own (``replay.wind``, :mod:`onroad.simulation.replay_wind`,
off by default).

A drive without ambient values, or an estimate without a reference-conditions block, keeps the
as-driven coefficients (and says so). Plain numerics.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from onroad.physics.ambient_mass_correction import (
    air_density_correction_k2,
    rolling_resistance_temperature_factor,
)
from onroad.physics.reference_presets import GTR15, ReferenceConditions, reference_conditions
from onroad.physics.road_load import RoadLoad

K0_DEFAULT_PER_K = 8.6e-3
"""GTR 15's rolling-resistance temperature coefficient, 1/K (used when the estimate does not
say which K0 its correction used)."""


@dataclass(frozen=True)
class ReferenceRoadLoad:
    """A road load at reference conditions and what is needed to take it to other conditions.

    Attributes: ``road_load`` (at the reference), ``reference`` (its conditions), ``k0_per_k``
    (the rolling-resistance temperature coefficient, 1/K), ``corrections`` (those the estimate
    applied: only these are undone), ``mass_ratio`` (m_av / TM, the test-mass correction to
    undo; 1 when the estimate did not apply it).
    """

    road_load: RoadLoad
    reference: ReferenceConditions
    k0_per_k: float = K0_DEFAULT_PER_K
    corrections: tuple[str, ...] = ("air_density", "rolling_resistance_temperature")
    mass_ratio: float = 1.0

    def at(self, temperature_c: float | None, pressure_kpa: float | None) -> RoadLoad | None:
        """The road load at ambient ``temperature_c`` (degC) and ``pressure_kpa`` (kPa); None
        when a correction the estimate applied needs a value that is missing."""
        f0, f1, f2 = self.road_load.f0_n, self.road_load.f1_n_per_kmh, self.road_load.f2_n_per_kmh2
        t_ok = temperature_c is not None and np.isfinite(temperature_c)
        p_ok = pressure_kpa is not None and np.isfinite(pressure_kpa)
        if "rolling_resistance_temperature" in self.corrections:
            if not t_ok:
                return None
            rr = rolling_resistance_temperature_factor(float(temperature_c), self.k0_per_k,
                                                       self.reference)
            f0, f1 = f0 / rr, f1 / rr
        if "air_density" in self.corrections:
            if not (t_ok and p_ok):
                return None
            f2 = f2 / air_density_correction_k2(float(temperature_c), float(pressure_kpa),
                                                self.reference)
        return RoadLoad(f0 * self.mass_ratio, f1, f2)


def reference_road_load(model: Any) -> ReferenceRoadLoad | None:
    """The ``reference_conditions`` block of a results-contract road-load dict, or None."""
    if not isinstance(model, Mapping):
        return None
    block = model.get("reference_conditions")
    if not isinstance(block, Mapping):
        return None
    try:
        rl = RoadLoad(float(block["f0_n"]), float(block["f1_n_per_kmh"]),
                      float(block["f2_n_per_kmh2"]))
    except (KeyError, TypeError, ValueError):
        return None
    try:
        ref = reference_conditions(str(block.get("standard", "gtr15")))
    except ValueError:
        ref = GTR15
    if block.get("temperature_c") is not None or block.get("pressure_kpa") is not None:
        ref = ReferenceConditions(ref.name, float(block.get("temperature_c", ref.temperature_c)),
                                  float(block.get("pressure_kpa", ref.pressure_kpa)),
                                  ref.temperature_k)
    inputs = block.get("inputs") or {}
    k0 = inputs.get("k0_per_k", K0_DEFAULT_PER_K)
    applied = tuple(str(c) for c in block.get("corrections") or ())
    corr = tuple(c for c in applied if c in ("air_density", "rolling_resistance_temperature"))
    ratio = 1.0
    tm, m_av = inputs.get("test_mass_kg"), inputs.get("average_mass_kg")
    if "test_mass" in applied and tm and m_av and float(tm) > 0 and float(m_av) > 0:
        ratio = float(m_av) / float(tm)
    return ReferenceRoadLoad(rl, ref, float(k0), corr, ratio)


def drive_ambient(temperature_c: np.ndarray | None,
                  pressure_kpa: np.ndarray | None) -> tuple[float | None, float | None]:
    """Mean ambient temperature (degC) and pressure (kPa) of a drive's samples; None where the
    signal has no finite value."""
    def mean(x: np.ndarray | None) -> float | None:
        if x is None:
            return None
        x = np.asarray(x, dtype=float)
        x = x[np.isfinite(x)]
        return float(x.mean()) if x.size else None
    return mean(temperature_c), mean(pressure_kpa)
