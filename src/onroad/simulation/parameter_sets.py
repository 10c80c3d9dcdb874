"""Build simulation parameter sets from the project's estimated and reference parameters.

A parameter set picks each of the three vehicle parameters of the seed study (road load,
efficiency maps per gear, shift strategy) from a *source*: ``estimated`` (the on-road pipelines)
or ``reference`` (the laboratory values in ``campaign_reference``). ``reference`` for all three
is the seed's laboratory simulation, ``estimated`` for all three its on-road one, and the
single-parameter variations of Table 5.11 take one parameter from ``estimated`` and the others
from ``reference``.

Documented assumptions (each is written to the set's ``notes`` and so to the outputs):

* the laboratory reference has motoring maps only; with regeneration on, the reference regen map
  is the motoring map mirrored to negative torque (eta_regen(n, -T) = eta_motoring(n, T));
* a reference without a shift strategy, or without a downshift rule (the dyno grid has only the
  boundary polylines), takes the missing part from the estimated strategy, so that part does not
  contribute to a difference between the sets.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.physics.road_load import RoadLoad
from onroad.simulation.loss_model import fit_gear_models, with_model_holes
from onroad.simulation.loss_model import settings as loss_model_settings
from onroad.simulation.vehicle_setup import RegenSettings, SimulationSetupError, VehicleSetup
from onroad.simulation.shift import ShiftStrategy

SOURCES = ("estimated", "reference")
PARAMETERS = ("road_load", "efficiency_map", "shift_strategy")


class MissingParameterError(SimulationSetupError):
    """A parameter set asks for a parameter that the inputs do not provide."""


def road_load_from(obj: Any, what: str) -> RoadLoad:
    """A :class:`RoadLoad` from a results-contract dict, a reference entry or a RoadLoad."""
    if isinstance(obj, RoadLoad):
        return obj
    if not isinstance(obj, Mapping):
        raise MissingParameterError(f"{what}: expected a road-load mapping, got {type(obj).__name__}")
    try:
        return RoadLoad.from_mapping(dict(obj))
    except ValueError as exc:
        raise MissingParameterError(f"{what}: {exc}") from None


MIRRORS = ("equal_loss", "equal_efficiency")
"""How a regen map is assumed from a motoring map (``simulation.reference_regen_map``)."""
REGENERATION_MODES = ("campaign", "off")
"""A parameter set's ``regeneration``: ``campaign`` (the conf's regeneration with the brake
blending estimated from the campaign) or ``off`` (the seed's set-up: positive torque only)."""


def mirrored_regen_table(motoring: pd.DataFrame, how: str = "equal_loss",
                         min_efficiency: float = 0.05) -> pd.DataFrame:
    """The assumed regen map of a motoring map (a lab reference has none).

    ``equal_loss`` (default): the same loss power at the mirrored torque, ``P_loss(n, -T) =
    P_loss(n, T)``, so ``eta_regen = 2 - 1/eta_motoring`` (copper, iron and friction losses do
    not depend on the sign of the torque to first order); ``equal_efficiency``: the same
    efficiency (the former assumption; it overstates regeneration at low load). Floored at
    ``min_efficiency``."""
    if how not in MIRRORS:
        raise SimulationSetupError(f"simulation.reference_regen_map must be one of {MIRRORS}, "
                                   f"got {how!r}")
    out = motoring.copy()
    out["motor_torque_nm"] = -out["motor_torque_nm"].astype(float)
    if how == "equal_loss":
        eta = out["efficiency"].astype(float).clip(lower=1e-6)
        out["efficiency"] = (2.0 - 1.0 / eta).clip(lower=min_efficiency)
    return out[out["motor_torque_nm"] < 0]


def regen_settings(block: Mapping[str, Any] | None, blend: Any = None) -> RegenSettings:
    """:class:`RegenSettings` from a conf block (``enabled``, ``max_torque_nm``,
    ``max_power_w``, ``min_speed_kmh``) and the brake blending (a
    :class:`onroad.simulation.blending.RegenBlend` or None)."""
    b = dict(block or {})
    max_power = b.get("max_power_w")
    return RegenSettings(
        enabled=bool(b.get("enabled", False)),
        max_torque_nm=None if b.get("max_torque_nm") is None else float(b["max_torque_nm"]),
        max_power_w=float("inf") if max_power is None else float(max_power),
        min_speed_kmh=float(b.get("min_speed_kmh", 0.0)),
        blend=blend if bool(b.get("enabled", False)) else None,
    )


def _maps_for(
    tables: Mapping[int, pd.DataFrame | None], n_gears: int, what: str
) -> tuple[EfficiencyLookup, ...]:
    out = []
    for g in range(1, n_gears + 1):
        t = tables.get(g)
        if t is None or len(t) == 0:
            raise MissingParameterError(
                f"{what}: no efficiency map for gear {g} (have gears {sorted(tables)}); the "
                "efficiency_map pipeline (or reference/efficiency_gear<N>.csv) must provide one"
            )
        out.append(EfficiencyLookup.from_table(t, name=f"{what} gear {g}"))
    return tuple(out)


@dataclass(frozen=True)
class _SetupRequest:
    """What :func:`build_setup` is asked for (its arguments, see there), shared by its steps."""

    name: str
    sources: Mapping[str, str]
    estimated: Mapping[str, Any]
    reference: Mapping[str, Any]
    simulation: Mapping[str, Any]
    drive_mode: str

    def source(self, parameter: str) -> Mapping[str, Any]:
        """The inputs (``estimated`` or ``reference``) that ``parameter`` is taken from."""
        return {"estimated": self.estimated, "reference": self.reference}[self.sources[parameter]]


def build_setup(
    name: str,
    sources: Mapping[str, str],
    vehicle: Mapping[str, Any],
    estimated: Mapping[str, Any],
    reference: Mapping[str, Any],
    simulation: Mapping[str, Any],
    drive_mode: str,
    hold_gear: int | None = None,
    blend: Any = None,
) -> VehicleSetup:
    """One parameter set.

    Steps: check the sources (:func:`_check_sources`); the regeneration switch and limits
    (:func:`_regen_for`); the road load (:func:`_road_load_for`); the efficiency maps per gear
    (:func:`_efficiency_maps_for`) and their outside-map loss models (:func:`_loss_models_for`);
    the shift strategy (:func:`_shift_strategy_for`); the vehicle's masses, radius and motor
    limits (:func:`_vehicle_quantities`) and the drivetrain settings of the conf block
    (:func:`_drivetrain_settings`). Each step returns the notes of its assumptions.

    Args:
        name: the set's name.
        sources: parameter -> ``estimated`` | ``reference`` for ``road_load``,
            ``efficiency_map``, ``shift_strategy``; optionally ``regeneration``:
            ``campaign`` (default: ``simulation.regeneration`` with ``blend``) or ``off``
            (the seed's set-up), and ``baseline`` (the set it is compared with).
        vehicle: the validated vehicle.yml dict (``test_mass_kg``, ``wheel_radius_m``,
            ``gear_ratios``, ``rotating_mass_effective_kg``, motor limits).
        estimated / reference: per source, ``road_load`` (mapping or RoadLoad),
            ``motoring`` {gear: table}, ``regen`` {gear: table}, ``shift_boundary`` (table or
            None), ``downshift_rule`` (dict or None); absent keys mean "not available".
        simulation: conf block: ``gearbox_efficiency``, ``gearbox_drag_nm``,
            ``gearbox_drag_nm_per_krpm``, ``rotor_inertia_kgm2``, ``aux_power_w``, ``idle_power_w``,
            ``min_efficiency``, ``outside_map_fallback``, ``outside_map_loss_model`` {...},
            ``regeneration`` {...}, ``fallback_hysteresis_kmh``.
        drive_mode: the drive mode (filters a reference shift table with ``drive_mode``).
        hold_gear: the mode never shifts and holds this gear (e.g. range mode in gear 2).
        blend: the brake blending estimated from the campaign (None: every braking torque is
            regenerated within the limits and above ``min_speed_kmh``).
    """
    req = _SetupRequest(name, sources, estimated, reference, simulation, drive_mode)
    _check_sources(req)
    ratios = tuple(float(r) for r in vehicle["gear_ratios"])
    regen, regen_notes = _regen_for(req, blend)
    road_load = _road_load_for(req)
    motoring, regen_maps, map_notes = _efficiency_maps_for(req, len(ratios), regen)
    fallback = str(simulation.get("outside_map_fallback", "loss_model"))
    lm_block = loss_model_settings(simulation.get("outside_map_loss_model"))
    motoring, regen_maps, models, model_notes = _loss_models_for(
        req, fallback, lm_block, motoring, regen_maps)
    strategy, shift_notes = _shift_strategy_for(req, len(ratios), hold_gear)
    notes = [*regen_notes, *map_notes, *model_notes, *shift_notes]
    return VehicleSetup(
        name=name, road_load=road_load, **_vehicle_quantities(vehicle, ratios),
        motoring_maps=motoring, regen_maps=regen_maps, shift_strategy=strategy,
        **_drivetrain_settings(simulation), outside_map_fallback=fallback,
        motoring_loss_models=models[0], regen_loss_models=models[1],
        loss_model_residual=str(lm_block["residual"]), regen=regen,
        notes=tuple(dict.fromkeys(notes)),
    )


def _check_sources(req: _SetupRequest) -> None:
    """Every parameter of :data:`PARAMETERS` names one of :data:`SOURCES`."""
    for p in PARAMETERS:
        if req.sources.get(p) not in SOURCES:
            raise SimulationSetupError(
                f"parameter set {req.name!r}: {p} source must be one of {SOURCES}, got "
                f"{req.sources.get(p)!r} (conf cycle_simulation.parameter_sets)"
            )


def _regen_for(req: _SetupRequest, blend: Any) -> tuple[RegenSettings, list[str]]:
    """The set's regeneration (its ``regeneration`` mode: the conf's, or off) and its notes."""
    mode = req.sources.get("regeneration", "campaign")
    mode = "off" if mode is False else "campaign" if mode is True else str(mode)
    if mode not in REGENERATION_MODES:
        raise SimulationSetupError(f"parameter set {req.name!r}: regeneration must be one of "
                                   f"{REGENERATION_MODES}, got {mode!r}")
    regen_block = dict(req.simulation.get("regeneration") or {})
    if mode == "off":
        regen_block["enabled"] = False
    regen = regen_settings(regen_block, blend)
    notes = []
    if regen.enabled and blend is None:
        notes.append("no brake blending estimated: every braking torque above "
                     f"{regen.min_speed_kmh:g} km/h is regenerated within the limits")
    elif regen.enabled:
        notes.append(f"brake blending {getattr(blend, 'source', 'estimated')}")
    return regen, notes


def _road_load_for(req: _SetupRequest) -> RoadLoad:
    """The road load of the set's ``road_load`` source (missing: :class:`MissingParameterError`)."""
    src = req.sources["road_load"]
    rl_src = req.source("road_load")
    if rl_src.get("road_load") is None:
        raise MissingParameterError(
            f"parameter set {req.name!r} ({req.drive_mode}): no {src} road-load model"
        )
    return road_load_from(rl_src["road_load"], f"{req.name} {src} road load")


def _efficiency_maps_for(
    req: _SetupRequest, n_gears: int, regen: RegenSettings
) -> tuple[tuple[EfficiencyLookup, ...], tuple[EfficiencyLookup | None, ...], list[str]]:
    """Motoring and regen maps per gear of the ``efficiency_map`` source, and the notes.

    The regen maps only with regeneration on (else None per gear); a gear without one takes
    its motoring map mirrored to negative torque (:func:`mirrored_regen_table`)."""
    src = req.sources["efficiency_map"]
    em_src = req.source("efficiency_map")
    what = f"{req.name} {src} efficiency map"
    motoring = _maps_for(em_src.get("motoring") or {}, n_gears, what + " (motoring)")
    regen_maps: tuple[EfficiencyLookup | None, ...] = (None,) * n_gears
    notes: list[str] = []
    if regen.enabled:
        regen_tables = dict(em_src.get("regen") or {})
        for g in range(1, n_gears + 1):
            if regen_tables.get(g) is None or len(regen_tables[g]) == 0:
                how = str(req.simulation.get("reference_regen_map", "equal_loss"))
                regen_tables[g] = mirrored_regen_table(
                    em_src["motoring"][g], how, float(req.simulation.get("min_efficiency", 0.05)))
                notes.append(
                    f"{src} gear {g} has no regen map: the motoring map "
                    f"mirrored to negative torque ({how.replace('_', ' ')}) is used"
                )
        regen_maps = _maps_for(regen_tables, n_gears, what + " (regen)")
    return motoring, regen_maps, notes


def _loss_models_for(
    req: _SetupRequest, fallback: str, lm_block: Mapping[str, Any],
    motoring: tuple[EfficiencyLookup, ...], regen_maps: tuple[EfficiencyLookup | None, ...],
) -> tuple[tuple[EfficiencyLookup, ...], tuple[EfficiencyLookup | None, ...], tuple, list[str]]:
    """With the ``loss_model`` fallback: the loss models per gear fitted to the maps (and, with
    ``hole_fill: model``, the maps with their holes filled from them); else no models.

    Returns ``(motoring, regen_maps, (motoring_models, regen_models), notes)``."""
    models: tuple = ((), ())
    notes: list[str] = []
    if fallback == "loss_model":
        models = fit_gear_models(motoring, regen_maps, lm_block)
        if lm_block["hole_fill"] == "model":
            motoring = tuple(with_model_holes(mp, md) for mp, md in zip(motoring, models[0]))
            regen_maps = tuple(mp if mp is None else with_model_holes(mp, md)
                               for mp, md in zip(regen_maps, models[1]))
        for g, m in enumerate(models[0]):
            if m is None:
                notes.append(f"{req.sources['efficiency_map']} gear {g + 1}: too few covered "
                             "nodes for a loss model: constant loss outside the map")
    return motoring, regen_maps, models, notes


def _shift_strategy_for(
    req: _SetupRequest, n_gears: int, hold_gear: int | None
) -> tuple[ShiftStrategy | None, list[str]]:
    """The shift strategy (None for one gear; a holding one with ``hold_gear``) and its notes.

    A source without a shift boundary, or without a downshift rule, takes the estimated one."""
    if n_gears <= 1:
        return None, []
    if hold_gear is not None:
        return ShiftStrategy.holding(int(hold_gear), source=f"{req.name}:hold_gear"), []
    src = req.sources["shift_strategy"]
    ss_src = req.source("shift_strategy")
    boundary, rule = ss_src.get("shift_boundary"), ss_src.get("downshift_rule")
    notes = []
    if boundary is None or len(boundary) == 0:
        boundary = req.estimated.get("shift_boundary")
        notes.append(f"no {src} shift boundary: estimated one used")
    if boundary is None or len(boundary) == 0:
        raise MissingParameterError(
            f"parameter set {req.name!r} ({req.drive_mode}): no shift boundary, estimated or "
            "reference, for a vehicle with several gears")
    if not rule:
        rule = req.estimated.get("downshift_rule")
        if src != "estimated":
            notes.append("reference has no downshift rule: the estimated rule is used")
    strategy = ShiftStrategy.from_tables(
        boundary,
        rule,
        drive_mode=req.drive_mode,
        fallback_hysteresis_kmh=float(req.simulation.get("fallback_hysteresis_kmh", 5.0)),
        source=f"{req.name}:{src}",
    )
    if not strategy.has_downshift_rule:
        notes.append(
            "no downshift rule or polyline: downshift at the upshift boundary minus "
            f"{strategy.fallback_hysteresis_kmh} km/h"
        )
    return strategy, notes


def _vehicle_quantities(vehicle: Mapping[str, Any], ratios: tuple[float, ...]) -> dict[str, Any]:
    """The :class:`VehicleSetup` fields of vehicle.yml: masses (kg), wheel radius (m), gear
    ratios and motor limits (N m, 1/min; absent: unlimited)."""
    rot = vehicle.get("rotating_mass_effective_kg", vehicle.get("rotating_mass_kg"))
    if rot is None:
        raise SimulationSetupError(
            "vehicle: neither rotating_mass_effective_kg nor rotating_mass_kg is given"
        )
    mass = vehicle.get("test_mass_kg") or vehicle.get("mass_kg")
    return {
        "mass_kg": float(mass),
        "rotating_mass_kg": float(rot),
        "wheel_radius_m": float(vehicle["wheel_radius_m"]),
        "gear_ratios": ratios,
        "max_motor_torque_nm": float(vehicle.get("max_motor_torque_nm") or np.inf),
        "max_motor_speed_rpm": float(vehicle.get("max_motor_speed_rpm") or np.inf),
    }


def _drivetrain_settings(simulation: Mapping[str, Any]) -> dict[str, float]:
    """The :class:`VehicleSetup` fields of the conf block: gearbox efficiency and drag (N m,
    N m per 1000 1/min), rotor inertia (kg m^2), auxiliary and idle power (W), efficiency floor."""
    return {
        "gearbox_efficiency": float(simulation.get("gearbox_efficiency", 1.0)),
        "gearbox_drag_nm": float(simulation.get("gearbox_drag_nm", 0.0)),
        "gearbox_drag_nm_per_krpm": float(simulation.get("gearbox_drag_nm_per_krpm", 0.0)),
        "rotor_inertia_kgm2": float(simulation.get("rotor_inertia_kgm2", 0.0)),
        "aux_power_w": float(simulation.get("aux_power_w", 0.0)),
        "idle_power_w": float(simulation.get("idle_power_w", 0.0)),
        "min_efficiency": float(simulation.get("min_efficiency", 0.05)),
    }
