"""Validation without a lab: replay recorded drives and compare with measured battery energy.

For one drive of ``drives_primary`` the recorded speed trace (and the grade from the IMU pitch,
where known) is driven through the simulation with the estimated parameters, and the simulated
battery energy is compared with the measured ``integral(U * I dt)``. The auxiliary power is the
measured one (``aux_power_w``) on both sides, so it cancels; where it is not logged the constant
of the conf is used and the drive says so. Samples inside a dropout (``gap``) and intervals that
touch one are skipped and counted; no value is interpolated across a gap.

The error is split without any reference by a telescoping chain of replays that replace one
modelled quantity after the other by what was measured on the same drive:

* ``simulated``: speed trace -> estimated road load -> estimated shift strategy -> maps;
* ``measured_gear``: the same with the logged gear instead of the shift strategy;
* ``measured_power``: the logged motor torque and speed (so the logged gear) through the
  estimated maps: only the efficiency maps are modelled;
* ``measured``: the logged battery energy.

``error_shift_strategy_pct = (simulated - measured_gear) / measured``, ``error_road_load_pct =
(measured_gear - measured_power) / measured`` (road load, masses, grade, regeneration limits:
everything between the speed trace and the motor shaft) and ``error_efficiency_map_pct =
(measured_power - measured) / measured`` add up to ``error_pct``; the largest in magnitude is
the drive's dominant parameter.

A drive's valid intervals and logged signals are prepared by
:func:`onroad.simulation.replay_intervals.prepare_drive`; this module replays them
(:func:`replay_drive`, energies in kWh, error terms in %), estimates the drivetrain standby power
from the campaign (:func:`estimate_idle_power_w`, W) and summarises the errors over the drives
(:func:`summarise_replay`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.simulation.electrical_power import electrical_power_w
from onroad.simulation.powertrain import J_PER_KWH, simulate
from onroad.simulation.replay_intervals import HEADLINE_GRADE_SOURCES, DriveIntervals
from onroad.simulation.replay_signals import (
    standstill_power_w,  # noqa: F401  (public here before it moved to replay_signals)
)
from onroad.simulation.vehicle_setup import VehicleSetup

log = logging.getLogger(__name__)

ATTRIBUTION = ("shift_strategy", "road_load", "efficiency_map")


def replay_drive(prepared: DriveIntervals, setup: VehicleSetup,
                 liftoff_force_n: float | None = None) -> dict[str, Any]:
    """Replay one prepared drive with the parameter set ``setup`` (see the module docstring)
    and return its energies, error terms and diagnostics. ``liftoff_force_n``: the drive's
    lift-off recuperation at the wheels (N; None = no cap on regeneration without the brake)."""
    p = prepared
    kin, dt = p.kin, p.kin.dt_s
    kw = dict(braking=p.braking, neutral=p.neutral, aux_power_w=p.aux_power_w,
              resistance_n=p.resistance_n, liftoff_force_n=liftoff_force_n)
    sim = simulate(kin, setup, **kw)
    sim_gear = simulate(kin, setup, gear=p.gear, **kw)
    p_meas_elec, _, out_m, _ = electrical_power_w(setup, p.gear - 1, p.motor_speed_rpm,
                                                  p.motor_torque_nm)
    e_meas = float(np.sum(p.battery_power_w * dt) / J_PER_KWH)
    torque_logged = bool(np.isfinite(p.motor_torque_nm).any())  # else no attribution by the map
    e_power = (float(np.sum((p_meas_elec + p.aux_power_w) * dt) / J_PER_KWH) if torque_logged
               else np.nan)
    e_sim, e_gear = sim.summary["energy_kwh"], sim_gear.summary["energy_kwh"]
    denom = e_meas if abs(e_meas) > 1e-9 else np.nan
    terms = {
        "shift_strategy": (e_sim - e_gear) / denom * 100.0,
        "road_load": (e_gear - e_power) / denom * 100.0,
        "efficiency_map": (e_power - e_meas) / denom * 100.0,
    }
    finite_terms = {k: x for k, x in terms.items() if np.isfinite(x)}
    dominant = max(finite_terms, key=lambda k: abs(finite_terms[k])) if finite_terms else ""
    gear_sim = sim.series["gear"].to_numpy()
    p_mech_meas = p.motor_torque_nm * p.motor_speed_rpm * 2.0 * np.pi / 60.0
    return {
        "drive": p.name,
        "measured_kwh": e_meas,
        "simulated_kwh": e_sim,
        "error_pct": (e_sim - e_meas) / denom * 100.0,
        "measured_gear_kwh": e_gear,
        "measured_power_kwh": e_power,
        **{f"error_{k}_pct": x for k, x in terms.items()},
        "dominant_parameter": dominant,
        "distance_km": sim.summary["distance_km"],
        "duration_s": sim.summary["duration_s"],
        "aux_kwh": sim.summary["aux_kwh"],
        "aux_logged": p.aux_logged,
        "aux_source": p.aux_source,
        "grade_source": p.grade_source,
        "in_headline": p.in_headline,
        "wind_source": p.wind_source,
        "wind_drag_kwh": (float(np.sum(p.wind_drag_n * kin.speed_kmh / 3.6 * dt) / J_PER_KWH)
                          if p.wind_drag_n is not None else 0.0),
        "simulated_mech_positive_kwh": float(
            np.sum(np.maximum(sim_gear.series["mechanical_power_w"], 0) * dt) / J_PER_KWH
        ),
        "measured_mech_positive_kwh": float(np.sum(np.maximum(p_mech_meas, 0) * dt) / J_PER_KWH),
        "simulated_mech_negative_kwh": float(
            np.sum(np.minimum(sim_gear.series["mechanical_power_w"], 0) * dt) / J_PER_KWH
        ),
        "measured_mech_negative_kwh": float(np.sum(np.minimum(p_mech_meas, 0) * dt) / J_PER_KWH),
        "gear_agreement_pct": float(np.mean(gear_sim == p.gear) * 100.0) if dt.size else np.nan,
        "n_samples": p.n_samples,
        "n_gap_samples_skipped": p.n_gap_samples,
        "n_intervals": int(dt.size),
        "n_outside_map": int(sim.summary["n_outside_map"]),
        "n_outside_map_measured_power": int(out_m.sum()),
        "n_intervals_default_road_load": int(p.used_default_road_load.sum()),
    }


def estimate_idle_power_w(primary: pd.DataFrame, max_abs_torque_nm: float = 2.0) -> float:
    """Drivetrain standby power from the campaign itself, W: the median of battery power minus
    auxiliary power over the valid samples where the motor certainly delivers no torque (in
    neutral or at standstill, and ``|motor_torque_nm| <= max_abs_torque_nm``). NaN when no
    such sample exists."""
    p = primary
    ok = ~p["gap"].fillna(False).astype(bool) if "gap" in p else pd.Series(True, index=p.index)
    still = p["vehicle_speed_kmh"] <= 0.0
    if "neutral" in p:
        still = still | p["neutral"].fillna(False).astype(bool)
    idle = ok & still & (p["motor_torque_nm"].abs() <= max_abs_torque_nm)
    idle &= p["aux_power_w"].notna()  # only where the auxiliaries are logged
    net = (p["battery_power_w"] - p["aux_power_w"])[idle].dropna()
    return float(net.median()) if len(net) else float("nan")


def summarise_replay(
    per_drive: pd.DataFrame, extra: Mapping[str, float] | None = None
) -> pd.DataFrame:
    """Overall error distribution and which parameter dominates it, one row per statistic
    (``statistic``, ``value``, ``unit``), plus ``extra`` statistics (e.g. the estimated
    drivetrain loss). The dominant parameter (largest mean absolute error term) is the row
    ``dominant_parameter.<name>`` holding that mean."""
    cols = ["statistic", "value", "unit"]
    e = per_drive["error_pct"].astype(float) if "error_pct" in per_drive else pd.Series([])
    if len(e) == 0:
        return pd.DataFrame(columns=cols)
    total = per_drive["simulated_kwh"].sum() / per_drive["measured_kwh"].sum() - 1.0
    rows: list[tuple[str, float, str]] = [
        ("n_drives", len(e), "-"),
        ("mean_error_pct", e.mean(), "%"),
        ("mean_abs_error_pct", e.abs().mean(), "%"),
        ("std_error_pct", e.std(ddof=1) if len(e) > 1 else 0.0, "%"),
        ("p05_error_pct", e.quantile(0.05), "%"),
        ("median_error_pct", e.median(), "%"),
        ("p95_error_pct", e.quantile(0.95), "%"),
        ("max_abs_error_pct", e.abs().max(), "%"),
        ("total_energy_error_pct", total * 100.0, "%"),
    ]
    if "in_headline" in per_drive or "grade_source" in per_drive:
        known = (per_drive["in_headline"].astype(bool).to_numpy() if "in_headline" in per_drive
                 else per_drive["grade_source"].astype(str).isin(HEADLINE_GRADE_SOURCES).to_numpy())
        rows.append(("n_drives_headline", known.sum(), "-"))
        rows.append(("n_drives_grade_known", known.sum(), "-"))
        if known.any():
            rows.append(("headline_mean_abs_error_pct", e[known].abs().mean(), "%"))
            rows.append(("mean_abs_error_grade_known_pct", e[known].abs().mean(), "%"))
            rows.append(("mean_error_grade_known_pct", e[known].mean(), "%"))
        rows.append(("n_drives_no_grade", (~known).sum(), "-"))
        if (~known).any():
            rows.append(("mean_abs_error_no_grade_pct", e[~known].abs().mean(), "%"))
            rows.append(("mean_error_no_grade_pct", e[~known].mean(), "%"))
    shares = {}
    for p in ATTRIBUTION:
        col = per_drive[f"error_{p}_pct"].astype(float)
        shares[p] = float(col.abs().mean())
        rows.append((f"mean_abs_error_{p}_pct", shares[p], "%"))
        rows.append((f"mean_error_{p}_pct", col.mean(), "%"))
        rows.append((f"n_drives_dominated_by_{p}", (per_drive["dominant_parameter"] == p).sum(), "-"))
    top = max(shares, key=shares.get)
    rows.append((f"dominant_parameter.{top}", shares[top], "%"))
    rows += [(k, v, "-") for k, v in (extra or {}).items()]
    return pd.DataFrame([(k, float(v), u) for k, v, u in rows], columns=cols)


LOSS_FOLD_PARAMETERS = ("gearbox_efficiency", "torque_gain", "gearbox_drag_nm",
                        "rotor_inertia_kgm2")


def loss_fold_ranges(details: pd.DataFrame, overall: Mapping[str, float]) -> dict[str, float]:
    """``drivetrain_loss.<name>.fold_min`` / ``.fold_max``: the range of each fitted loss
    parameter over the folds (the per-drive values of ``details``). Where the folds disagree by
    more than the overall value (``overall``: ``drivetrain_loss.<name>``), the campaign does not
    determine the parameter well, and a warning says so."""
    out: dict[str, float] = {}
    for name in LOSS_FOLD_PARAMETERS:
        if name not in details or f"drivetrain_loss.{name}" not in overall:
            continue
        lo, hi = float(details[name].min()), float(details[name].max())
        out[f"drivetrain_loss.{name}.fold_min"], out[f"drivetrain_loss.{name}.fold_max"] = lo, hi
        value = abs(float(overall[f"drivetrain_loss.{name}"]))
        if hi - lo > value > 0:
            log.warning("replay: the folds' %s ranges %.4g..%.4g around %.4g: the campaign does "
                        "not determine it well (short or few drives, few speeds driven in two "
                        "gears)", name, lo, hi, value)
    return out
