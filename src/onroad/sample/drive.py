"""One simulated drive: the day (ambient, wind, drafting, the driver), the dynamics loop, and the
vectorised powertrain, battery, auxiliary load and body/vehicle states, as true 100 Hz traces
(no sensor errors yet)."""

from __future__ import annotations

from collections.abc import Mapping

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from onroad.physics.units import RPM_PER_RADPS
from onroad.sample.environment import (air_density_factor, climate_power_w, day_tables,
                                       rolling_factor)
from onroad.sample.levelling import LevellingRule
from onroad.sample.powertrain import BatteryModel, BrakeBlend, DrivetrainModel, MotorModel
from onroad.sample.road import make_road
from onroad.sample.scenarios import build_phases
from onroad.sample.shift import ShiftStrategy
from onroad.sample.simulate import DriveSimulator, VehicleDyn

LEVEL_NAMES = ("very_low", "low", "medium", "high")
EARTH_RADIUS_M = 6_371_000.0


@dataclass
class DriveTruth:
    """True traces of one drive. ``traces`` is a DataFrame at the internal step with columns
    ``time_s`` (since drive start), ``speed_kmh``, ``acceleration_mps2``, ``gear``, ``neutral``,
    ``motor_torque_nm`` (true electromagnetic), ``motor_speed_rpm``, ``accelerator_pedal_pct``,
    ``brake``, ``steering_wheel_angle_deg`` (true, without the sensor offset),
    ``curvature_per_m`` (road curvature in the driving direction), ``suspension_level``,
    ``grade_rad``, ``headwind_kmh``, ``crosswind_kmh`` (from the right positive),
    ``yaw_angle_deg`` and ``relative_air_speed_kmh`` (the relative air flow), ``drafting_share``
    (aerodynamic reduction behind a truck), ``rolling_force_n``, ``aero_force_n``,
    ``cornering_drag_n`` (the applied resistances without grade and brakes),
    ``drivetrain_loss_torque_nm``, ``friction_brake_force_n``, ``cruise_control``,
    ``road_position_m``, ``direction``, ``electrical_power_w`` (inverter DC), ``aux_power_w``
    (everything else on the HV bus, = the logged dcdc_power_hv), ``heating_power_w``,
    ``cooling_power_w``, ``battery_current_a``, ``battery_voltage_v``, ``soc_pct``,
    ``altitude_m``, ``latitude_deg``, ``longitude_deg``, ``spoiler_level``,
    ``air_intake_level_1_pct``, ``air_intake_level_2_pct``. ``conditions`` holds the drive's
    day: ambient, wind, mass, recuperation, heating (see docs/sample_campaign.md)."""

    name: str
    spec: dict
    start_unix_s: float
    drive_mode: str
    traces: pd.DataFrame
    segments: list[dict] = field(default_factory=list)
    shift_events: list[dict] = field(default_factory=list)
    conditions: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return float(self.traces["time_s"].iloc[-1]) if len(self.traces) else 0.0

    @property
    def distance_km(self) -> float:
        t = self.traces
        return float(t["speed_kmh"].sum() / 3.6 * (t["time_s"].iloc[1] - t["time_s"].iloc[0]) / 1000)

    # former attributes
    @property
    def wind_mps(self) -> float:
        return float(self.conditions.get("wind_speed_mps", 0.0))

    @property
    def temperature_c(self) -> float:
        return float(self.conditions.get("ambient_temperature_c", 20.0))

    @property
    def rho_factor(self) -> float:
        return float(self.conditions.get("air_density_factor", 1.0))


