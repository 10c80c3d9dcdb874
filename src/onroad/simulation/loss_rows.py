"""The regression rows of the drivetrain-loss fit (:mod:`onroad.simulation.drivetrain_loss`).

Per drive with a grade source, the in-gear driving intervals (moving, no brake, no shift
nearby, not neutral) are replayed without any drivetrain loss; each row is the mean over about
one second of eligible intervals of the logged motor torque less the torque that replay asks
for, with the regressors of the loss model (torque, motor speed, rotor acceleration, the gear's
wheel-to-motor lever, the road-load case and the vehicle speed).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.simulation.powertrain import simulate
from onroad.simulation.replay_intervals import DriveIntervals
from onroad.simulation.vehicle_setup import VehicleSetup

LOSS_COLUMNS = ("residual_nm", "t_pos_nm", "t_neg_nm", "n_krpm", "rotor_accel", "gear",
                "wheel_to_motor_m", "case", "speed_kmh", "logged_nm")
"""Columns of the regression rows (:func:`loss_regressors`)."""


def bare(setup: VehicleSetup) -> VehicleSetup:
    """``setup`` without any drivetrain loss (the demand as the road load sees it)."""
    return replace(setup, gearbox_efficiency=1.0, torque_gain=1.0, gearbox_drag_nm=0.0,
                   gearbox_drag_nm_per_krpm=0.0, gearbox_drag_nm_per_krpm2=0.0,
                   rotor_inertia_kgm2=0.0)


def loss_regressors(
    prepared: DriveIntervals, setup: VehicleSetup, options: Mapping[str, Any]
) -> pd.DataFrame:
    """The regression rows of one drive (columns :data:`LOSS_COLUMNS`); empty when the drive
    has no grade source (``grade_source == "none"``), logs no motor torque or has no eligible
    interval.

    Options (conf ``replay.drivetrain_loss_fit``): ``min_speed_kmh``, ``max_abs_accel_mps2``,
    ``shift_guard_intervals`` (intervals on each side of a gear change left out).
    """
    cols = list(LOSS_COLUMNS)
    if prepared.grade_source == "none" or prepared.kin.dt_s.size == 0:
        return pd.DataFrame(columns=cols)
    res = simulate(prepared.kin, bare(setup), gear=prepared.gear, neutral=prepared.neutral,
                   resistance_n=prepared.resistance_n)
    t_model = res.series["motor_torque_nm"].to_numpy()
    g = prepared.gear
    guard = int(options.get("shift_guard_intervals", 10))
    change = np.r_[False, np.diff(g) != 0]
    near_shift = np.convolve(change.astype(float), np.ones(2 * guard + 1), mode="same") > 0
    ok = (
        (prepared.kin.speed_kmh >= float(options.get("min_speed_kmh", 10.0)))
        & (np.abs(prepared.kin.acceleration_mps2) <= float(options.get("max_abs_accel_mps2", 2.0)))
        & ~near_shift
        & np.isfinite(prepared.motor_torque_nm)  # a drive that logs no torque: none
    )
    if prepared.neutral is not None:
        ok &= ~prepared.neutral
    if prepared.braking is not None:
        ok &= ~prepared.braking  # friction brakes may act: the logged torque is not the demand
    ratio = np.asarray(setup.gear_ratios, dtype=float)[g - 1]
    case = (np.full(g.size, "run", dtype=object) if prepared.road_load_case is None
            else np.asarray(prepared.road_load_case, dtype=object))
    frame = pd.DataFrame({
        "model_nm": t_model,
        "logged_nm": prepared.motor_torque_nm,
        "n_krpm": res.series["motor_speed_rpm"].to_numpy() / 1000.0,
        "rotor_accel": ratio * prepared.kin.acceleration_mps2 / setup.wheel_radius_m,
        "gear": g,
        "wheel_to_motor_m": setup.wheel_radius_m / ratio,
        "case": case,
        "speed_kmh": prepared.kin.speed_kmh,
        "dt_s": prepared.kin.dt_s,
    })
    return windows(frame, ok, int(options.get("window_intervals", 10)))


def windows(frame: pd.DataFrame, ok: np.ndarray, size: int) -> pd.DataFrame:
    """Means over consecutive windows of ``size`` eligible intervals in one gear and road-load
    case (incomplete windows dropped), as regression rows (:data:`LOSS_COLUMNS`).

    Averaging over ~1 s removes most of the noise of the speed derivative (a 10 Hz speed with
    0.03 km/h noise has ~0.1 m/s^2 of acceleration noise per interval), which would otherwise
    sit in the regressor and bias the fitted slopes low."""
    key = np.r_[True, (frame["gear"].to_numpy()[1:] != frame["gear"].to_numpy()[:-1])
                | (frame["case"].to_numpy()[1:] != frame["case"].to_numpy()[:-1])]
    run_id = np.cumsum(key | np.r_[True, ~ok[:-1]])  # a new run after any ineligible interval
    sel = frame[ok].assign(_run=run_id[ok])
    size = max(int(size), 1)
    sel["_k"] = sel.groupby("_run").cumcount() // size
    grp = sel.groupby(["_run", "_k"], sort=False)
    full = grp["dt_s"].transform("size") == size
    sel = sel[full.to_numpy()]
    if sel.empty:
        return pd.DataFrame(columns=list(LOSS_COLUMNS))
    num = ["model_nm", "logged_nm", "n_krpm", "rotor_accel", "wheel_to_motor_m", "speed_kmh"]
    g = sel.groupby(["_run", "_k"], sort=False)
    out = g[num].mean()
    out["gear"] = g["gear"].first()
    out["case"] = g["case"].first()
    m = out["model_nm"].to_numpy(float)
    return pd.DataFrame({
        "residual_nm": out["logged_nm"].to_numpy(float) - m,
        "t_pos_nm": np.maximum(m, 0.0), "t_neg_nm": np.minimum(m, 0.0),
        "n_krpm": out["n_krpm"].to_numpy(float), "rotor_accel": out["rotor_accel"].to_numpy(float),
        "gear": out["gear"].to_numpy(), "wheel_to_motor_m": out["wheel_to_motor_m"].to_numpy(float),
        "case": out["case"].to_numpy(), "speed_kmh": out["speed_kmh"].to_numpy(float),
        "logged_nm": out["logged_nm"].to_numpy(float),
    })
