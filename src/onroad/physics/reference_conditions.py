"""Road load at reference conditions: the corrections of UN GTR 15 Annex 4 §4.5 (EU 2017/1151
Sub-Annex 4 §4.5), with the SAE J2263 / 40 CFR 1066.305 reference conditions as a preset.

A coastdown gives the road load "as driven": at the ambient temperature and pressure of the day,
with the vehicle's actual mass and whatever wind did not cancel between opposite runs. GTR 15
§4.5.5.1 corrects the curve ``F = f0 + f1·v + f2·v²`` (v in km/h) to reference conditions

    F* = ((f0 − w1 − K1) + f1·v) · (1 + K0·(T − 20)) + K2·f2·v²

so the corrected coefficients are ``f0* = (f0 − w1 − K1)·(1 + K0·(T − 20))``,
``f1* = f1·(1 + K0·(T − 20))`` and ``f2* = K2·f2``, with

- ``K2 = (T/293 K)·(100 kPa/p)`` the air-density correction (§4.5.2; T in K, p in kPa, the mean
  ambient values of the test), the aerodynamic term scales with air density ``ρ ∝ p/T``;
- ``K0`` the rolling-resistance temperature coefficient, 8.6e-3 1/K unless determined for the
  vehicle and tyres (§4.5.5.1), T the mean ambient temperature in °C;
- ``K1 = f0·(1 − TM/m_av)`` the test-mass correction (§4.5.4): TM the test mass, m_av the
  arithmetic mean of the vehicle masses weighed before and after the road-load determination
  (§4.2.1.6);
- ``w1`` the wind correction (§4.5.3): with stationary anemometry ``w1 = 3.6²·f2·v_w²``, v_w in
  m/s the along-road wind speed that alternating runs cannot cancel (§4.5.3.1.1, subtracted from
  f0); with on-board anemometry ``w1 = 0`` (§4.5.3.1.2), because that method's equation of
  motion (§4.3.2.5) already uses the air speed relative to the vehicle, so its coefficients are
  wind-free by construction.

SAE J2263 and 40 CFR 1066.305 state the reference conditions 20 °C, 98.21 kPa, no wind; the
:data:`SAE_J2263` preset uses the same correction forms with that pressure (J2263's own
correction constants are not reproduced here — pass ``k0_per_k`` if the lab uses another value).

A correction whose input is missing is skipped and the result says so (``notes``); nothing is
assumed silently. Plain numerics; nothing here knows about Kedro.

This module holds :func:`correct_to_reference` and its result :class:`ReferenceCorrection`; the
presets are in :mod:`onroad.physics.reference_presets`, the terms K2, K0 factor and K1 in
:mod:`onroad.physics.ambient_mass_correction` and w1 with the wind components in
:mod:`onroad.physics.wind_correction`. Their public names are importable from here as well.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from onroad.physics.ambient_mass_correction import (
    air_density_correction_k2,
    average_mass_kg,
    mass_correction_k1_n,
    rolling_resistance_temperature_factor,
)
from onroad.physics.reference_presets import (
    GTR15,
    K0_DEFAULT_PER_K,
    PRESETS,
    R_DRY_AIR_J_PER_KG_K,
    SAE_J2263,
    ReferenceConditions,
    ReferenceConditionsError,
    reference_conditions,
)
from onroad.physics.road_load import RoadLoad
from onroad.physics.wind_correction import (
    KMH_PER_MPS,
    aerodynamic_drag_relative_air_n,
    along_road_headwind_mps,
    crosswind_drag_rise_n,
    on_board_reference_f2_n_per_kmh2,
    on_board_wind_correction_w1_n,
    relative_air_headwind_kmh,
    stationary_wind_speed_mps,
    wind_correction_w1_n,
)

CORRECTIONS = ("air_density", "rolling_resistance_temperature", "test_mass", "wind")
"""Names of the corrections as the results contract records them."""

WindMethod = Literal["stationary", "on_board"]


@dataclass(frozen=True)
class ReferenceCorrection:
    """The result of :func:`correct_to_reference`.

    Attributes:
        road_load: coefficients at reference conditions (speed range kept from ``as_driven``).
        as_driven: the input coefficients.
        reference: the reference conditions corrected to.
        applied: names (from :data:`CORRECTIONS`) of the corrections applied, in that order.
        inputs: the measured inputs used, with units in the keys.
        factors: ``k2``, ``rolling_resistance_factor``, ``k1_n``, ``w1_n`` (neutral values —
            1, 1, 0, 0 — for skipped corrections) and ``crosswind_n`` (the crosswind drag
            rise removed from f0, 0 when not applied).
        notes: one sentence per skipped correction, naming the missing input, plus remarks.
    """

    road_load: RoadLoad
    as_driven: RoadLoad
    reference: ReferenceConditions
    applied: tuple[str, ...]
    inputs: Mapping[str, Any] = field(default_factory=dict)
    factors: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def to_contract_dict(self) -> dict[str, Any]:
        """The results contract's ``"reference_conditions"`` block (docs/results.md)."""
        return {
            "f0_n": self.road_load.f0_n,
            "f1_n_per_kmh": self.road_load.f1_n_per_kmh,
            "f2_n_per_kmh2": self.road_load.f2_n_per_kmh2,
            "temperature_c": self.reference.temperature_c,
            "pressure_kpa": self.reference.pressure_kpa,
            "standard": self.reference.name,
            "corrections": list(self.applied),
            "notes": list(self.notes),
            "inputs": dict(self.inputs),
        }


