"""Wheel-to-motor steps of the backward simulation (:func:`onroad.simulation.powertrain.simulate`).

Steps 1 to 4 of :mod:`onroad.simulation.powertrain`: the traction force at the wheels, the motor
torque and speed in every gear (gearbox mesh efficiency, drag torque, torque gain and rotor
inertia included), the gear per interval and the motor's operating point in that gear.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from onroad.physics.longitudinal import traction_force_n, wheel_to_motor
from onroad.physics.road_load import RoadLoad
from onroad.physics.units import rpm_to_radps
from onroad.simulation.cycles import IntervalKinematics
from onroad.simulation.shift import select_gears

if TYPE_CHECKING:
    from onroad.simulation.vehicle_setup import VehicleSetup

_NO_ROAD_LOAD = RoadLoad(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MotorPoint:
    """The motor's operating point per interval in the gear in use.

    Attributes:
        gear: gear per interval, 1-based.
        torque_nm: motor torque, N m (0 in neutral).
        speed_rpm: motor speed, 1/min.
        omega_radps: motor speed, rad/s.
        mech_power_w: mechanical power ``torque_nm * omega_radps``, W (equation 3.18).
    """

    gear: np.ndarray
    torque_nm: np.ndarray
    speed_rpm: np.ndarray
    omega_radps: np.ndarray
    mech_power_w: np.ndarray


def traction_force_per_interval_n(
    kin: IntervalKinematics, setup: VehicleSetup, resistance_n: np.ndarray | None
) -> np.ndarray:
    """Traction force at the wheels per interval, N (equations 3.12-3.14).

    The road load is ``setup.road_load``, or the per-interval driving resistance
    ``resistance_n`` (N, applied while moving) where one is given."""
    v = kin.speed_kmh
    road_load = setup.road_load if resistance_n is None else _NO_ROAD_LOAD
    force = traction_force_n(
        v, kin.acceleration_mps2, road_load, setup.mass_kg, setup.rotating_mass_kg,
        kin.grade_rad,
    )
    if resistance_n is not None:
        force = force + np.where(v > 0.0, np.asarray(resistance_n, dtype=float), 0.0)
    return np.broadcast_to(np.asarray(force, dtype=float), (v.size,)).copy()


def motor_torque_speed_per_gear(
    kin: IntervalKinematics, setup: VehicleSetup, force_n: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Motor torque (N m) and speed (1/min) in every gear, shape ``(n_gears, n_intervals)``.

    The wheel torque through each ratio (equations 3.15-3.17), divided by the gearbox mesh
    efficiency when driving (times it when braking), times the torque gain, plus the gearbox
    drag torque while moving and the rotor-inertia torque ``J * j_g * a / r``."""
    v = kin.speed_kmh
    ratios = np.asarray(setup.gear_ratios, dtype=float)[:, None]
    torque_g, rpm_g = wheel_to_motor(force_n[None, :], v[None, :], ratios, setup.wheel_radius_m)
    eta_gb = setup.gearbox_efficiency
    torque_g = np.where(torque_g >= 0.0, torque_g / eta_gb, torque_g * eta_gb)
    n_k = rpm_g / 1000.0
    torque_g = torque_g * setup.torque_gain + (
        setup.gearbox_drag_nm + setup.gearbox_drag_nm_per_krpm * n_k
        + setup.gearbox_drag_nm_per_krpm2 * n_k * n_k
    ) * (v[None, :] > 0.0)
    if setup.rotor_inertia_kgm2:
        torque_g = torque_g + setup.rotor_inertia_kgm2 * ratios * (
            kin.acceleration_mps2[None, :] / setup.wheel_radius_m
        )
    return torque_g, rpm_g


def gear_per_interval(
    kin: IntervalKinematics, setup: VehicleSetup, torque_g_nm: np.ndarray, rpm_g: np.ndarray,
    braking: np.ndarray, gear: np.ndarray | None,
) -> np.ndarray:
    """Gear per interval (1-based): the imposed ``gear`` clipped to the vehicle's gears, else the
    shift strategy with hysteresis (:func:`onroad.simulation.shift.select_gears`)."""
    if gear is not None:
        return np.clip(np.asarray(gear, dtype=np.int64), 1, setup.n_gears)
    return select_gears(
        kin.speed_kmh, torque_g_nm, rpm_g, braking, setup.shift_strategy,
        setup.max_motor_speed_rpm,
    )


def motor_point(
    torque_g_nm: np.ndarray, rpm_g: np.ndarray, gears: np.ndarray, neutral: np.ndarray | None
) -> MotorPoint:
    """The operating point in the gear in use; no torque where ``neutral`` is True."""
    cols = np.arange(rpm_g.shape[1])
    torque = torque_g_nm[gears - 1, cols]
    rpm = rpm_g[gears - 1, cols]
    if neutral is not None:
        torque = np.where(np.asarray(neutral, dtype=bool), 0.0, torque)
    omega = rpm_to_radps(rpm)
    return MotorPoint(gears, torque, rpm, omega, torque * omega)
