"""Synthetic inputs with a known truth for the cycle-simulation tests (small, fast).

Fixtures are exposed by ``conftest.py``; test modules import the helpers from here (a unique
module name: every test folder has its own ``conftest``)."""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd

from onroad.physics.road_load import RoadLoad, wltp_rotating_mass_kg

TRUE_ROAD_LOAD = {
    "very_low": RoadLoad(171.0, 0.06, 0.02385),
    "low": RoadLoad(178.0, 0.09, 0.02455),
    "medium": RoadLoad(184.0, 0.17, 0.0259),
}
IDLE_POWER_W = 300.0
UPSHIFT = {"normal": [(75.0, 0.0), (75.0, 130.0), (92.0, 172.0), (92.0, 400.0)],
           "sport": [(80.0, 0.0), (80.0, 100.0), (117.0, 133.0), (117.0, 400.0)]}
DOWNSHIFT = {"normal": {"free_deceleration_speed_kmh": 54.0, "braking_speed_kmh": 40.0},
             "sport": {"free_deceleration_speed_kmh": 54.0, "braking_speed_kmh": 38.0}}


def true_loss_w(speed_rpm, torque_nm, gear: int = 1) -> np.ndarray:
    """Drivetrain loss power, W, of a physically shaped loss model: constant + friction +
    iron (speed) + copper (torque squared). It does not vanish at zero torque."""
    w = np.abs(np.asarray(speed_rpm, dtype=float)) * np.pi / 30.0
    t = np.asarray(torque_nm, dtype=float)
    return 150.0 + 0.12 * w + 1.5e-4 * w * w + 0.045 * t * t + 10.0 * (gear - 1)


def true_efficiency(speed_rpm, torque_nm, gear: int = 1) -> np.ndarray:
    """Efficiency of :func:`true_loss_w` as equation 2.13 measures it (motoring
    ``P / (P + loss)``, regeneration ``(|P| - loss) / |P|``), clipped to 0.05..0.99."""
    p = np.abs(np.asarray(torque_nm, dtype=float) * np.asarray(speed_rpm, dtype=float)) * np.pi / 30
    loss = true_loss_w(speed_rpm, torque_nm, gear)
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(np.asarray(torque_nm) >= 0, p / (p + loss), (p - loss) / p)
    return np.clip(np.nan_to_num(eta), 0.05, 0.99)


def map_table(gear: int, direction: str, perturb: float = 0.0) -> pd.DataFrame:
    """An efficiency-map table (results-contract columns) sampled from the true efficiency."""
    s = np.arange(250.0, 16001.0, 250.0)
    t = np.arange(5.0, 361.0, 10.0)
    if direction == "regen":
        t = -t
    S, T = np.meshgrid(s, t, indexing="ij")
    eta = np.clip(true_efficiency(S, T, gear) + perturb, 0.05, 1.0)
    return pd.DataFrame({
        "motor_speed_rpm": S.ravel(), "motor_torque_nm": T.ravel(), "efficiency": eta.ravel(),
        "n_samples": 10, "std": 0.01,
    })


def road_load_dict(rl: RoadLoad, case: str) -> dict:
    return {"case": case, "method": "coastdown", "f0_n": rl.f0_n, "f1_n_per_kmh": rl.f1_n_per_kmh,
            "f2_n_per_kmh2": rl.f2_n_per_kmh2, "v_min_kmh": 10.0, "v_max_kmh": 160.0,
            "n_segments": 20}


def shift_boundary(mode: str) -> pd.DataFrame:
    pts = UPSHIFT[mode]
    down = DOWNSHIFT[mode]["free_deceleration_speed_kmh"]
    return pd.DataFrame({
        "direction": ["up"] * len(pts) + ["down", "down"],
        "vehicle_speed_kmh": [p[0] for p in pts] + [down, down],
        "motor_torque_nm": [p[1] for p in pts] + [0.0, 357.0],
    })


def make_vehicle(n_gears: int = 2) -> dict:
    ratios = [15.56, 8.16][:n_gears] if n_gears <= 2 else [15.0, 10.0, 7.0]
    return {
        "name": "synthetic", "mass_kg": 2282.0, "test_mass_kg": 2432.0, "wheel_radius_m": 0.358,
        "gear_ratios": ratios, "driven_axles": 1, "rotating_mass_kg": None,
        "rotating_mass_effective_kg": wltp_rotating_mass_kg(2282.0), "frontal_area_m2": 2.33,
        "drag_coefficient": 0.22, "max_motor_torque_nm": 357.0, "max_motor_speed_rpm": 16000.0,
        "n_gears": n_gears,
    }