def _given(x: Any) -> bool:
    return x is not None and bool(np.isfinite(float(x)))


@dataclass
class _CorrectionLog:
    """What :func:`correct_to_reference` records while it goes: the corrections applied (names of
    :data:`CORRECTIONS`), one note per skipped correction or remark, and the measured inputs used
    (units in the keys), each in the order the steps add them."""

    applied: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    inputs: dict[str, Any] = field(default_factory=dict)


def correct_to_reference(
    as_driven: RoadLoad,
    *,
    reference: ReferenceConditions | str = GTR15,
    ambient_temperature_c: float | None = None,
    ambient_pressure_kpa: float | None = None,
    test_mass_kg: float | None = None,
    mass_before_kg: float | None = None,
    mass_after_kg: float | None = None,
    wind_method: WindMethod | None = None,
    wind_speed_mps: float | None = None,
    k0_per_k: float = K0_DEFAULT_PER_K,
    wind_source: str | None = None,
    crosswind_sq_mps2: float | None = None,
    yaw_drag_per_rad2: float | None = None,
    yaw_drag_source: str | None = None,
) -> ReferenceCorrection:
    """Correct an as-driven road load to reference conditions, GTR 15 §4.5.5.1.

    F* = ((f0 − w1 − K1) + f1·v)·(1 + K0·(T − 20)) + K2·f2·v², each term from its function above.
    Inputs (None or NaN = not measured):

    - ``ambient_temperature_c`` (°C) and ``ambient_pressure_kpa`` (kPa): mean ambient values of
      the coastdowns. K2 needs both; the rolling-resistance factor needs the temperature.
    - ``test_mass_kg`` (TM) and ``mass_before_kg`` / ``mass_after_kg`` (the weighings that give
      m_av). With one weighing only, m_av is that mass and a note says so.
    - ``wind_method``: ``"stationary"`` with ``wind_speed_mps`` = v_w (see
      :func:`stationary_wind_speed_mps`), or ``"on_board"`` (w1 = 0, recorded as applied);
      ``wind_source`` (free text, e.g. ``"drives.yml"``) is recorded with the wind input.
    - ``crosswind_sq_mps2`` (E[c²] of the runs, (m/s)²) and ``yaw_drag_per_rad2`` (the
      vehicle's drag rise with the yaw angle, 1/rad²; ``yaw_drag_source`` says where it comes
      from): beyond GTR 15, the crosswind's drag rise :func:`crosswind_drag_rise_n` is removed
      from f0 with w1 (part of the ``wind`` correction). Either None: not removed.

    K1 and w1 are computed from the as-driven f0 and f2, as in the regulation's formula.
    Returns a :class:`ReferenceCorrection`; skipped corrections are listed in its ``notes``.

    Steps: the ambient factors K2 and 1 + K0·(T − 20) (:func:`_ambient_factors`), the test-mass
    correction K1 (:func:`_test_mass_k1_n`), the wind correction w1 (:func:`_wind_w1_n`), then
    the corrected coefficients.
    """
    ref = reference_conditions(reference) if isinstance(reference, str) else reference
    f0, f1, f2 = as_driven.f0_n, as_driven.f1_n_per_kmh, as_driven.f2_n_per_kmh2
    log = _CorrectionLog()
    k2, rr = _ambient_factors(ambient_temperature_c, ambient_pressure_kpa, k0_per_k, ref, log)
    k1 = _test_mass_k1_n(f0, test_mass_kg, mass_before_kg, mass_after_kg, log)
    w1 = _wind_w1_n(f2, wind_method, wind_speed_mps, wind_source, log)
    wc = _crosswind_n(f2, crosswind_sq_mps2, yaw_drag_per_rad2, yaw_drag_source, log,
                      wind_source)
    corrected = replace(
        as_driven,
        f0_n=float((f0 - w1 - wc - k1) * rr),
        f1_n_per_kmh=float(f1 * rr),
        f2_n_per_kmh2=float(k2 * f2),
    )
    return ReferenceCorrection(
        road_load=corrected,
        as_driven=as_driven,
        reference=ref,
        applied=tuple(c for c in CORRECTIONS if c in log.applied),
        inputs=log.inputs,
        factors={"k2": k2, "rolling_resistance_factor": rr, "k1_n": k1, "w1_n": w1,
                 "crosswind_n": wc},
        notes=tuple(log.notes),
    )


