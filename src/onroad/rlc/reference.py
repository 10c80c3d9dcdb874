"""Road-load pipelines: the results at reference conditions, in the units people and
dynamometers use, and placed among the EPA test cars (docs/road_load_reference_conditions.md).

:func:`reference_conditions_model` takes a case's as-driven model (the fit with its bootstrap
CIs) and adds to it:

* ``rounded`` and ``epa_units``: the as-driven coefficients rounded as GTR 15 Annex 4 §2.4 says
  and in EPA target units (A lbf, B lbf/mph, C lbf/mph²);
* ``reference_conditions``: the coefficients corrected with GTR 15 §4.5 to the configured
  standard (``gtr15`` | ``sae_j2263``) from the duration-weighted ambient means of the samples
  the fit used, the wind (drives.yml or on-board anemometer) and the vehicle's masses, with the
  corrections applied, a note for every one skipped, their inputs and factors, the rounded and
  EPA-unit forms, and the dynamometer set coefficients when ``reference/dyno_vehicle_loss.yml``
  gives the vehicle's loss on the rolls;
* ``plausibility``: the estimate corrected with the SAE J2263 preset (the EPA targets' 20 °C,
  98.21 kPa) among the EPA Test Car List's vehicles of similar test weight: percentiles of the
  force at the comparison speeds and a flag when it lies outside every comparable car.

Plain functions over dicts and frames (the node is wired in each case's pipeline).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

from onroad.physics.reference_conditions import correct_to_reference
from onroad.physics.reference_presets import K0_DEFAULT_PER_K
from onroad.physics.road_load import RoadLoad
from onroad.physics.road_load_units import dyno_set_coefficients, round_coefficients, to_epa_units
from onroad.rlc.ambient import (
    ambient_means,
    coverage_notes,
    segment_conditions,
    used_samples,
    wind_estimate,
)
from onroad.rlc.data import RlcData
from onroad.rlc.models import aggregate_points, fit_points

COEFFICIENTS = ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2")
EPA_LIST = "data/01_raw/reference/epa_test_car_list_2022_electric.csv"


def mass_during_test_kg(vehicle: Mapping[str, Any]) -> float:
    """The vehicle's mass while it was driven, kg: m_av, the mean of the weighings before and
    after the test (GTR 15 §4.2.1.6; one weighing alone when only one is given), else
    ``test_mass_kg``. The inertial and climbing forces use it; K1 then scales f0 to TM."""
    masses = [float(vehicle[k]) for k in ("test_mass_before_kg", "test_mass_after_kg")
              if vehicle.get(k) is not None]
    return sum(masses) / len(masses) if masses else float(vehicle["test_mass_kg"])


def coefficients(road_load: RoadLoad) -> dict[str, float]:
    return {k: float(getattr(road_load, k)) for k in COEFFICIENTS}


def unit_forms(road_load: RoadLoad) -> dict[str, Any]:
    """``rounded`` (GTR 15 §2.4) and ``epa_units`` of ``road_load``."""
    return {"rounded": coefficients(round_coefficients(road_load)),
            "epa_units": to_epa_units(road_load).to_contract_dict()}


def conditions_of(data: RlcData) -> pd.DataFrame:
    """The per-segment test conditions of a case: computed from its samples, or those a merged
    (compound) case brought from its levels (``extra["segment_conditions"]``)."""
    merged = data.extra.get("segment_conditions")
    if isinstance(merged, pd.DataFrame):
        return merged
    return segment_conditions(data.samples)


def fit_weights(data: RlcData, fit_params: Mapping[str, Any],
                vehicle: Mapping[str, Any] | None = None) -> pd.Series:
    """Samples per segment in the points the fit kept (speed range, not outliers)."""
    points = aggregate_points(data.contributions)
    fit = fit_points(points, fit_params, f"{data.method} case {data.case!r}", vehicle)
    return used_samples(data.contributions, points.loc[fit.inliers, "group"])


def yaw_drag(vehicle: Mapping[str, Any], params: Mapping[str, Any]) -> tuple[float | None, str]:
    """The vehicle's drag rise with the yaw angle k (1/rad², ``c_d(β) = c_d0·(1 + k·β²)``) and
    where it comes from: vehicle.yml ``yaw_drag_per_rad2`` (a wind-tunnel value), else the
    ASSUMED ``reference_conditions.yaw_drag_per_rad2``; None with ``crosswind_correction: false``."""
    if not bool(params.get("crosswind_correction", False)):
        return None, ""
    if vehicle.get("yaw_drag_per_rad2") is not None:
        return float(vehicle["yaw_drag_per_rad2"]), "vehicle.yml"
    value = params.get("yaw_drag_per_rad2")
    if value is None:
        return None, ""
    return float(value), "ASSUMED: vehicle.yml has no yaw_drag_per_rad2"


def _correct(road_load: RoadLoad, standard: str, means: Mapping[str, Any],
             wind: Mapping[str, Any], vehicle: Mapping[str, Any], k0: float,
             yaw: tuple[float | None, str] = (None, "")):
    return correct_to_reference(
        road_load, reference=standard,
        ambient_temperature_c=means["ambient_temperature_c"],
        ambient_pressure_kpa=means["ambient_pressure_kpa"],
        test_mass_kg=vehicle.get("test_mass_kg"),
        mass_before_kg=vehicle.get("test_mass_before_kg"),
        mass_after_kg=vehicle.get("test_mass_after_kg"),
        wind_method="stationary" if wind["wind_speed_mps"] is not None else None,
        wind_speed_mps=wind["wind_speed_mps"], k0_per_k=k0, wind_source=wind["wind_source"],
        crosswind_sq_mps2=wind.get("crosswind_sq_mps2"), yaw_drag_per_rad2=yaw[0],
        yaw_drag_source=yaw[1])


def dyno_block(target: RoadLoad, vehicle_loss: Mapping[str, Any]) -> dict[str, Any]:
    """Dynamometer set coefficients = target (at reference conditions) − the vehicle's loss on
    the rolls (``reference/dyno_vehicle_loss.yml``), SI, rounded and in EPA units."""
    loss = RoadLoad.from_mapping(dict(vehicle_loss))
    setting = dyno_set_coefficients(target, loss)
    return {**coefficients(setting), **unit_forms(setting),
            "vehicle_loss": coefficients(loss), "source": str(vehicle_loss.get("source") or "")}


def plausibility_block(estimate: RoadLoad, standard: str, test_mass_kg: float,
                       epa_cars: pd.DataFrame | None, params: Mapping[str, Any]) -> dict[str, Any]:
    """The estimate among the EPA test cars (:func:`onroad.reporting.plausibility.
    assess_plausibility`): ``status`` ``assessed`` with the percentiles, ranges and flag, or
    ``not_assessed`` with the reason (no list, too few comparable cars)."""
    from onroad.reporting.plausibility import (
        PlausibilityError,
        assess_plausibility,
        prepare_epa_test_car_list,
    )

    base = {"standard": standard, **coefficients(estimate), "test_mass_kg": float(test_mass_kg)}
    if epa_cars is None or len(epa_cars) == 0:
        return {**base, "status": "not_assessed",
                "reason": f"the EPA Test Car List ({EPA_LIST}) is not available"}
    window_lb = params.get("window_lb")
    window_fraction = float(params.get("window_fraction", 0.10))
    types = params.get("vehicle_types")
    speeds = [float(v) for v in params.get("speeds_kmh", (50.0, 100.0))]
    min_comparable = int(params.get("min_comparable", 5))
    try:
        cars = prepare_epa_test_car_list(epa_cars)
        res = assess_plausibility(
            estimate, test_mass_kg, cars, window_lb=window_lb, window_fraction=window_fraction,
            speeds_kmh=speeds, vehicle_types=types, min_comparable=min_comparable)
    except PlausibilityError as exc:
        return {**base, "status": "not_assessed", "reason": str(exc)}
    table = res.table
    forces = table[table["metric"].str.startswith("force_")]
    return {**base, "status": "assessed", "window_lb": window_lb,
            "window_fraction": None if window_lb is not None else window_fraction,
            "vehicle_types": list(types) if types else None, "speeds_kmh": speeds,
            "min_comparable": min_comparable, "etw_min_lb": res.etw_min_lb,
            "etw_max_lb": res.etw_max_lb, "n_comparable": res.n_comparable, "outside_range": res.outside_range,
            "percentiles": dict(zip(forces["metric"], forces["percentile"].astype(float),
                                    strict=True)),
            "metrics": table.to_dict("records")}


def reference_conditions_model(
    model: Mapping[str, Any], data: RlcData, vehicle: Mapping[str, Any],
    drives_meta: Mapping[str, Any] | None, epa_cars: pd.DataFrame | None,
    dyno_vehicle_loss: Mapping[str, Any] | None, params: Mapping[str, Any],
    fit_params: Mapping[str, Any],
) -> dict[str, Any]:
    """The case's ``road_load`` results file: the as-driven ``model`` with ``rounded``,
    ``epa_units``, ``reference_conditions`` and ``plausibility`` (module docstring).

    ``params`` (the ``reference_conditions`` block): ``standard`` (``gtr15`` | ``sae_j2263``),
    ``k0_per_k`` (1/K), ``wind_source`` (``auto`` | ``anemometer`` | ``drives_yml`` |
    ``none``), ``wind_without_heading`` (``expectation`` | ``none``), ``crosswind_correction``
    and ``yaw_drag_per_rad2`` (:func:`yaw_drag`) and ``plausibility`` (``standard``, ``window_fraction`` or ``window_lb``,
    ``speeds_kmh``, ``vehicle_types``, ``min_comparable``).
    """
    out = dict(model)
    as_driven = RoadLoad.from_mapping(dict(model))
    standard = str(params.get("standard", "gtr15"))
    k0 = float(params.get("k0_per_k", K0_DEFAULT_PER_K))
    weights = fit_weights(data, fit_params, vehicle)
    conditions = conditions_of(data)
    means = ambient_means(conditions, weights, data.sample_rate_hz)
    wind = wind_estimate(conditions, weights, drives_meta, str(params.get("wind_source", "auto")),
                         str(params.get("wind_without_heading", "expectation")))
    yaw = yaw_drag(vehicle, params)
    corr = _correct(as_driven, standard, means, wind, vehicle, k0, yaw)
    block = corr.to_contract_dict()
    block["notes"] = [*coverage_notes(means), *wind["notes"], *block["notes"]]
    block["inputs"].update(
        fit_duration_s=round(means["duration_s"], 1), temperature_coverage=means["temperature_coverage"],
        pressure_coverage=means["pressure_coverage"])
    if wind["headwind_by_direction_mps"] is not None:
        block["inputs"]["headwind_by_direction_mps"] = wind["headwind_by_direction_mps"]
    block["factors"] = dict(corr.factors)
    block.update(unit_forms(corr.road_load))
    if dyno_vehicle_loss:
        block["dyno_set"] = dyno_block(corr.road_load, dyno_vehicle_loss)
    out.update(unit_forms(as_driven))
    out["reference_conditions"] = block
    plaus = dict(params.get("plausibility") or {})
    p_standard = str(plaus.get("standard", "sae_j2263"))
    estimate = (corr.road_load if p_standard == standard
                else _correct(as_driven, p_standard, means, wind, vehicle, k0, yaw).road_load)
    out["plausibility"] = plausibility_block(estimate, p_standard, float(vehicle["test_mass_kg"]),
                                             epa_cars, plaus)
    return out


__all__ = [
    "COEFFICIENTS",
    "mass_during_test_kg",
    "coefficients",
    "unit_forms",
    "conditions_of",
    "fit_weights",
    "dyno_block",
    "yaw_drag",
    "plausibility_block",
    "reference_conditions_model",
]
