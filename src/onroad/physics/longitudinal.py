"""Longitudinal vehicle dynamics (seed study section 2.2, equations 2.1-2.11 and 3.12-3.14).

Sum of forces at the wheels: F_trac = F_road(v) + F_climb + F_acc with
F_road = f0 + f1*v + f2*v^2 (v in km/h), F_climb = m*g*sin(alpha) and
F_acc = (m + m_rot) * a, where m_rot is the equivalent mass of the rotating parts.
"""

from __future__ import annotations

import numpy as np

from onroad.physics.road_load import RoadLoad, climbing_force_n
from onroad.physics.units import KMH_PER_MPS


def driven_distance_m(time_s: np.ndarray, speed_kmh: np.ndarray) -> np.ndarray:
    """Cumulative driven distance in m (trapezoidal integration of the speed), starting at 0."""
    t = np.asarray(time_s, dtype=float)
    v = np.nan_to_num(np.asarray(speed_kmh, dtype=float), nan=0.0).clip(min=0.0) / KMH_PER_MPS
    if t.size == 0:
        return np.zeros(0)
    step = np.diff(t) * 0.5 * (v[1:] + v[:-1])
    return np.concatenate(([0.0], np.cumsum(step)))


def traction_force_n(
    speed_kmh,
    acceleration_mps2,
    road_load: RoadLoad,
    mass_kg: float,
    rotating_mass_kg: float,
    grade_rad=0.0,
):
    """Traction force in N the drivetrain must deliver at the wheels (negative = braking/regen).

    Args:
        speed_kmh: vehicle speed, km/h.
        acceleration_mps2: dv/dt, m/s^2.
        road_load: the resistive quadratic (km/h based).
        mass_kg: vehicle test mass, kg (used for inertia and climbing).
        rotating_mass_kg: equivalent mass of rotating parts, kg (inertia only).
        grade_rad: road grade angle, rad (positive uphill).
    """
    v = np.asarray(speed_kmh, dtype=float)
    resist = np.where(v > 0.0, road_load.force_n(v), 0.0)
    return (
        resist
        + climbing_force_n(mass_kg, grade_rad)
        + (float(mass_kg) + float(rotating_mass_kg)) * np.asarray(acceleration_mps2, dtype=float)
    )


def wheel_to_motor(
    force_n, speed_kmh, gear_ratio, wheel_radius_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Motor torque (N m) and motor speed (1/min) for a wheel force and vehicle speed in a gear
    of overall ratio ``gear_ratio`` (no gearbox loss: apply it separately)."""
    ratio = np.asarray(gear_ratio, dtype=float)
    torque_nm = np.asarray(force_n, dtype=float) * wheel_radius_m / ratio
    wheel_radps = np.asarray(speed_kmh, dtype=float) / 3.6 / wheel_radius_m
    motor_rpm = wheel_radps * ratio * 60.0 / (2.0 * np.pi)
    return torque_nm, motor_rpm
