"""The ambient and test-mass corrections of a road load to reference conditions, UN GTR 15
Annex 4 §4.5 (EU 2017/1151 Sub-Annex 4 §4.5):

- the air-density correction ``K2 = (T/T_ref)·(p_ref/p)`` of f2 (§4.5.2; T in K from the mean
  ambient °C, p in kPa), dimensionless;
- the rolling-resistance temperature factor ``1 + K0·(T − T_ref)`` of f0 and f1 (§4.5.5.1; T in
  °C, K0 in 1/K), dimensionless;
- the test-mass correction ``K1 = f0·(1 − TM/m_av)`` subtracted from f0 (§4.5.4), N, with m_av
  the mean of the weighings before and after the test (§4.2.1.6), kg.

Each is relative to a :class:`~onroad.physics.reference_presets.ReferenceConditions` preset
where it depends on one. Plain numerics.
"""

from __future__ import annotations

from onroad.physics.reference_presets import (
    GTR15,
    K0_DEFAULT_PER_K,
    ReferenceConditions,
    ReferenceConditionsError,
)


def air_density_correction_k2(
    temperature_c: float, pressure_kpa: float, reference: ReferenceConditions = GTR15
) -> float:
    """K2 = (T/T_ref)·(p_ref/p), GTR 15 §4.5.2 (T_ref = 293 K, p_ref = 100 kPa for gtr15).

    ``temperature_c`` and ``pressure_kpa`` are the arithmetic mean ambient temperature (°C,
    converted to K by + 273.15) and pressure (kPa) during the test. K2 multiplies f2: the
    aerodynamic force scales with air density ρ = p/(R·T); on a cold day (T < 293 K, K2 < 1) the
    denser air raised the as-driven f2, which K2 scales back to the reference density.
    Dimensionless.
    """
    t_k = float(temperature_c) + 273.15
    p = float(pressure_kpa)
    if not (t_k > 0 and p > 0):
        raise ReferenceConditionsError(
            f"air-density correction needs T > 0 K and p > 0 kPa, got {temperature_c} °C and "
            f"{pressure_kpa} kPa: check the units (°C and kPa) of the ambient signals"
        )
    return (t_k / reference.temperature_k) * (reference.pressure_kpa / p)


def rolling_resistance_temperature_factor(
    temperature_c: float,
    k0_per_k: float = K0_DEFAULT_PER_K,
    reference: ReferenceConditions = GTR15,
) -> float:
    """1 + K0·(T − T_ref), GTR 15 §4.5.5.1 (T_ref = 20 °C; K0 default 8.6e-3 1/K).

    Multiplies f0 (after wind and mass corrections) and f1: tyres roll with less resistance when
    warm, so a test at 5 °C (factor 0.871) gives a higher as-driven f0 than at 20 °C.
    """
    return 1.0 + float(k0_per_k) * (float(temperature_c) - reference.temperature_c)


def average_mass_kg(mass_before_kg: float, mass_after_kg: float) -> float:
    """m_av: arithmetic mean of the vehicle masses weighed before and after the road-load
    determination (including driver and equipment), GTR 15 §4.2.1.6 / §4.5.4, kg."""
    m = 0.5 * (float(mass_before_kg) + float(mass_after_kg))
    if not m > 0:
        raise ReferenceConditionsError(
            f"vehicle masses must be > 0 kg, got {mass_before_kg}, {mass_after_kg}"
        )
    return m


def mass_correction_k1_n(f0_n: float, test_mass_kg: float, m_av_kg: float) -> float:
    """K1 = f0·(1 − TM/m_av), GTR 15 §4.5.4, N.

    Subtracted from f0: rolling resistance is proportional to mass, so a coastdown driven at
    m_av is scaled to the test mass TM (``f0 − K1 = f0·TM/m_av``).
    """
    tm, m_av = float(test_mass_kg), float(m_av_kg)
    if not (tm > 0 and m_av > 0):
        raise ReferenceConditionsError(
            f"test mass and m_av must be > 0 kg, got TM={tm}, m_av={m_av}"
        )
    return float(f0_n) * (1.0 - tm / m_av)