def estimated_parameters(n_gears: int = 2, rl_scale: float = 1.0, eta_shift: float = 0.0) -> dict:
    """The ``cycle_simulation.estimated_parameters`` of a campaign whose estimates are the
    truth (optionally scaled / shifted): road load by (method, case), maps by direction and
    gear, shift boundary and downshift rule by drive mode."""
    rl = {("coastdown", k): road_load_dict(RoadLoad(v.f0_n * rl_scale, v.f1_n_per_kmh,
                                                     v.f2_n_per_kmh2 * rl_scale), k)
          for k, v in TRUE_ROAD_LOAD.items()}
    rl[("coastdown", "compound_normal")] = rl[("coastdown", "medium")]
    return {
        "road_load": rl,
        "motoring": {g: map_table(g, "motoring", eta_shift) for g in range(1, n_gears + 1)},
        "regen": {g: map_table(g, "regen", eta_shift) for g in range(1, n_gears + 1)},
        "shift_boundary": {m: shift_boundary(m) for m in UPSHIFT},
        "downshift_rule": {m: {**DOWNSHIFT[m], "n_events": 10, "status": "estimated"}
                           for m in UPSHIFT},
    }


def campaign_cases(modes=("normal", "sport", "range")) -> dict:
    """``campaign_cases`` of the synthetic campaign: normal mode auto-levels (medium below
    65 km/h, low above), sport keeps low, range holds gear 2."""
    facts = {
        "normal": {"dominant_level": "medium", "auto_levelling": True, "holds_gear": None,
                   "levels": ["low", "medium"],
                   "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": 65.0, "level": "medium"},
                                       {"from_kmh": 65.0, "to_kmh": None, "level": "low"}]},
        "sport": {"dominant_level": "low", "auto_levelling": False, "holds_gear": None,
                  "levels": ["low"],
                  "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": None, "level": "low"}]},
        "range": {"dominant_level": "medium", "auto_levelling": False, "holds_gear": 2,
                  "levels": ["medium"],
                  "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": None, "level": "medium"}]},
    }
    return {"drive_modes": {m: {"duration_s": 600.0, "drives": [], **facts[m]} for m in modes},
            "n_gears": 2}


def runs(estimated: dict | None = None, n_gears: int = 2, reference: dict | None = None,
         modes=("normal", "sport", "range")) -> dict:
    """The cycle-simulation runs (one per drive mode) chosen from ``estimated``."""
    from onroad.pipelines.cycle_simulation.inputs import choose_runs

    est = estimated if estimated is not None else estimated_parameters(n_gears)
    ref = reference if reference is not None else campaign_reference(n_gears)
    return choose_runs(campaign_cases(modes), est, ref, make_vehicle(n_gears))[0]


def campaign_reference(n_gears: int = 2) -> dict:
    sb = pd.concat([shift_boundary(m).assign(drive_mode=m) for m in UPSHIFT], ignore_index=True)
    return {
        "road_load": {
            "low": {"f0": 178.0, "f1": 0.09, "f2": 0.02455, "v_min_kmh": 15, "v_max_kmh": 160},
            "normal": {"f0": 184.0, "f1": 0.17, "f2": 0.0259, "v_min_kmh": 15, "v_max_kmh": 160},
        },
        "efficiency": {g: map_table(g, "motoring")[["motor_speed_rpm", "motor_torque_nm", "efficiency"]]
                       for g in range(1, n_gears + 1)},
        "shift_strategy": sb[["drive_mode", "direction", "vehicle_speed_kmh", "motor_torque_nm"]],
    }


def trapezoid_cycle(rate_hz: float = 1.0, v_kmh: float = 108.0, accel_mps2: float = 1.5,
                    cruise_s: float = 300.0, decel_mps2: float = 2.5):
    """0 -> v at constant acceleration, cruise, v -> 0 at constant deceleration, as a table
    (corners on the sample grid for the defaults) and the corner times (s)."""
    v = v_kmh / 3.6
    t1, t2 = v / accel_mps2, v / accel_mps2 + cruise_s
    t3 = t2 + v / decel_mps2
    time = np.arange(0.0, t3 + 10.0 + 1e-9, 1.0 / rate_hz)
    speed = np.where(time < t1, accel_mps2 * time,
                     np.where(time < t2, v, np.clip(v - decel_mps2 * (time - t2), 0, None)))
    return pd.DataFrame({"time_s": time, "speed_kmh": speed * 3.6}), (t1, t2, t3)