def vehicle_dyn(preset: dict, draws: dict, recuperation: str) -> VehicleDyn:
    """The loop's view of a resolved preset (:func:`onroad.sample.resolve.resolve_campaign`)
    on a day with the drive's ``draws``."""
    veh, cond = preset["vehicle"], preset["conditions"]
    amb = preset["ambient"]
    temp, press = float(draws["ambient.temperature_c"]), float(draws["ambient.pressure_kpa"])
    mass = preset["mass"]
    rf = float(rolling_factor(temp, cond["k0_per_k"], mass["actual_kg"], mass["nominal_kg"]))
    af = float(air_density_factor(temp, press))
    ref = {k: (float(v["f0"]), float(v["f1"]), float(v["f2"])) for k, v in preset["road_load"].items()}
    drivetrain = DrivetrainModel.from_params(preset["drivetrain"])
    coupled = bool(veh.get("motor_coupled_in_neutral", False))
    if coupled:  # the preset's road load is the coastdown's: rolling and air resistance plus
        # the coupled motor's warm spin loss; the loop adds that loss itself (oil-temperature
        # dependent), so its resistance is the rest
        df0, df2 = drivetrain.neutral_spin_loss_coefficients(float(veh["gear_ratios"][0]),
                                                             float(veh["wheel_radius_m"]))
        ref = {k: (f0 - df0, f1, f2 - df2) for k, (f0, f1, f2) in ref.items()}
    day = {k: (f0 * rf, f1 * rf, f2 * af) for k, (f0, f1, f2) in ref.items()}
    rule = preset.get("levelling_rule")
    blend = BrakeBlend.from_params(preset["brake_blend"])
    return VehicleDyn(
        test_mass_kg=float(mass["actual_kg"]),
        rotating_mass_kg=float(veh["rotating_mass_kg"]),
        rotor_inertia_kgm2=float(veh["rotor_inertia_kgm2"]),
        wheel_radius_m=float(veh["wheel_radius_m"]),
        gear_ratios=tuple(float(x) for x in veh["gear_ratios"]),
        road_load=ref, road_load_day=day,
        levelling=LevellingRule(**rule) if rule else None,
        wheelbase_m=float(veh["wheelbase_m"]), steering_ratio=float(veh["steering_ratio"]),
        cornering_stiffness_n_per_rad=float(cond["cornering_stiffness_n_per_rad"]),
        yaw_drag_per_rad2=float(cond["yaw_drag_per_rad2"]),
        liftoff_regen_force_n=blend.liftoff_n[recuperation], blend=blend,
        drivetrain=drivetrain, ambient_c=temp,
        shift_min_interval_s=float(veh["gear_shift_min_interval_s"]),
        tyre_warmup_f0_excess=float(amb["tyre_warmup_f0_excess"]),
        tyre_warmup_tau_s=float(amb["tyre_warmup_tau_s"]),
        motor_coupled_in_neutral=coupled,
    )


def max_speed_gear1_kmh(preset: dict, strategy: ShiftStrategy) -> float:
    """Safety end speed of shift passes: a bit beyond the highest upshift speed (km/h)."""
    v = [p[0] for m in strategy.modes.values() for p in m.upshift_kmh_nm]
    return (max(v) + 15.0) if v else 130.0


def _aux_power(rng, t: np.ndarray, dt_s: float, preset: dict, draws: dict):
    """Auxiliary HV power (W): DCDC base + slow variation + cabin heating and cooling."""
    aux_p = preset["aux"]
    n1 = int(len(t) * dt_s) + 2
    slow = np.cumsum(rng.normal(size=n1))
    slow = (slow - slow.mean()) / max(slow.std(), 1e-9) * float(aux_p["variation_w"])
    base = np.maximum(float(aux_p["base_w"]) + np.interp(t, np.arange(n1), slow), 150.0)
    climate = {**preset["conditions"]["climate"]}
    heating, cooling = climate_power_w(t, float(draws["ambient.temperature_c"]), aux_p,
                                       {f"aux.{k}": v for k, v in climate.items()})
    return base + heating + cooling, heating, cooling


