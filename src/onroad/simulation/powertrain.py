"""Backward (speed-trace driven) energy simulation of a BEV drivetrain: seed study section 3.4.

Per interval of the trace (see :mod:`onroad.simulation.cycles`):

1. traction force at the wheels ``F_trac = F_drag(v) + F_climb + (m + m_rot) * a``
   (equations 3.12-3.14; :func:`onroad.physics.longitudinal.traction_force_n`);
2. motor torque and speed for every gear (equations 3.15-3.17;
   :func:`onroad.physics.longitudinal.wheel_to_motor`), with an optional gearbox model (mesh
   efficiency, drag torque) and rotor inertia (none reproduces the seed);
3. the gear from the shift strategy with hysteresis (:func:`onroad.simulation.shift.select_gears`);
4. mechanical power ``P_mech = M_motor * omega`` (equation 3.18);
5. electrical power through the efficiency map of that gear (bilinear lookup,
   :func:`onroad.simulation.electrical_power.electrical_power_w`,
   :class:`onroad.physics.efficiency_lookup.EfficiencyLookup`): ``P_elec = P_mech / eta`` when
   motoring (equation 3.19); when braking either nothing (regeneration off: the seed, positive
   torque only) or ``P_elec = P_regen * eta_regen`` with ``P_regen`` limited by the motor torque,
   a power limit and a minimum speed (the rest goes to the friction brakes);
6. plus the drivetrain standby power where the motor delivers no torque (``idle_power_w``,
   0 in the seed) and the auxiliary power, integrated with the interval durations to kWh (equation 3.20).

Outside the covered part of a map the lookup falls back to the nearest covered node, whose loss
power (below its torque) or efficiency is used (:mod:`onroad.simulation.map_fallback`); those
intervals are counted (``n_outside_map``). Efficiencies are floored at ``min_efficiency`` so a
poorly covered low-load corner cannot divide by ~0 (counted as ``n_efficiency_floored``).

The parameter set is :class:`onroad.simulation.vehicle_setup.VehicleSetup`; this module holds
:func:`simulate`, its per-interval power flow (W), the time series and the totals (kWh).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from onroad.simulation.blending import braking_decel_mps2, regen_torque_nm
from onroad.simulation.cycles import IntervalKinematics
from onroad.simulation.electrical_power import electrical_power_w
from onroad.simulation.operating_point import (
    MotorPoint,
    gear_per_interval,
    motor_point,
    motor_torque_speed_per_gear,
    traction_force_per_interval_n,
)
from onroad.simulation.vehicle_setup import VehicleSetup

J_PER_KWH = 3.6e6


@dataclass(frozen=True)
class SimulationResult:
    """Per-interval time series (``series``) and the totals (``summary``)."""

    series: pd.DataFrame
    summary: dict[str, float]


def simulate(
    kin: IntervalKinematics,
    setup: VehicleSetup,
    *,
    braking: np.ndarray | None = None,
    gear: np.ndarray | None = None,
    neutral: np.ndarray | None = None,
    aux_power_w: np.ndarray | None = None,
    resistance_n: np.ndarray | None = None,
    liftoff_force_n: float | None = None,
) -> SimulationResult:
    """Simulate the energy drawn from the battery over the intervals ``kin``.

    Steps: the traction force at the wheels, the motor torque and speed in every gear, the gear
    and the operating point in it (:mod:`onroad.simulation.operating_point`); the regenerative
    torque (:func:`_regen_torque_nm`); the electrical, auxiliary and battery power
    (:func:`_power_flow`); the time series (:func:`_series_frame`) and totals (:func:`_summary`).

    Args:
        kin: interval kinematics of the trace (time step from the data).
        setup: the parameter set.
        braking: brake applied per interval (downshift rule); default: traction force < 0.
        gear: imposed gear per interval (replay with the measured gear); default: strategy.
        neutral: True where the drivetrain is open (no motor power); default: never.
        aux_power_w: auxiliary power per interval, W; default: ``setup.aux_power_w``.
        resistance_n: driving resistance per interval, N, replacing ``setup.road_load`` (a
            replay whose suspension level, hence road load, changes along the drive).
        liftoff_force_n: the drive's lift-off recuperation at the wheels, N (replay): without
            the brake pedal the motor regenerates at most this; None = no such cap.
    """
    force_n = traction_force_per_interval_n(kin, setup, resistance_n)
    torque_g_nm, rpm_g = motor_torque_speed_per_gear(kin, setup, force_n)
    brk = force_n < 0.0 if braking is None else np.asarray(braking, dtype=bool)
    gears = gear_per_interval(kin, setup, torque_g_nm, rpm_g, brk, gear)
    point = motor_point(torque_g_nm, rpm_g, gears, neutral)
    regen_nm = _regen_torque_nm(kin, setup, point, force_n, brk, liftoff_force_n)
    flow = _power_flow(kin, setup, point, regen_nm, aux_power_w)
    return SimulationResult(
        _series_frame(kin, force_n, point, flow), _summary(kin, setup, force_n, point, flow)
    )


@dataclass(frozen=True)
class _PowerFlow:
    """Per-interval powers of one simulation, W (and the map diagnostics).

    Attributes:
        regen_mech_power_w: regenerated mechanical power at the motor (<= 0), W.
        friction_brake_power_w: braking power left to the friction brakes (<= 0), W.
        traction_power_w: electrical power of the drivetrain (idle power included), W.
        efficiency: effective efficiency used (NaN where no map was used).
        outside_map: operating point outside the map's covered cells.
        floored: efficiency floored at ``min_efficiency``.
        aux_power_w: auxiliary power, W; idle_power_w: standby power (already in
            ``traction_power_w``, for the total), W; battery_power_w: traction + aux, W.
        battery_energy_j: battery energy per interval, J.
    """

    regen_mech_power_w: np.ndarray
    friction_brake_power_w: np.ndarray
    traction_power_w: np.ndarray
    efficiency: np.ndarray
    outside_map: np.ndarray
    floored: np.ndarray
    aux_power_w: np.ndarray
    idle_power_w: np.ndarray
    battery_power_w: np.ndarray
    battery_energy_j: np.ndarray


def _regen_torque_nm(
    kin: IntervalKinematics, setup: VehicleSetup, point: MotorPoint, force_n: np.ndarray,
    braking: np.ndarray, liftoff_force_n: float | None,
) -> np.ndarray:
    """Regenerative motor torque per interval, N m (<= 0; zeros with regeneration off).

    The braking torque within the motor-torque, power and speed limits and the brake blending
    (:func:`onroad.simulation.blending.regen_torque_nm`), capped at the lift-off recuperation
    ``liftoff_force_n`` (N at the wheels) where one is given."""
    if not setup.regen.enabled:
        return np.zeros(point.torque_nm.size)
    t_max = setup.regen.max_torque_nm
    t_max = setup.max_motor_torque_nm if t_max is None else float(t_max)
    cap = None
    if liftoff_force_n is not None and np.isfinite(liftoff_force_n):
        ratios = np.asarray(setup.gear_ratios, dtype=float)
        cap = float(liftoff_force_n) * setup.wheel_radius_m / ratios[point.gear - 1]
    return regen_torque_nm(
        np.where(point.mech_power_w < 0.0, point.torque_nm, 0.0), point.omega_radps,
        kin.speed_kmh, braking_decel_mps2(force_n, setup.mass_kg, setup.rotating_mass_kg),
        braking, max_torque_nm=t_max, max_power_w=setup.regen.max_power_w,
        min_speed_kmh=setup.regen.min_speed_kmh, blend=setup.regen.blend, liftoff_cap_nm=cap)


def _power_flow(
    kin: IntervalKinematics, setup: VehicleSetup, point: MotorPoint, regen_torque: np.ndarray,
    aux_power_w: np.ndarray | None,
) -> _PowerFlow:
    """Regenerated, friction-brake, electrical (equation 3.19), auxiliary and battery power
    per interval, W, and the battery energy per interval, J (equation 3.20)."""
    n = point.torque_nm.size
    p_mech = point.mech_power_w
    p_regen_mech = regen_torque * point.omega_radps
    p_friction = np.where(p_mech < 0.0, p_mech - p_regen_mech, 0.0)
    p_elec, eta_used, outside, floored = electrical_power_w(
        setup, point.gear - 1, point.speed_rpm,
        np.where(p_mech > 0.0, point.torque_nm, regen_torque),
    )  # includes the idle power where the motor delivers no torque
    aux = np.full(n, float(setup.aux_power_w)) if aux_power_w is None else np.asarray(
        aux_power_w, dtype=float
    )
    idle = np.where((p_mech <= 0.0) & (regen_torque >= 0.0), float(setup.idle_power_w), 0.0)
    p_batt = p_elec + aux
    return _PowerFlow(p_regen_mech, p_friction, p_elec, eta_used, outside, floored, aux, idle,
                      p_batt, p_batt * kin.dt_s)


def _series_frame(
    kin: IntervalKinematics, force_n: np.ndarray, point: MotorPoint, flow: _PowerFlow
) -> pd.DataFrame:
    """The per-interval time series of :class:`SimulationResult` (units in the column names)."""
    return pd.DataFrame(
        {
            "time_s": kin.time_s,
            "dt_s": kin.dt_s,
            "speed_kmh": kin.speed_kmh,
            "acceleration_mps2": kin.acceleration_mps2,
            "grade_rad": kin.grade_rad,
            "traction_force_n": force_n,
            "gear": point.gear,
            "motor_speed_rpm": point.speed_rpm,
            "motor_torque_nm": point.torque_nm,
            "mechanical_power_w": point.mech_power_w,
            "regen_mechanical_power_w": flow.regen_mech_power_w,
            "friction_brake_power_w": flow.friction_brake_power_w,
            "efficiency": flow.efficiency,
            "outside_map": flow.outside_map,
            "traction_electrical_power_w": flow.traction_power_w,
            "aux_power_w": flow.aux_power_w,
            "battery_power_w": flow.battery_power_w,
            "cumulative_energy_kwh": np.cumsum(flow.battery_energy_j) / J_PER_KWH,
        }
    )


def _kwh(power_w: np.ndarray, dt_s: np.ndarray) -> float:
    """Energy of a per-interval power (W) over the interval durations (s), kWh."""
    return float(np.sum(power_w * dt_s) / J_PER_KWH)


def _summary(
    kin: IntervalKinematics, setup: VehicleSetup, force_n: np.ndarray, point: MotorPoint,
    flow: _PowerFlow,
) -> dict[str, float]:
    """The totals of :class:`SimulationResult`: energies (kWh), distance (km), duration (s) and
    the counts of the map, efficiency-floor, motor-limit and gear-change diagnostics."""
    v, dt = kin.speed_kmh, kin.dt_s
    distance_km = float(np.sum(v * dt) / 3600.0)
    energy_kwh = float(np.sum(flow.battery_energy_j) / J_PER_KWH)
    torque, rpm = point.torque_nm, point.speed_rpm
    return {
        "energy_kwh": energy_kwh,
        "distance_km": distance_km,
        "kwh_per_100km": energy_kwh / distance_km * 100.0 if distance_km > 0 else float("nan"),
        "traction_kwh": _kwh(flow.traction_power_w, dt),
        "regen_kwh": _kwh(np.minimum(flow.traction_power_w, 0.0), dt),
        "aux_kwh": _kwh(flow.aux_power_w, dt),
        "idle_kwh": _kwh(flow.idle_power_w, dt),
        "wheel_positive_kwh": _kwh(np.maximum(force_n, 0) * v / 3.6, dt),
        "wheel_negative_kwh": _kwh(np.minimum(force_n, 0) * v / 3.6, dt),
        "friction_brake_kwh": _kwh(flow.friction_brake_power_w, dt),
        "duration_s": float(np.sum(dt)),
        "n_intervals": int(v.size),
        "n_outside_map": int(np.sum(flow.outside_map)),
        "outside_map_energy_share_pct": _outside_share_pct(
            np.where(point.mech_power_w > 0.0, point.mech_power_w, flow.regen_mech_power_w),
            flow.outside_map, dt),
        "n_efficiency_floored": int(np.sum(flow.floored)),
        "n_over_torque": int(np.sum(np.abs(torque) > setup.max_motor_torque_nm * (1 + 1e-9))),
        "n_over_speed": int(np.sum(rpm > setup.max_motor_speed_rpm * (1 + 1e-9))),
        "n_gear_changes": int(np.sum(np.diff(point.gear) != 0)),
    }


def _outside_share_pct(p_motor_w: np.ndarray, outside: np.ndarray, dt_s: np.ndarray) -> float:
    """Share of the motor's mechanical energy (|T w| dt, motoring and regenerated), %, at
    operating points outside the map's covered cells (NaN without any)."""
    e = np.abs(np.nan_to_num(p_motor_w)) * dt_s
    total = float(e.sum())
    return float(e[np.asarray(outside, bool)].sum() / total * 100.0) if total > 0 else float("nan")