def _true_gears(v_kmh, torque1_nm, braking, mode="normal"):
    """An independent forward implementation of the true shift strategy."""
    ps, pt = zip(*UPSHIFT[mode])
    gear, out = 1, np.empty(v_kmh.size, dtype=np.int64)
    for i, (v, t, b) in enumerate(zip(v_kmh, torque1_nm, braking)):
        if gear == 1 and v >= np.interp(max(t, 0.0), pt, ps):
            gear = 2
        elif gear == 2 and v < (DOWNSHIFT[mode]["braking_speed_kmh"] if b
                                else DOWNSHIFT[mode]["free_deceleration_speed_kmh"]):
            gear = 1
        out[i] = gear
    return out


def true_share(decel_mps2, speed_kmh) -> np.ndarray:
    """A brake-blending truth (not the sample generator's): the regenerated share of the braking
    demand is 1 up to 0.8 m/s^2, falls linearly to 0.3 at 2 m/s^2 and stays there; below
    12 km/h it fades linearly to 0 at 3 km/h."""
    b = np.asarray(decel_mps2, dtype=float)
    v = np.asarray(speed_kmh, dtype=float)
    share = np.interp(b, [0.8, 2.0], [1.0, 0.3])
    return share * np.clip((v - 3.0) / 9.0, 0.0, 1.0)


def synthetic_drive(name: str, seed: int, duration_s: float = 900.0, gap_at_s: float | None = 400.0,
                    mode: str = "normal", gearbox: tuple[float, float] | None = None,
                    liftoff_n: float | None = None, blend: bool = False,
                    torque_gain: float = 1.0, heating_w: float = 0.0,
                    headwind_mps: float = 0.0) -> pd.DataFrame:
    """One 10 Hz drive of ``drives_primary`` simulated forward with the truth above.

    Speed: smooth random accelerations (stops included); grade from a known altitude profile;
    suspension medium below 65 km/h, low above (normal mode); true gear from the strategy;
    battery power from the analytic efficiency with regeneration limited to 300 N m, 150 kW
    and none below 5 km/h; inverter standby power at zero torque; aux 400-600 W; one 3 s
    dropout (gap, values NaN). ``gearbox = (mesh_efficiency, drag_nm)`` puts a gearbox loss
    between the wheels and the logged motor torque (in gear, moving).

    ``liftoff_n`` (recuperation): braking forces up to it are the lift-off recuperation
    (brake pedal not pressed, all regenerated); beyond it the brake is pressed (default: every
    braking force presses the brake). ``blend``: with the brake pressed only
    :func:`true_share` of the braking demand is regenerated (friction takes the rest; default:
    all of it above 5 km/h). ``torque_gain``: logged / true motor torque. ``heating_w``: cabin
    heating added to the auxiliary power (logged in ``aux_power_w``), decaying from twice that
    at the start (warm-up) with a 300 s time constant. The drive heads due north on a straight
    road (GNSS positions logged); ``headwind_mps``: a wind from the north, m/s, adds
    f2·((v + 3.6·u)² − v²) to the road load while moving.
    """
    from onroad.schema import PRIMARY_COLUMNS

    rng = np.random.default_rng(seed)
    dt = 0.1
    t = np.arange(0.0, duration_s, dt)
    knots = np.arange(0.0, duration_s + 20.0, 20.0)
    target = np.clip(rng.normal(65.0, 35.0, knots.size), 0.0, 130.0)
    target[::5] = 0.0                                   # stops of 15 s
    stops = knots[::5] + 15.0
    order = np.argsort(np.r_[knots, stops], kind="stable")
    knots, target = np.r_[knots, stops][order], np.r_[target, np.zeros(stops.size)][order]
    v = np.interp(t, knots, target)
    v = np.convolve(v, np.ones(50) / 50, mode="same")  # smooth (5 s)
    v = np.where(v < 0.5, 0.0, v)
    v[:30] = 0.0
    v[-30:] = 0.0
    veh = make_vehicle(2)
    m, m_rot, r = veh["test_mass_kg"], veh["rotating_mass_effective_kg"], veh["wheel_radius_m"]
    a = np.gradient(v / 3.6, t)
    s_m = np.cumsum(v / 3.6 * dt)
    alt = 300.0 + 8.0 * np.sin(s_m / 700.0)
    sin_grade = np.gradient(alt, t) / np.maximum(v / 3.6, 1e-6)
    sin_grade = np.where(v > 5.0, np.clip(sin_grade, -0.3, 0.3), 0.0)
    level = np.where(v < 65.0, "medium", "low")
    f_road = np.where(level == "medium", TRUE_ROAD_LOAD["medium"].force_n(v),
                      TRUE_ROAD_LOAD["low"].force_n(v))
    f2 = np.where(level == "medium", TRUE_ROAD_LOAD["medium"].f2_n_per_kmh2,
                  TRUE_ROAD_LOAD["low"].f2_n_per_kmh2)
    f_road = f_road + f2 * ((v + 3.6 * headwind_mps) ** 2 - v**2)
    force = np.where(v > 0, f_road, 0.0) + (m + m_rot) * a + m * 9.80665 * sin_grade
    ratios = np.array(veh["gear_ratios"])
    brake = force < 0 if liftoff_n is None else force < -float(liftoff_n)
    gear = _true_gears(v, force * r / ratios[0], brake, mode)
    torque = force * r / ratios[gear - 1]
    if gearbox is not None:
        eta_gb, drag_nm = gearbox
        torque = np.where(torque >= 0, torque / eta_gb, torque * eta_gb) + drag_nm * (v > 0)
    omega = v / 3.6 / r * ratios[gear - 1]
    rpm = omega * 30.0 / np.pi
    if blend:
        decel = np.maximum(-force, 0.0) / (m + m_rot)
        share = np.where(brake, true_share(decel, v), np.clip((v - 3.0) / 9.0, 0.0, 1.0))
        regen_t = np.where(torque < 0, torque * share, 0.0)
    else:
        regen_t = np.where((torque < 0) & (v >= 5.0), torque, 0.0)
    regen_t = np.maximum(np.maximum(regen_t, -357.0), -150_000.0 / np.maximum(omega, 1e-9))
    p_mech = np.where(torque > 0, torque, regen_t) * omega
    p_elec = p_mech + true_loss_w(rpm, np.where(torque > 0, torque, regen_t), gear)
    p_elec = np.where(p_mech == 0, IDLE_POWER_W, p_elec)    # inverter standby at zero torque
    aux = 500.0 + 100.0 * np.sin(t / 60.0) + heating_w * (1.0 + np.exp(-t / 300.0))
    p_batt = p_elec + aux
    logged_torque = np.where(torque > 0, torque, regen_t) * torque_gain
    volt = 780.0 - 0.05 * p_batt / 1000.0
    df = pd.DataFrame({c: np.nan for c in PRIMARY_COLUMNS}, index=np.arange(t.size))
    df = df.assign(
        drive=name, time_s=t, vehicle_speed_kmh=v, motor_speed_rpm=rpm,
        motor_torque_nm=logged_torque, gear=gear, neutral=False, accelerator_pedal_pct=np.nan,
        brake=brake, battery_current_a=p_batt / volt, battery_voltage_v=volt, soc_pct=70.0,
        aux_power_w=aux, suspension_level=level, drive_mode=mode, spoiler_level="0",
        altitude_m=alt, pitch_deg=np.rad2deg(np.arcsin(sin_grade)) + 0.5,
        acceleration_mps2=a, motor_speed_radps=omega, mechanical_power_w=torque * omega,
        battery_power_w=p_batt, gear_ratio=ratios[gear - 1], gap=False,
        latitude_deg=48.0 + np.degrees(s_m / 6_371_000.0), longitude_deg=11.0,
    )
    if gap_at_s is not None:
        g = (t >= gap_at_s) & (t < gap_at_s + 3.0)
        num = [c for c in df.columns if c not in ("drive", "time_s", "gap", "drive_mode",
                                                  "suspension_level", "spoiler_level",
                                                  "neutral", "brake", "gear")]
        df.loc[g, num] = np.nan
        df.loc[g, "gap"] = True
    df["gear"] = df["gear"].astype("Int64")
    return df[list(PRIMARY_COLUMNS)]


