"""The drive replay node: every drive of the campaign replayed with the estimated parameters.

Orchestration only; the numerics are in :mod:`onroad.simulation.replay_intervals` (a drive's
intervals), :mod:`onroad.simulation.replay` (its energies), :mod:`onroad.simulation.drivetrain_loss`
(the in-gear loss) and :mod:`onroad.simulation.blending` (brake blending, lift-off
recuperation). What a drive is replayed with is fitted on the drives of the *other* folds
(k-fold by drive): no drive validates parameters fitted on itself.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from onroad.campaign_facts import flat_drives, station_winds
from onroad.pipelines.cycle_simulation.replay_inputs import (
    drives_without,
    without_charging_stops,
)
from onroad.pipelines.cycle_simulation.settings import (
    DriveRoadLoads,
    driven_mass,
    level_reference_road_loads,
    level_road_loads,
    regen_limit,
)
from onroad.simulation.blending import (
    BLEND_TABLE_COLUMNS,
    RegenBlend,
    braking_decel_mps2,
    estimate_blend,
    liftoff_force_n,
    recuperation_label,
)
from onroad.simulation.charging import CHARGING_COLUMNS
from onroad.simulation.conditions import reference_road_load
from onroad.simulation.drivetrain_loss import DrivetrainLoss, fit_drivetrain_loss, folds_by_drive
from onroad.simulation.loss_rows import loss_regressors
from onroad.simulation.parameter_sets import MissingParameterError, build_setup
from onroad.simulation.powertrain import simulate
from onroad.simulation.replay import (
    estimate_idle_power_w,
    loss_fold_ranges,
    replay_drive,
    summarise_replay,
)
from onroad.simulation.replay_intervals import DriveIntervals, ReplayError, prepare_drive
from onroad.simulation.replay_wind import wind_options
from onroad.simulation.shaft_torque import on_shaft_torque_axis, power_scale_of
from onroad.simulation.speed_scale import can_speed_scale
from onroad.simulation.vehicle_setup import VehicleSetup

log = logging.getLogger(__name__)

DRIVE_REPLAY_COLUMNS = ("drive", "measured_kwh", "simulated_kwh", "error_pct", "grade_source",
                        "in_headline")
"""Columns of ``07_model_output/drive_replay.csv`` (results contract, with its "Additions")."""
DRIVETRAIN_KEYS = ("gearbox_efficiency", "gearbox_drag_nm", "gearbox_drag_nm_per_krpm",
                   "rotor_inertia_kgm2", "min_efficiency")
"""Simulation keys that ``replay`` may override."""


@dataclass(frozen=True)
class Fitted:
    """What one fold's drives are replayed with."""

    loss: DrivetrainLoss | None
    blend: RegenBlend | None
    blend_note: str
    train: tuple[str, ...]


def drive_liftoff_force_n(prep: DriveIntervals, setup: VehicleSetup,
                          options: Mapping[str, Any]) -> float:
    """The drive's lift-off recuperation at the wheels from its own log, N
    (:func:`onroad.simulation.blending.liftoff_force_n`): the most negative wheel force of the
    logged motor torque in gear without the brake, above ``liftoff_min_speed_kmh`` (default 30,
    where regeneration has not faded yet), at least ``liftoff_guard_intervals`` (default 10)
    away from braking, neutral and gear changes (the brake flag and the torque are sampled
    apart). A drive with free decelerations (accelerator released) shows its setting; one
    without shows a lower bound, which is all it regenerated without the brake."""
    ratio = np.asarray(setup.gear_ratios, dtype=float)[prep.gear - 1]
    force = prep.motor_torque_nm * ratio / setup.wheel_radius_m
    ok = prep.kin.speed_kmh >= float(options.get("liftoff_min_speed_kmh", 30.0))
    guard = int(options.get("liftoff_guard_intervals", 10))
    if prep.neutral is not None:
        ok &= ~_near(prep.neutral, guard)
    if prep.braking is not None:  # the brake flag and the torque are sampled apart: keep away
        ok &= ~_near(prep.braking, guard)
    ok &= ~_near(np.r_[False, np.diff(prep.gear) != 0], guard)
    return liftoff_force_n(force, ok, options)


def _near(mask: np.ndarray, guard: int) -> np.ndarray:
    """True within ``guard`` intervals of any True of ``mask``."""
    m = np.asarray(mask, dtype=float)
    return np.convolve(m, np.ones(2 * guard + 1), mode="same") > 0