def _ambient_factors(
    temperature_c: float | None, pressure_kpa: float | None, k0_per_k: float,
    ref: ReferenceConditions, log: _CorrectionLog,
) -> tuple[float, float]:
    """The air-density correction K2 (needs the mean ambient temperature, °C, and pressure, kPa)
    and the rolling-resistance factor 1 + K0·(T − 20) (needs the temperature), both
    dimensionless; 1 for a correction whose input is not measured (and a note says so)."""
    k2, rr = 1.0, 1.0
    has_t, has_p = _given(temperature_c), _given(pressure_kpa)
    if has_t and has_p:
        k2 = air_density_correction_k2(temperature_c, pressure_kpa, ref)
        log.applied.append("air_density")
    else:
        missing = " and ".join(
            n for n, ok in (("temperature", has_t), ("pressure", has_p)) if not ok
        )
        log.notes.append(
            f"air_density not applied: no ambient {missing} measured (K2 needs both); "
            "f2 is as driven"
        )
    if has_t:
        log.inputs["ambient_temperature_c"] = float(temperature_c)
        log.inputs["k0_per_k"] = float(k0_per_k)
        rr = rolling_resistance_temperature_factor(temperature_c, k0_per_k, ref)
        log.applied.append("rolling_resistance_temperature")
    else:
        log.notes.append("rolling_resistance_temperature not applied: no ambient temperature "
                         "measured")
    if has_p:
        log.inputs["ambient_pressure_kpa"] = float(pressure_kpa)
    return k2, rr


def _test_mass_k1_n(
    f0_n: float, test_mass_kg: float | None, mass_before_kg: float | None,
    mass_after_kg: float | None, log: _CorrectionLog,
) -> float:
    """The test-mass correction K1, N, from TM and m_av (the mean of the weighings before and
    after the test, or the single one given, said in a note); 0 N without TM or a weighing."""
    masses = [m for m in (mass_before_kg, mass_after_kg) if _given(m)]
    if not (_given(test_mass_kg) and masses):
        missing = "test mass" if not _given(test_mass_kg) else "weighing before/after the test"
        log.notes.append(f"test_mass not applied: no {missing} given (K1 needs TM and m_av)")
        return 0.0
    m_av = average_mass_kg(masses[0], masses[-1])
    if len(masses) == 1:
        which = "before" if _given(mass_before_kg) else "after"
        log.notes.append(f"test_mass: m_av is the single weighing {which} the test ({m_av:g} kg)")
    k1 = mass_correction_k1_n(f0_n, test_mass_kg, m_av)
    log.inputs.update(test_mass_kg=float(test_mass_kg), average_mass_kg=m_av)
    log.applied.append("test_mass")
    return k1


