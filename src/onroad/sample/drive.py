"""One simulated drive: the dynamics loop plus the vectorised powertrain, battery, auxiliary
load and body/vehicle states, as true 100 Hz traces (no sensor errors yet)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from onroad.physics.units import RPM_PER_RADPS
from onroad.sample.powertrain import BatteryModel, GearboxModel, MotorModel
from onroad.sample.road import gust_trace_kmh, make_road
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
    ``brake``, ``steering_wheel_angle_deg``, ``suspension_level``, ``grade_rad``,
    ``headwind_kmh``, ``friction_brake_force_n``, ``cruise_control``, ``road_position_m``,
    ``direction``, ``electrical_power_w`` (inverter DC), ``aux_power_w``, ``battery_current_a``,
    ``battery_voltage_v``, ``soc_pct``, ``altitude_m``, ``latitude_deg``, ``longitude_deg``,
    ``spoiler_level``, ``air_intake_level_1_pct``, ``air_intake_level_2_pct``."""

    name: str
    spec: dict
    start_unix_s: float
    drive_mode: str
    traces: pd.DataFrame
    segments: list[dict] = field(default_factory=list)
    shift_events: list[dict] = field(default_factory=list)
    wind_mps: float = 0.0
    temperature_c: float = 20.0
    rho_factor: float = 1.0

    @property
    def duration_s(self) -> float:
        return float(self.traces["time_s"].iloc[-1]) if len(self.traces) else 0.0

    @property
    def distance_km(self) -> float:
        t = self.traces
        return float(t["speed_kmh"].sum() / 3.6 * (t["time_s"].iloc[1] - t["time_s"].iloc[0]) / 1000)


def vehicle_dyn(preset: dict) -> VehicleDyn:
    """The loop's view of a preset."""
    veh, mot = preset["vehicle"], preset["motor"]
    nm = preset.get("normal_mode") or {}
    rl = {k: (float(v["f0"]), float(v["f1"]), float(v["f2"])) for k, v in preset["road_load"].items()}
    only = next(iter(rl))
    return VehicleDyn(
        test_mass_kg=float(veh["mass_kg"]) + float(veh["test_load_kg"]),
        rotating_mass_kg=float(veh["rotating_mass_kg"]),
        rotor_inertia_kgm2=float(veh["rotor_inertia_kgm2"]),
        wheel_radius_m=float(veh["wheel_radius_m"]),
        gear_ratios=tuple(float(x) for x in veh["gear_ratios"]),
        road_load=rl,
        normal_switch_kmh=float(nm.get("switch_kmh", 1e9)),
        normal_below=nm.get("below", only),
        normal_above=nm.get("above", only),
        steering_drag_n_per_deg2=float(preset["steering_drag_n_per_deg2"]),
        liftoff_regen_force_n=float(mot["liftoff_regen_force_n"]),
        regen_fade_kmh=(float(mot["regen_fade_kmh"][0]), float(mot["regen_fade_kmh"][1])),
        shift_min_interval_s=float(veh["gear_shift_min_interval_s"]),
    )


def max_speed_gear1_kmh(preset: dict, strategy: ShiftStrategy) -> float:
    """Safety end speed of shift passes: a bit beyond the highest upshift speed (km/h)."""
    v = [p[0] for m in strategy.modes.values() for p in m.upshift_kmh_nm]
    return (max(v) + 15.0) if v else 130.0