def blend_rows(prep: DriveIntervals, setup: VehicleSetup) -> pd.DataFrame:
    """Braking intervals (in gear, moving, a braking demand) of one drive with the logged and
    the demanded motor torque (``setup`` holds the drivetrain loss), for
    :func:`estimate_blend`: those with the brake pressed where the drive logs the brake, else
    every interval with a braking demand (none for a drive that logs no motor torque). Without
    a brake signal the share then holds the lift-off recuperation and the pedal's blending
    together, as the replay and the cycles apply it (to every braking demand:
    :func:`onroad.simulation.powertrain.simulate`); assuming all of it regenerated put
    brake-heavy drives 5-12 % low (an everyday-trips export)."""
    if prep.kin.dt_s.size == 0:
        return pd.DataFrame()
    res = simulate(prep.kin, setup, gear=prep.gear, braking=prep.braking, neutral=prep.neutral,
                   resistance_n=prep.resistance_n)
    s = res.series
    demand = s["motor_torque_nm"].to_numpy()
    braking = prep.braking if prep.braking is not None else demand < 0.0
    ok = braking & (prep.kin.speed_kmh > 0.0) & (demand < 0.0) & np.isfinite(prep.motor_torque_nm)
    if prep.neutral is not None:
        ok &= ~prep.neutral
    return pd.DataFrame({
        "decel_mps2": braking_decel_mps2(s["traction_force_n"].to_numpy(), setup.mass_kg,
                                         setup.rotating_mass_kg)[ok],
        "speed_kmh": prep.kin.speed_kmh[ok],
        "logged_torque_nm": prep.motor_torque_nm[ok],
        "demand_torque_nm": demand[ok],
        "motor_speed_radps": (s["motor_speed_rpm"].to_numpy() * np.pi / 30.0)[ok],
        "dt_s": prep.kin.dt_s[ok],
    })


def fit_for(train: list[str], prepared: Mapping[str, tuple[DriveIntervals, str]],
            setups: Mapping[str, VehicleSetup], regs: Mapping[str, pd.DataFrame],
            replay: Mapping[str, Any], fixed: Mapping[str, Any]) -> Fitted:
    """Drivetrain loss and brake blending fitted on the drives ``train``."""
    loss = None
    if str(replay.get("drivetrain_loss", "conf")) == "estimate":
        opts = dict(replay.get("drivetrain_loss_fit") or {})
        loss = fit_drivetrain_loss([regs[d] for d in train], opts, fixed)
    bopts = dict(replay.get("blending") or {})
    if str(bopts.get("method", "estimate")) != "estimate":
        return Fitted(loss, None, "not estimated (replay.blending.method)", tuple(train))
    frames: dict[str, pd.DataFrame] = {}
    for d in train:
        prep, run = prepared[d]
        setup = loss.apply(setups[run]) if loss is not None else setups[run]
        frames[d] = blend_rows(prep, setup)
    known = [f for d, f in frames.items() if prepared[d][0].in_headline and len(f)]
    n_known = sum(len(f) for f in known)
    if n_known >= int(bopts.get("min_intervals", 200)):
        use, note = known, f"estimated from {len(known)} drives with a grade source"
    else:
        use = [f for f in frames.values() if len(f)]
        note = (f"estimated from {len(use)} drives, also those without a grade source (too few "
                "braking intervals with a known grade)")
    blend = estimate_blend(use, bopts, source=note)
    if blend is None:
        note = "too few braking intervals: every braking torque regenerated within the limits"
    return Fitted(loss, blend, note, tuple(train))


def _with(setup: VehicleSetup, fitted: Fitted) -> VehicleSetup:
    s = fitted.loss.apply(setup) if fitted.loss is not None else setup
    return replace(s, regen=replace(s.regen, blend=fitted.blend))