def _position(road, out: dict, origin: Mapping) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Road index, latitude and longitude (deg) and altitude (m) along the drive."""
    idx = road.index(out["s"])
    lat0 = float(origin["latitude_deg"])
    lat = lat0 + np.rad2deg(road.north_m[idx] / EARTH_RADIUS_M)
    lon = float(origin["longitude_deg"]) + np.rad2deg(
        road.east_m[idx] / (EARTH_RADIUS_M * np.cos(np.deg2rad(lat0))))
    return idx, lat, lon, float(origin["altitude_m"]) + road.altitude_m[idx]


def _trace_table(out: dict, road, idx: np.ndarray, electrical: dict[str, np.ndarray],
                 lat: np.ndarray, lon: np.ndarray, alt: np.ndarray) -> pd.DataFrame:
    """The true 10 Hz-able traces of a drive (units in the names)."""
    v_kmh = out["v"] * 3.6
    p_el = electrical["electrical_power_w"]
    # spoiler and cooling flaps: logged states only (their drag is part of each level's road load)
    spoiler = np.where(v_kmh >= 160, "performance", np.where(v_kmh >= 90, "eco", "retracted"))
    intake1 = np.clip(20 + 0.45 * v_kmh + 0.004 * np.abs(p_el) / 10, 0, 100)
    intake2 = np.clip(10 + 0.3 * v_kmh, 0, 100)
    vx = v_kmh + out["headwind"]
    return pd.DataFrame({
        "time_s": out["t"], "speed_kmh": v_kmh, "acceleration_mps2": out["a"],
        "gear": out["gear"].astype(np.int16), "neutral": out["neutral"].astype(bool),
        "motor_torque_nm": out["torque"], "motor_speed_rpm": out["w"] * RPM_PER_RADPS,
        "accelerator_pedal_pct": out["pedal"], "brake": out["brake"].astype(bool),
        "steering_wheel_angle_deg": out["steer"],
        "curvature_per_m": road.curvature_per_m[idx] * out["dir"],
        "suspension_level": np.asarray(LEVEL_NAMES, dtype=object)[out["level"]],
        "grade_rad": out["grade"], "headwind_kmh": out["headwind"],
        "crosswind_kmh": out["crosswind"],
        "yaw_angle_deg": np.rad2deg(np.arctan2(out["crosswind"], vx)),
        "relative_air_speed_kmh": np.hypot(vx, out["crosswind"]),
        "drafting_share": out["draft"],
        "rolling_force_n": out["f_roll"], "aero_force_n": out["f_aero"],
        "cornering_drag_n": out["f_corner"], "drivetrain_loss_torque_nm": out["t_loss"],
        "friction_brake_force_n": out["f_brake"], "cruise_control": out["cruise"].astype(bool),
        "road_position_m": out["s"], "direction": out["dir"].astype(np.int8),
        **electrical, "altitude_m": alt, "latitude_deg": lat, "longitude_deg": lon,
        "spoiler_level": spoiler, "air_intake_level_1_pct": intake1,
        "air_intake_level_2_pct": intake2,
    })


CHARGING_RAMP_S = 5.0
"""Time a charger takes to ramp its power up (and down), s."""


def charging_power_w(t_s: np.ndarray, segments: list[dict]) -> np.ndarray:
    """Power a charger feeds into the battery, W (>= 0), per sample of times ``t_s``: the
    ``charging`` segments' ``charging_power_w``, ramped over :data:`CHARGING_RAMP_S` at both
    ends."""
    p = np.zeros_like(np.asarray(t_s, dtype=float))
    for seg in segments:
        if seg.get("kind") != "charging":
            continue
        t0, t1, pw = float(seg["t_start_s"]), float(seg["t_end_s"]), float(seg["charging_power_w"])
        ramp = np.clip(np.minimum(t_s - t0, t1 - t_s) / CHARGING_RAMP_S, 0.0, 1.0)
        p = p + pw * ramp
    return p


def _electrical(out: dict, motor, battery, preset: dict, draws: dict, rng: np.random.Generator,
                dt_s: float, segments: list[dict] | None = None, coupled: bool = False
                ) -> dict[str, np.ndarray]:
    """Motor electrical power, auxiliaries (heating, cooling), a charger's power at a charging
    stop and the battery's answer (``coupled``: the motor stays coupled in neutral)."""
    w, torque, neutral = out["w"], out["torque"], out["neutral"]
    # in neutral the inverter stops switching once the motor is decoupled and spun down, or at
    # once where the motor stays coupled (zero torque, no current: standby only)
    off = neutral & ((w < 1.0) | coupled)
    p_el = np.where(off, motor.standby_w, motor.electrical_power_w(w, torque))
    aux, heating, cooling = _aux_power(rng, out["t"], dt_s, preset, draws)
    charge = charging_power_w(out["t"], segments or [])
    soc0 = float(rng.uniform(*preset["battery"]["soc_start_pct"]))
    soc, current, voltage = battery.simulate(p_el + aux - charge, dt_s, soc0)
    return {"electrical_power_w": p_el, "aux_power_w": aux, "heating_power_w": heating,
            "cooling_power_w": cooling, "charging_power_w": charge, "battery_current_a": current,
            "battery_voltage_v": voltage, "soc_pct": soc}