def simulate_drive(preset: dict, name: str, spec: dict, start_unix_s: float,
                   rng: np.random.Generator, scale_reps: float, dt_s: float = 0.01) -> DriveTruth:
    """Simulate one drive of template ``spec`` and derive all true traces."""
    motor = MotorModel.from_params(preset["motor"])
    gearbox = GearboxModel.from_params(preset["gearbox"])
    battery = BatteryModel.from_params(preset["battery"])
    strategy = ShiftStrategy.from_params(preset.get("shift") or {})
    veh = vehicle_dyn(preset)
    road_name = spec.get("road", "country")
    road = make_road(rng, road_name, preset["roads"][road_name])
    mode = spec.get("mode", "normal")
    suspension = spec.get("suspension", "auto")
    if suspension == "auto" and not preset.get("normal_mode"):
        suspension = next(iter(preset["road_load"]))
    phases = build_phases(rng, spec, scale_reps, max_speed_gear1_kmh(preset, strategy))
    gust = gust_trace_kmh(rng, 6 * 3600.0 * max(scale_reps, 1.0), road.gust_mps)
    sim = DriveSimulator(veh, motor, gearbox, road, mode, strategy.modes.get(mode), suspension,
                         strategy.interruption_s, gust, rng, dt_s)
    amb = preset["ambient"]
    temperature_c = float(rng.uniform(*amb["temperature_c"]))
    sim.rho_factor = (273.15 + float(amb["reference_c"])) / (273.15 + temperature_c)
    sim.warm_excess = float(amb["tyre_warmup_f0_excess"])
    sim.warm_tau_s = float(amb["tyre_warmup_tau_s"])
    out = sim.run(phases)
    n = len(out["t"])
    w = out["w"]
    torque = out["torque"]
    neutral = out["neutral"]
    p_el = np.where(neutral & (w < 1.0), motor.standby_w, motor.electrical_power_w(w, torque))
    # auxiliary load: DCDC base + a per-drive climate level + slow variation
    aux_p = preset["aux"]
    hvac = rng.uniform(*aux_p["hvac_w"])
    n1 = int(n * dt_s) + 2
    slow = np.cumsum(rng.normal(size=n1))
    slow = (slow - slow.mean()) / max(slow.std(), 1e-9) * float(aux_p["variation_w"])
    aux = float(aux_p["base_w"]) + hvac + np.interp(out["t"], np.arange(n1), slow)
    aux = np.maximum(aux, 150.0)
    soc0 = float(rng.uniform(*preset["battery"]["soc_start_pct"]))
    soc, current, voltage = battery.simulate(p_el + aux, dt_s, soc0)
    # position, altitude and geodetic coordinates along the road
    idx = road.index(out["s"])
    origin = preset["origin"]
    lat0 = float(origin["latitude_deg"])
    lat = lat0 + np.rad2deg(road.north_m[idx] / EARTH_RADIUS_M)
    lon = float(origin["longitude_deg"]) + np.rad2deg(
        road.east_m[idx] / (EARTH_RADIUS_M * np.cos(np.deg2rad(lat0))))
    alt = float(origin["altitude_m"]) + road.altitude_m[idx]
    v_kmh = out["v"] * 3.6
    spoiler = np.where(v_kmh >= 160, "performance", np.where(v_kmh >= 90, "eco", "retracted"))
    # spoiler and cooling flaps: logged states only (their drag is part of each level's road load)
    intake1 = np.clip(20 + 0.45 * v_kmh + 0.004 * np.abs(p_el) / 10, 0, 100)
    intake2 = np.clip(10 + 0.3 * v_kmh, 0, 100)
    traces = pd.DataFrame({
        "time_s": out["t"],
        "speed_kmh": v_kmh,
        "acceleration_mps2": out["a"],
        "gear": out["gear"].astype(np.int16),
        "neutral": neutral.astype(bool),
        "motor_torque_nm": torque,
        "motor_speed_rpm": w * RPM_PER_RADPS,
        "accelerator_pedal_pct": out["pedal"],
        "brake": out["brake"].astype(bool),
        "steering_wheel_angle_deg": out["steer"],
        "suspension_level": np.asarray(LEVEL_NAMES, dtype=object)[out["level"]],
        "grade_rad": out["grade"],
        "headwind_kmh": out["headwind"],
        "friction_brake_force_n": out["f_brake"],
        "cruise_control": out["cruise"].astype(bool),
        "road_position_m": out["s"],
        "direction": out["dir"].astype(np.int8),
        "electrical_power_w": p_el,
        "aux_power_w": aux,
        "battery_current_a": current,
        "battery_voltage_v": voltage,
        "soc_pct": soc,
        "altitude_m": alt,
        "latitude_deg": lat,
        "longitude_deg": lon,
        "spoiler_level": spoiler,
        "air_intake_level_1_pct": intake1,
        "air_intake_level_2_pct": intake2,
    })
    for e in sim.shift_events:
        e["drive_mode"] = mode
    return DriveTruth(name=name, spec=dict(spec), start_unix_s=start_unix_s, drive_mode=mode,
                      traces=traces, segments=sim.segments, shift_events=sim.shift_events,
                      wind_mps=road.wind_mps, temperature_c=temperature_c,
                      rho_factor=sim.rho_factor)