def replay_drives(
    drives_primary: pd.DataFrame,
    vehicle: Mapping[str, Any],
    estimated: Mapping[str, Any],
    runs: Mapping[str, Mapping[str, Any]],
    simulation: Mapping[str, Any],
    replay: Mapping[str, Any],
    campaign_cases: Mapping[str, Any] | None = None,
    drives_meta: Mapping[str, Any] | None = None,
    power_calibration: Mapping[str, Any] | None = None,
    ingestion_report: pd.DataFrame | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Replay every drive of the campaign with the estimated parameters (validation without a
    lab) and compare with its measured battery energy.

    The drive's mode (its most frequent ``drive_mode``; ``fixed_mode`` when not known) selects
    the run, and so the shift strategy and the default road load; the road load follows the
    logged suspension level wherever an estimate for that level exists. Regeneration:
    ``replay.regeneration`` (power limit from vehicle.yml, else the campaign's), the brake
    blending estimated from the campaign, each drive's lift-off recuperation from its own log.
    The logged motor torque is divided by the campaign's ``power_calibration`` (the maps' torque
    axis, :mod:`onroad.simulation.shaft_torque`), the CAN speed by its scale against the GNSS
    speed (``replay.can_speed_scale``, :mod:`onroad.simulation.speed_scale`), and the drives
    are replayed at the mass they were driven at (:func:`driven_mass`). A drive whose log has
    no brake pedal (``ingestion_report``'s ``signals_missing``) brakes on every braking demand,
    and the blending is estimated over those (:func:`blend_rows`).
    Standby power: ``replay.idle_power_w`` (``estimate``: from the campaign). In-gear drivetrain
    loss: ``replay.drivetrain_loss`` (``estimate``: fitted). Loss and blending of a drive are
    fitted on the drives of the other folds (``drivetrain_loss_fit.folds``; ``cross_validate:
    false`` fits them on every drive). Drives that drives.yml declares flat (``road_grade:
    flat``) count as having a grade source.

    Returns ``(drive_replay, details, summary, regen_blending)``: the contract table, every
    per-drive diagnostic and the attribution, the overall error distribution (headline: the
    drives with a grade source) and the blending table fitted on every drive (for the cycles).

    Steps: the replay's simulation settings (:func:`_replay_simulation`), a parameter set per
    run (:func:`_setups`), every drive prepared with its road loads (:func:`_drive_road_loads`,
    :func:`_prepare`), the loss regressors, the fits of the folds (:func:`_fold_fits`), every
    drive replayed (:func:`_replay_rows`) and the tables (:func:`_tables`).
    """
    empty_blend = pd.DataFrame(columns=list(BLEND_TABLE_COLUMNS))
    if "altitude_smoothing" in replay:
        log.warning("replay.altitude_smoothing is no longer read: the grade is the altitude's "
                    "slope over replay.altitude_window_m of road (conf/base/"
                    "parameters_cycle_simulation.yml)")
    drives_primary, charged = without_charging_stops(drives_primary, replay.get("charging"))
    power_scale, scale_note = power_scale_of(power_calibration)
    log.info("replay: %s", scale_note)
    drives_primary = on_shaft_torque_axis(drives_primary, power_scale)
    speed_scale, speed_note = can_speed_scale(drives_primary, replay.get("can_speed_scale"))
    log.info("replay: %s", speed_note)
    if speed_scale != 1.0:
        drives_primary = drives_primary.assign(
            vehicle_speed_kmh=drives_primary["vehicle_speed_kmh"] / speed_scale)
    regen, regen_note = regen_limit(dict(replay.get("regeneration") or {}), vehicle, campaign_cases)
    sim = _replay_simulation(simulation, replay, regen, drives_primary)
    mass_kg, mass_note = driven_mass(vehicle)
    log.info("replay: %s", mass_note)
    setups = _setups(runs, {**dict(vehicle), "test_mass_kg": mass_kg}, sim)
    replay = {**dict(replay), "wind": wind_options(replay, vehicle)}
    no_brake = drives_without(ingestion_report, "brake_pedal_activated")
    if no_brake:
        log.info("replay: %d drive(s) log no brake pedal (%s): every braking demand counts as "
                 "braking, and the blending is estimated over them", len(no_brake),
                 ", ".join(sorted(no_brake)[:5]) + (" ..." if len(no_brake) > 5 else ""))
    prepared, notes = _prepare(drives_primary, setups, _drive_road_loads(estimated, runs, replay),
                               replay, flat_drives(drives_meta), sim, station_winds(drives_meta),
                               no_brake)
    if not prepared:
        log.warning("replay: no drive could be replayed")
        return (pd.DataFrame(columns=list(DRIVE_REPLAY_COLUMNS)), pd.DataFrame(),
                summarise_replay(pd.DataFrame(columns=["error_pct"])), empty_blend)
    opts = dict(replay.get("drivetrain_loss_fit") or {})
    fixed = {k: vehicle.get(k) for k in ("gearbox_efficiency", "gearbox_drag_nm")}
    regs = {d: loss_regressors(p, setups[r], opts) for d, (p, r) in prepared.items()}
    fits = _fold_fits(prepared, setups, regs, replay, fixed, opts)
    settings = {"idle_power_w": sim["idle_power_w"], "power_scale": power_scale,
                "mass_kg": mass_kg, "can_speed_scale": speed_scale,
                "regen_max_power_w": regen.get("max_power_w"),
                "regen_limit_source": regen_note}
    rows = _replay_rows(prepared, setups, fits, notes, settings,
                        dict(replay.get("recuperation") or {}))
    details = pd.DataFrame(rows)
    for col in CHARGING_COLUMNS:
        details[col] = details["drive"].map(charged[col]).fillna(0.0).astype(float)
    return _tables(details, fits.overall, empty_blend)


def _replay_simulation(simulation: Mapping[str, Any], replay: Mapping[str, Any],
                       regen: Mapping[str, Any], drives_primary: pd.DataFrame) -> dict[str, Any]:
    """The conf ``simulation`` block as the replay uses it: the regeneration limit ``regen``,
    ``replay``'s ``aux_power_w`` (W) and :data:`DRIVETRAIN_KEYS` where given, and the standby
    power ``idle_power_w``, W (:func:`_idle_power_w`)."""
    sim = {**dict(simulation), "regeneration": regen}
    if "aux_power_w" in replay:
        sim["aux_power_w"] = replay["aux_power_w"]
    sim["idle_power_w"] = _idle_power_w(replay, drives_primary)
    for key in DRIVETRAIN_KEYS:
        if replay.get(key) is not None:
            sim[key] = float(replay[key])
    return sim


def _idle_power_w(replay: Mapping[str, Any], drives_primary: pd.DataFrame) -> float:
    """The drivetrain standby power, W: ``replay.idle_power_w``, or with ``estimate`` the
    campaign's (:func:`estimate_idle_power_w`; 0 W where it has no idle sample)."""
    idle = replay.get("idle_power_w", 0.0)
    if idle == "estimate":
        idle = estimate_idle_power_w(drives_primary, float(replay.get("idle_max_abs_torque_nm", 2.0)))
        log.info("replay: drivetrain idle power estimated from the campaign: %.0f W", idle)
        idle = 0.0 if not np.isfinite(idle) else idle
    return float(idle)


def _drive_road_loads(estimated: Mapping[str, Any], runs: Mapping[str, Mapping[str, Any]],
                      replay: Mapping[str, Any]) -> DriveRoadLoads:
    """The estimated road loads per level (as driven and at reference conditions), each run's
    own at reference conditions, and ``replay.road_load_conditions`` (default ``drive``)."""
    return DriveRoadLoads(level_road_loads(estimated), level_reference_road_loads(estimated),
                          {r: reference_road_load((run.get("estimated") or {}).get("road_load"))
                           for r, run in runs.items()},
                          str(replay.get("road_load_conditions", "drive")))


@dataclass(frozen=True)
class _FoldFits:
    """The fits of :func:`fit_for`: ``overall`` on every drive, ``per_fold`` on the drives of
    the other folds (k-fold by drive; empty without ``cross_validated``), ``folds`` the fold
    per drive (-1 without cross-validation)."""

    overall: Fitted
    per_fold: Mapping[int, Fitted]
    folds: Mapping[str, int]
    cross_validated: bool

    def for_drive(self, drive: str) -> Fitted:
        """What ``drive`` is replayed with: its fold's fit, else the overall one."""
        fit = self.per_fold.get(self.folds[drive], self.overall)
        assert drive not in fit.train or not self.cross_validated  # never fitted on itself
        return fit


def _fold_fits(prepared: Mapping[str, tuple[DriveIntervals, str]],
               setups: Mapping[str, VehicleSetup], regs: Mapping[str, pd.DataFrame],
               replay: Mapping[str, Any], fixed: Mapping[str, Any],
               opts: Mapping[str, Any]) -> _FoldFits:
    """Drivetrain loss and brake blending fitted on every drive and, with ``cross_validate``
    (default true) and two drives or more, per fold of ``folds`` (default 5) on the others."""
    names = sorted(prepared)
    overall = fit_for(names, prepared, setups, regs, replay, fixed)
    cv = bool(opts.get("cross_validate", True)) and len(names) > 1
    folds = folds_by_drive(names, int(opts.get("folds", 5))) if cv else {d: -1 for d in names}
    fitted = {f: fit_for([d for d in names if folds[d] != f], prepared, setups, regs, replay,
                         fixed) for f in sorted(set(folds.values())) if cv}
    return _FoldFits(overall, fitted, folds, cv)


def _replay_rows(prepared: Mapping[str, tuple[DriveIntervals, str]],
                 setups: Mapping[str, VehicleSetup], fits: _FoldFits, notes: Mapping[str, str],
                 settings: Mapping[str, Any], rec: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row of diagnostics per drive (sorted by name), replayed with its fold's fit and its
    own lift-off recuperation (N; ``rec``: conf ``replay.recuperation``, the cap applied with
    ``cap_without_brake``); ``settings`` (standby power, regeneration limit) repeated per row."""
    rows = []
    for drive in tqdm(sorted(prepared), desc="replay", leave=False, disable=None):
        prep, rname = prepared[drive]
        fit = fits.for_drive(drive)
        liftoff = drive_liftoff_force_n(prep, setups[rname], rec)
        use_cap = bool(rec.get("cap_without_brake", True)) and np.isfinite(liftoff)
        r = replay_drive(prep, _with(setups[rname], fit), liftoff if use_cap else None)
        loss = fit.loss.as_dict() if fit.loss is not None else {}
        rows.append({
            **r, "drive_mode": rname, "run": rname, "fold": fits.folds[drive],
            "road_load_conditions": notes.get(drive, ""),
            "fit_drives": len(fit.train), **settings,
            "liftoff_force_n": liftoff,
            "recuperation": recuperation_label(liftoff, float(rec.get("off_below_n", 100.0))),
            "blending": fit.blend_note, **loss,
        })
    return rows


def _tables(details: pd.DataFrame, overall: Fitted, empty_blend: pd.DataFrame
            ) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """``(drive_replay, details, summary, regen_blending)`` from the per-drive rows: the summary
    with the overall drivetrain loss and the range of each loss parameter over the folds
    (``drivetrain_loss.<name>.fold_min`` / ``.fold_max``: where the folds disagree by more than
    the overall value, the campaign does not determine it, and the log says so), the blending
    table of the overall fit."""
    extra = {}
    if overall.loss is not None:
        extra = {f"drivetrain_loss.{k}": v for k, v in overall.loss.as_dict().items()
                 if isinstance(v, (int, float))}
        extra.update(loss_fold_ranges(details, extra))
    table = details[list(DRIVE_REPLAY_COLUMNS)].copy()
    blend = overall.blend.to_frame() if overall.blend is not None else empty_blend
    return table, details, summarise_replay(details, extra), blend


def _setups(runs: Mapping[str, Mapping[str, Any]], vehicle: Mapping[str, Any],
            sim: Mapping[str, Any]) -> dict[str, VehicleSetup]:
    everything = {p: "estimated" for p in ("road_load", "efficiency_map", "shift_strategy")}
    setups: dict[str, VehicleSetup] = {}
    for rname, run in runs.items():
        est = dict(run["estimated"])
        rl = est.get("road_load")
        if isinstance(rl, Mapping) and isinstance(rl.get("as_driven"), Mapping):
            est["road_load"] = {**dict(rl), **dict(rl["as_driven"])}  # the cycles' copy is at
        try:                                                          # reference conditions
            setups[rname] = build_setup(
                f"estimated:{rname}", everything, vehicle, est, {}, sim,
                str(run["drive_mode"]), hold_gear=run.get("hold_gear"),
            )
        except MissingParameterError as exc:
            log.warning("replay: drive mode %r cannot be replayed: %s", rname, exc)
    return setups


def _prepare(drives_primary: pd.DataFrame, setups: Mapping[str, VehicleSetup],
             conditions: DriveRoadLoads, replay: Mapping[str, Any], flat: set[str],
             sim: Mapping[str, Any], winds: Mapping[str, Mapping[str, Any]] | None = None,
             no_brake: set[str] | None = None,
             ) -> tuple[dict[str, tuple[DriveIntervals, str]], dict]:
    from onroad.cases import FIXED_MODE

    min_km = float(replay.get("min_distance_km", 0.0))
    out: dict[str, tuple[DriveIntervals, str]] = {}
    notes: dict[str, str] = {}
    for drive, d in drives_primary.groupby("drive", sort=True):
        modes = d["drive_mode"].dropna().astype(str)
        mode = modes.mode().iloc[0] if len(modes) else FIXED_MODE
        if mode not in setups:
            log.warning("replay: drive %s (mode %r): no parameters for that mode; skipped",
                        drive, mode)
            continue
        s = setups[mode]
        if str(drive) in (no_brake or set()) and "brake" in d:
            d = d.drop(columns="brake")  # not logged: no "never pressed" flag
        levels, default, notes[str(drive)] = conditions.for_drive(d, mode, s.road_load)
        try:
            prep = prepare_drive(d, default, levels, replay, s.n_gears, s.aux_power_w,
                                 flat=str(drive) in flat, idle_power_w=float(sim["idle_power_w"]),
                                 station_wind=(winds or {}).get(str(drive)))
        except ReplayError as exc:
            log.warning("replay: %s", exc)
            continue
        if float(np.sum(prep.kin.speed_kmh * prep.kin.dt_s) / 3600.0) < min_km:
            continue
        out[str(drive)] = (prep, mode)
    return out, notes
