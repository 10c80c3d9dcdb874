"""Drivetrain loss between the wheels and the logged motor torque, estimated from the campaign.

The coastdown road load is measured in neutral (wheel level) and the efficiency maps of equation
2.13 relate the battery to the *logged* motor torque; neither sees what lies between the two in
gear: the gearbox and final-drive losses (a mesh efficiency and a drag torque), the motor rotor's
inertia, and any gain/offset of the torque signal. A replay that ignores them underestimates the
motor torque in every driving interval. They can be found without a lab from the in-gear driving
of the campaign itself: per interval (in gear, moving, no brake, no shift nearby, grade known)

    T_logged - T_wheel/j = drag_nm + drag_nm_per_krpm * n/1000 + k * |T_wheel/j| + J * j * a / r

where ``T_wheel/j`` is the motor torque the estimated road load and inertia ask for,
``k = 1/eta_mesh - 1`` and ``J`` the rotor inertia. The fit is robust (soft-L1) with all
coefficients >= 0. For the replay the loss of a drive is fitted on the *other* drives
(leave-one-drive-out), so no drive validates parameters fitted on itself.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from onroad.simulation.powertrain import VehicleSetup, simulate
from onroad.simulation.replay import DriveIntervals

LOSS_COLUMNS = ("residual_nm", "one", "rpm_k", "abs_torque_nm", "rotor_accel")


@dataclass(frozen=True)
class DrivetrainLoss:
    """Estimated loss model: ``gearbox_efficiency`` (-), ``gearbox_drag_nm`` (N m),
    ``gearbox_drag_nm_per_krpm`` (N m per 1000 1/min), ``rotor_inertia_kgm2`` (kg m^2), and
    ``n_intervals`` used."""

    gearbox_efficiency: float = 1.0
    gearbox_drag_nm: float = 0.0
    gearbox_drag_nm_per_krpm: float = 0.0
    rotor_inertia_kgm2: float = 0.0
    n_intervals: int = 0

    def apply(self, setup: VehicleSetup) -> VehicleSetup:
        """``setup`` with this loss model."""
        return replace(
            setup,
            gearbox_efficiency=self.gearbox_efficiency,
            gearbox_drag_nm=self.gearbox_drag_nm,
            gearbox_drag_nm_per_krpm=self.gearbox_drag_nm_per_krpm,
            rotor_inertia_kgm2=self.rotor_inertia_kgm2,
        )

    def as_dict(self) -> dict[str, float]:
        return {
            "gearbox_efficiency": self.gearbox_efficiency,
            "gearbox_drag_nm": self.gearbox_drag_nm,
            "gearbox_drag_nm_per_krpm": self.gearbox_drag_nm_per_krpm,
            "rotor_inertia_kgm2": self.rotor_inertia_kgm2,
            "loss_fit_intervals": float(self.n_intervals),
        }


def loss_regressors(
    prepared: DriveIntervals, setup: VehicleSetup, options: Mapping[str, Any]
) -> pd.DataFrame:
    """The regression rows of one drive (columns :data:`LOSS_COLUMNS`); empty when the drive
    has no usable grade (``grade_source == "none"``) or no eligible interval.

    Options (conf ``replay.drivetrain_loss_fit``): ``min_speed_kmh``, ``max_abs_accel_mps2``,
    ``shift_guard_intervals`` (intervals on each side of a gear change left out).
    """
    cols = list(LOSS_COLUMNS)
    if prepared.grade_source == "none" or prepared.kin.dt_s.size == 0:
        return pd.DataFrame(columns=cols)
    bare = replace(setup, gearbox_efficiency=1.0, gearbox_drag_nm=0.0,
                   gearbox_drag_nm_per_krpm=0.0, rotor_inertia_kgm2=0.0)
    res = simulate(prepared.kin, bare, gear=prepared.gear, neutral=prepared.neutral,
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
    )
    if prepared.neutral is not None:
        ok &= ~prepared.neutral
    if prepared.braking is not None:
        ok &= ~prepared.braking  # friction brakes may act: the logged torque is not the demand
    ratio = np.asarray(setup.gear_ratios, dtype=float)[g - 1]
    return pd.DataFrame({
        "residual_nm": (prepared.motor_torque_nm - t_model)[ok],
        "one": np.ones(int(ok.sum())),
        "rpm_k": (res.series["motor_speed_rpm"].to_numpy() / 1000.0)[ok],
        "abs_torque_nm": np.abs(t_model)[ok],
        "rotor_accel": (ratio * prepared.kin.acceleration_mps2 / setup.wheel_radius_m)[ok],
    })


def fit_drivetrain_loss(frames: Sequence[pd.DataFrame], options: Mapping[str, Any]) -> DrivetrainLoss:
    """Robust non-negative fit of the loss model over the rows of ``frames``.

    Options: ``f_scale_nm`` (soft-L1 scale, N m), ``min_intervals`` (fewer rows: no loss,
    an all-zero model), ``max_efficiency_loss`` (upper bound of ``1 - eta_mesh``).
    """
    rows = [f for f in frames if len(f)]
    data = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame(columns=list(LOSS_COLUMNS))
    if len(data) < int(options.get("min_intervals", 200)):
        return DrivetrainLoss(n_intervals=len(data))
    x = data[["one", "rpm_k", "abs_torque_nm", "rotor_accel"]].to_numpy(float)
    y = data["residual_nm"].to_numpy(float)
    k_max = 1.0 / (1.0 - float(options.get("max_efficiency_loss", 0.1))) - 1.0
    lo = np.zeros(4)
    hi = np.array([np.inf, np.inf, k_max, np.inf])
    start = np.clip(np.linalg.lstsq(x, y, rcond=None)[0], lo, np.minimum(hi, 1e6))
    fit = least_squares(lambda c: x @ c - y, start, bounds=(lo, hi), loss="soft_l1",
                        f_scale=float(options.get("f_scale_nm", 2.0)))
    d0, d1, k, j = (float(c) for c in fit.x)
    return DrivetrainLoss(1.0 / (1.0 + k), d0, d1, j, len(data))