@functools.lru_cache(maxsize=8)
def _primary(n: int, mode: str, gearbox: tuple[float, float] | None,
             liftoffs: tuple[float | None, ...] | None, blend: bool, torque_gain: float,
             heating_w: float, headwind_mps: float = 0.0) -> pd.DataFrame:
    lift = liftoffs or (None,) * n
    return pd.concat([synthetic_drive(f"drive_{i:03d}", seed=i, mode=mode, gearbox=gearbox,
                                      liftoff_n=lift[i % len(lift)], blend=blend,
                                      torque_gain=torque_gain, heating_w=heating_w,
                                      headwind_mps=headwind_mps)
                      for i in range(n)], ignore_index=True)


def synthetic_primary(n: int = 3, mode: str = "normal",
                      gearbox: tuple[float, float] | None = None,
                      liftoffs: tuple[float | None, ...] | None = None, blend: bool = False,
                      torque_gain: float = 1.0, heating_w: float = 0.0,
                      headwind_mps: float = 0.0) -> pd.DataFrame:
    """``n`` synthetic drives (cached; a copy is returned); ``liftoffs``: the recuperation
    (lift-off force, N) of drive i is ``liftoffs[i % len]``; the rest as
    :func:`synthetic_drive`."""
    return _primary(n, mode, gearbox, liftoffs, blend, torque_gain, heating_w,
                    headwind_mps).copy()