def _conditions(preset: dict, draws: dict, road, road_name: str, veh, recuperation: str,
                traces: pd.DataFrame, tables, dt_s: float) -> dict:
    """The day's conditions of a drive for the truth (ambient, factors, wind, mass, ...)."""
    moving = traces["speed_kmh"].to_numpy() > 0.0
    level_time = {lvl: round(float(np.sum(moving & (traces["suspension_level"] == lvl)) * dt_s), 2)
                  for lvl in preset["road_load"]}
    mass = preset["mass"]
    temp, press = float(draws["ambient.temperature_c"]), float(draws["ambient.pressure_kpa"])
    return {
        "ambient_temperature_c": round(temp, 3), "ambient_pressure_kpa": round(press, 4),
        "air_density_factor": round(float(air_density_factor(temp, press)), 6),
        "rolling_factor": round(float(rolling_factor(
            temp, preset["conditions"]["k0_per_k"], mass["actual_kg"], mass["nominal_kg"])), 6),
        "wind_speed_mps": round(road.wind_mps, 4),
        "wind_from_deg": round(float(np.rad2deg(road.wind_from_rad)) % 360.0, 3),
        "actual_mass_kg": mass["actual_kg"], "recuperation": recuperation,
        "liftoff_regen_force_n": veh.liftoff_regen_force_n,
        "heating_mean_w": round(float(traces["heating_power_w"].mean()), 2),
        "cooling_mean_w": round(float(traces["cooling_power_w"].mean()), 2),
        "grade_rms_pct": road.grade_rms_pct, "road": road_name,
        "drafting_episodes": tables.drafting_episodes,
        "steering_correction_deg": float(draws["driver.steering_correction_deg"]),
        "level_time_s": level_time,
        "draws": draws,
    }


def simulate_drive(preset: dict, name: str, spec: dict, start_unix_s: float,
                   rng: np.random.Generator, scale_reps: float, draws: dict,
                   dt_s: float = 0.01) -> DriveTruth:
    """Simulate one drive of template ``spec`` of a resolved preset with the drive's
    difficulty ``draws`` and derive all true traces: the road and the day, the driving
    (:class:`DriveSimulator`), the electrical side, the position, the truth's conditions."""
    motor = MotorModel.from_params(preset["motor"])
    battery = BatteryModel.from_params(preset["battery"])
    strategy = ShiftStrategy.from_params(preset.get("shift") or {})
    recuperation = str(spec.get("recuperation", draws["driver.recuperation"]))
    veh = vehicle_dyn(preset, draws, recuperation)
    road_name = spec.get("road", "country")
    road = make_road(rng, road_name, preset["roads"][road_name])
    mode = spec.get("mode", "normal")
    suspension = spec.get("suspension", "auto")
    if suspension == "auto" and veh.levelling is None:
        suspension = next(iter(preset["road_load"]))
    phases = build_phases(rng, spec, scale_reps, max_speed_gear1_kmh(preset, strategy))
    tables = day_tables(rng, 6 * 3600.0 * max(scale_reps, 1.0), road.wind_mps,
                        road.wind_from_rad, road.gust_mps, draws,
                        preset["difficulty"]["aero"]["drafting_reduction"], road.drafting)
    sim = DriveSimulator(veh, motor, road, mode, strategy.modes.get(mode), suspension,
                         strategy.interruption_s, tables, rng, dt_s)
    out = sim.run(phases)
    electrical = _electrical(out, motor, battery, preset, draws, rng, dt_s, sim.segments,
                             coupled=veh.motor_coupled_in_neutral)
    idx, lat, lon, alt = _position(road, out, preset["origin"])
    traces = _trace_table(out, road, idx, electrical, lat, lon, alt)
    for e in sim.shift_events:
        e["drive_mode"] = mode
    conditions = _conditions(preset, draws, road, road_name, veh, recuperation, traces, tables,
                             dt_s)
    return DriveTruth(name=name, spec=dict(spec), start_unix_s=start_unix_s, drive_mode=mode,
                      traces=traces, segments=sim.segments, shift_events=sim.shift_events,
                      conditions=conditions)
