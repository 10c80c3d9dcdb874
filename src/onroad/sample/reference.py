"""Laboratory-like references of the sample campaign (``reference/`` of the raw-data contract):
road-load models (the truth perturbed by a realistic lab deviation, a normal-drive-mode model,
certificate and EPA style entries), dynamometer-like efficiency grids per gear (the truth plus
measurement noise) and the shift-strategy polylines."""

from __future__ import annotations

import numpy as np
import pandas as pd

from onroad.physics.units import RPM_PER_RADPS
from onroad.sample.powertrain import MotorModel
from onroad.sample.shift import ShiftStrategy


def _speed_to_rpm(v_kmh: float, ratio: float, radius_m: float) -> float:
    return v_kmh / 3.6 / radius_m * ratio * RPM_PER_RADPS


def compound_quadratic(road_load: dict, rule: dict, v_range_kmh) -> tuple[float, float, float]:
    """(f0 N, f1 N/(km/h), f2 N/(km/h)^2) of one quadratic fitted over ``v_range_kmh`` (1 km/h
    steps) to the auto-levelling compound of a coastdown: level ``rule["below"]`` below
    ``rule["raise_kmh"]`` (decelerating, the car raises there), ``rule["above"]`` above. What a
    laboratory reports for the normal drive mode before its own deviation."""
    lo, hi = v_range_kmh
    v = np.arange(lo, hi + 0.1, 1.0)
    below, above = road_load[rule["below"]], road_load[rule["above"]]
    f = np.where(v < rule["raise_kmh"],
                 below["f0"] + below["f1"] * v + below["f2"] * v * v,
                 above["f0"] + above["f1"] * v + above["f2"] * v * v)
    f2, f1, f0 = np.polyfit(v, f, 2)
    return float(f0), float(f1), float(f2)


def road_load_reference(preset: dict, rng: np.random.Generator) -> dict[str, dict]:
    """``reference/road_load.yml`` content: per level the truth with lab deviations drawn from
    ``reference.lab_sigma_rel`` (relative, per coefficient), ``normal`` (the auto-levelling
    compound refitted over its range, then perturbed), and the preset's fixed entries."""
    ref = preset["reference"]
    sig = ref["lab_sigma_rel"]
    ranges = ref["v_range_kmh"]
    out: dict[str, dict] = {}

    def perturb(f0: float, f1: float, f2: float, name: str) -> dict:
        lo, hi = ranges.get(name, [15, 160])
        return {"f0": round(f0 * (1 + rng.normal(scale=sig["f0"])), 2),
                "f1": round(f1 + abs(f1 + 0.05) * rng.normal(scale=sig["f1"]), 4),
                "f2": round(f2 * (1 + rng.normal(scale=sig["f2"])), 5),
                "v_min_kmh": float(lo), "v_max_kmh": float(hi)}

    rl = preset["road_load"]
    for name, c in rl.items():
        out[name] = perturb(float(c["f0"]), float(c["f1"]), float(c["f2"]), name)
    nm = preset.get("levelling_rule")
    if nm:
        f0, f1, f2 = compound_quadratic(rl, nm, ranges.get("normal", [15, 160]))
        out["normal"] = perturb(f0, f1, f2, "normal")
    for name in ("certificate", "epa"):
        if name in ref:
            out[name] = {k: float(v) for k, v in ref[name].items()}
    return out


def efficiency_grids(preset: dict, motor: MotorModel, strategy: ShiftStrategy,
                     rng: np.random.Generator) -> dict[int, pd.DataFrame]:
    """Dynamometer-like motoring grids per gear (``motor_speed_rpm, motor_torque_nm,
    efficiency``) over the speed range each gear is driven in, with measurement noise."""
    veh = preset["vehicle"]
    ratios = [float(x) for x in veh["gear_ratios"]]
    r = float(veh["wheel_radius_m"])
    g = preset["reference"]["efficiency_grid"]
    noise = float(preset["reference"]["efficiency_noise_pct_points"]) / 100.0
    step_rpm = float(g["speed_step_rpm"])
    step_t, t_min = float(g["torque_step_nm"]), float(g["torque_min_nm"])
    modes = [m for m in strategy.modes.values() if m.hold_gear is None]
    out: dict[int, pd.DataFrame] = {}
    for gear, ratio in enumerate(ratios, start=1):
        lo_rpm, hi_rpm = step_rpm, motor.max_speed_rpm
        if len(ratios) > 1 and modes:
            if gear == 1:
                v_hi = max(p[0] for m in modes for p in m.upshift_kmh_nm) + 5.0
                hi_rpm = min(hi_rpm, _speed_to_rpm(v_hi, ratio, r))
            else:
                v_lo = min(m.braking_speed_kmh for m in modes) - 5.0
                lo_rpm = max(lo_rpm, _speed_to_rpm(v_lo, ratio, r))
        rpm = np.arange(np.ceil(lo_rpm / step_rpm) * step_rpm, hi_rpm + 1e-6, step_rpm)
        rows = []
        for n in rpm:
            tmax = float(motor.max_torque_at(n / RPM_PER_RADPS))
            for t in np.arange(t_min, tmax + 1e-6, step_t):
                rows.append((n, t))
        a = np.asarray(rows, dtype=float)
        eta = motor.efficiency(a[:, 0], a[:, 1], "motoring") + rng.normal(scale=noise, size=len(a))
        out[gear] = pd.DataFrame({"motor_speed_rpm": a[:, 0], "motor_torque_nm": a[:, 1],
                                  "efficiency": np.round(np.clip(eta, 0.0, 1.0), 4)})
    return out
