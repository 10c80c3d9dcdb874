"""Reference conditions a road load is corrected to: the presets of UN GTR 15 Annex 4 §4.5
(``gtr15``: 20 °C, 100 kPa) and SAE J2263 / 40 CFR 1066.305 (``sae_j2263``: 20 °C, 98.21 kPa,
no wind), the default rolling-resistance temperature coefficient K0 (1/K) and the error raised
for a non-physical correction input.

The corrections themselves are in :mod:`onroad.physics.ambient_mass_correction` (K2, K0 factor,
K1), :mod:`onroad.physics.wind_correction` (w1) and :mod:`onroad.physics.reference_conditions`
(:func:`~onroad.physics.reference_conditions.correct_to_reference`). Plain numerics.
"""

from __future__ import annotations

from dataclasses import dataclass

K0_DEFAULT_PER_K = 8.6e-3
"""GTR 15 §4.5.5.1: rolling-resistance correction factor K0 when no vehicle-specific value is
determined, 1/K (= 1/°C)."""

R_DRY_AIR_J_PER_KG_K = 287.058
"""Specific gas constant of dry air, J/(kg K) (for the reference air density only)."""


class ReferenceConditionsError(ValueError):
    """An input to a reference-condition correction is not physical (negative mass, p ≤ 0 ...)."""


@dataclass(frozen=True)
class ReferenceConditions:
    """Reference conditions a road load is corrected to.

    Attributes:
        name: ``"gtr15"`` or ``"sae_j2263"`` (the results contract's ``standard``).
        temperature_c: reference ambient temperature, °C.
        pressure_kpa: reference ambient pressure, kPa.
        temperature_k: the reference temperature in the K2 denominator, K, as the standard
            writes it (GTR 15 §4.5.2 writes 293 K, not 293.15 K).
    """

    name: str
    temperature_c: float
    pressure_kpa: float
    temperature_k: float

    @property
    def air_density_kg_per_m3(self) -> float:
        """Dry-air density at the reference conditions (ideal gas, T = temperature_c + 273.15)."""
        return self.pressure_kpa * 1e3 / (R_DRY_AIR_J_PER_KG_K * (self.temperature_c + 273.15))


GTR15 = ReferenceConditions("gtr15", 20.0, 100.0, 293.0)
"""GTR 15 Annex 4 §4.5: 20 °C, 100 kPa (K2 with 293 K as written)."""
SAE_J2263 = ReferenceConditions("sae_j2263", 20.0, 98.21, 293.15)
"""SAE J2263 / 40 CFR 1066.305(a): 20 °C, 98.21 kPa, no wind (K2 with 20 °C = 293.15 K)."""
PRESETS: dict[str, ReferenceConditions] = {r.name: r for r in (GTR15, SAE_J2263)}


def reference_conditions(name: str) -> ReferenceConditions:
    """The preset ``gtr15`` or ``sae_j2263``; else a :class:`ReferenceConditionsError`."""
    try:
        return PRESETS[str(name).lower()]
    except KeyError:
        raise ReferenceConditionsError(
            f"unknown reference conditions {name!r}: use one of {sorted(PRESETS)} "
            "(gtr15 = 20 °C / 100 kPa, sae_j2263 = 20 °C / 98.21 kPa)"
        ) from None