def _wind_w1_n(
    f2_n_per_kmh2: float, wind_method: WindMethod | None, wind_speed_mps: float | None,
    wind_source: str | None, log: _CorrectionLog,
) -> float:
    """The wind correction w1, N: 0 N for on-board anemometry (applied), 3.6²·f2·v_w² for a
    stationary anemometer's v_w (m/s), 0 N without a wind speed (not applied, a note says so);
    an unknown ``wind_method`` is a :class:`ReferenceConditionsError`."""
    if wind_method == "on_board":
        log.inputs["wind_method"] = "on_board"
        log.applied.append("wind")
        log.notes.append(
            "wind: on-board anemometry, w1 = 0 (relative air speed already in the fit)"
        )
        return on_board_wind_correction_w1_n()
    if wind_method in (None, "stationary") and _given(wind_speed_mps):
        w1 = wind_correction_w1_n(f2_n_per_kmh2, wind_speed_mps)
        log.inputs.update(wind_method="stationary", wind_speed_mps=float(wind_speed_mps))
        if wind_source:
            log.inputs["wind_source"] = str(wind_source)
        log.applied.append("wind")
        return w1
    if wind_method not in (None, "stationary"):
        raise ReferenceConditionsError(
            f"wind_method must be 'stationary', 'on_board' or None, got {wind_method!r}"
        )
    log.notes.append(
        "wind not applied: no along-road wind speed measured; opposite-direction pairs cancel "
        "the wind to first order, the residual 3.6²·f2·v_w² stays in f0"
    )
    return 0.0


def _crosswind_n(
    f2_n_per_kmh2: float, crosswind_sq_mps2: float | None, yaw_drag_per_rad2: float | None,
    yaw_drag_source: str | None, log: _CorrectionLog, wind_source: str | None = None,
) -> float:
    """The crosswind drag rise removed from f0, N (:func:`crosswind_drag_rise_n`); 0 N when the
    crosswind or the yaw sensitivity is not given (and where it is, the inputs are recorded,
    with ``wind_source`` when w1 did not record it)."""
    if not (_given(crosswind_sq_mps2) and _given(yaw_drag_per_rad2)):
        return 0.0
    if float(yaw_drag_per_rad2) < 0:
        raise ReferenceConditionsError(
            f"yaw_drag_per_rad2 must be >= 0 (drag rise with the yaw angle, 1/rad^2), got "
            f"{yaw_drag_per_rad2!r}")
    wc = crosswind_drag_rise_n(f2_n_per_kmh2, float(crosswind_sq_mps2), float(yaw_drag_per_rad2))
    log.inputs.update(crosswind_rms_mps=float(np.sqrt(crosswind_sq_mps2)),
                      yaw_drag_per_rad2=float(yaw_drag_per_rad2))
    if wind_source:
        log.inputs.setdefault("wind_source", str(wind_source))
    if "wind" not in log.applied:
        log.applied.append("wind")
    src = f" ({yaw_drag_source})" if yaw_drag_source else ""
    log.notes.append(
        f"wind: crosswind drag rise {wc:.1f} N removed from f0 (rms crosswind "
        f"{np.sqrt(crosswind_sq_mps2):.2f} m/s, yaw drag k = {float(yaw_drag_per_rad2):g} "
        f"1/rad^2{src}; 3.6^2 f2 (k + 1/2) E[c^2], beyond GTR 15)")
    return wc


__all__ = [
    "CORRECTIONS",
    "GTR15",
    "K0_DEFAULT_PER_K",
    "KMH_PER_MPS",
    "PRESETS",
    "R_DRY_AIR_J_PER_KG_K",
    "SAE_J2263",
    "ReferenceConditions",
    "ReferenceConditionsError",
    "ReferenceCorrection",
    "WindMethod",
    "aerodynamic_drag_relative_air_n",
    "air_density_correction_k2",
    "along_road_headwind_mps",
    "average_mass_kg",
    "correct_to_reference",
    "crosswind_drag_rise_n",
    "mass_correction_k1_n",
    "on_board_reference_f2_n_per_kmh2",
    "on_board_wind_correction_w1_n",
    "reference_conditions",
    "relative_air_headwind_kmh",
    "rolling_resistance_temperature_factor",
    "stationary_wind_speed_mps",
    "wind_correction_w1_n",
]
