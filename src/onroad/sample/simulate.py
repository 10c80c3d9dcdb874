"""Forward simulation of one drive at a fine internal step (seed study 2.2, equations 2.1-2.11).

Longitudinal dynamics with the rotating mass, per step ``dt_s`` (100 Hz by default)::

    (m + m_rot + J*i^2*eta/r^2) * a = (T_em - T_drag) * i * eta / r - F_road(v, wind)
                                       - m*g*sin(grade) - F_brake - F_steer

    F_road = f0*(1 + c_warm*exp(-t/tau_warm)) + f1*v + f2*(rho/rho_ref)*(v + v_wind)*|v + v_wind|

(cold tyres at the drive start; air density of the day relative to the reference 20 degC).

with ``eta`` the gearbox mesh efficiency (``1/eta`` when the net torque is negative) and the
motor decoupled in neutral. The driver is a PI speed controller (or a fixed pedal) acting
through a pedal map ``T = -T_liftoff + p*(T_max + T_liftoff)``; a demand below the lift-off
recuperation presses the brake pedal and is blended: regeneration up to its limit (fading out
at walking speed), friction brakes for the rest. Gear changes follow :mod:`onroad.sample.shift`
with a torque interruption. The loop is sequential (gear hysteresis, driver state) and written
with plain floats; everything downstream (losses, battery, sensors) is vectorised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from onroad.physics.units import G_MPS2
from onroad.sample.powertrain import GearboxModel, MotorModel
from onroad.sample.road import Road
from onroad.sample.shift import ModeStrategy

SUSPENSION_CODES = {"very_low": 0, "low": 1, "medium": 2, "high": 3}


@dataclass
class Phase:
    """One driving instruction. ``kind``: ``standstill`` (duration_s), ``speed`` (reach
    target_kmh with accel_mps2 / decel_mps2, ends there), ``cruise`` (cruise control at
    target_kmh for duration_s), ``coast`` (neutral until end_kmh; optional ``steer_at_s`` /
    ``brake_at_s`` events), ``pedal`` (fixed pedal_pct until an upshift + after_shift_s, or
    end_kmh), ``decel`` (decelerate at decel_mps2, braking if ``brake``, until a downshift
    + after_shift_s or end_kmh), ``turn`` (reverse the road direction at standstill).
    ``label`` names the scenario segment in the truth."""

    kind: str
    label: str = ""
    target_kmh: float = 0.0
    accel_mps2: float = 1.5
    decel_mps2: float = 1.5
    duration_s: float = 0.0
    end_kmh: float = 0.0
    pedal_pct: float = 0.0
    brake: bool = False
    after_shift_s: float = 2.0
    steer_at_s: float | None = None
    steer_amp_deg: float = 35.0
    brake_at_s: float | None = None
    meta: dict = field(default_factory=dict)


@dataclass
class VehicleDyn:
    """What the loop needs of the vehicle (SI units)."""

    test_mass_kg: float
    rotating_mass_kg: float
    rotor_inertia_kgm2: float
    wheel_radius_m: float
    gear_ratios: tuple[float, ...]
    road_load: dict[str, tuple[float, float, float]]  # level -> (f0, f1, f2), km/h based
    normal_switch_kmh: float | None
    normal_below: str | None
    normal_above: str | None
    steering_drag_n_per_deg2: float
    liftoff_regen_force_n: float
    regen_fade_kmh: tuple[float, float]
    shift_min_interval_s: float


class DriveSimulator:
    """Runs a list of :class:`Phase` on one road and returns 100 Hz true traces."""

    def __init__(self, veh: VehicleDyn, motor: MotorModel, gearbox: GearboxModel, road: Road,
                 mode: str, strategy: ModeStrategy | None, suspension: str, interruption_s: float,
                 gust_kmh_1hz: np.ndarray, rng: np.random.Generator, dt_s: float = 0.01):
        self.veh, self.motor, self.gb, self.road = veh, motor, gearbox, road
        self.mode, self.strategy, self.suspension = mode, strategy, suspension
        self.t_int = max(interruption_s, 0.0)
        self.gust = [float(x) for x in gust_kmh_1hz]
        self.rng = rng
        self.dt = dt_s
        self.rho_factor = 1.0      # air density relative to the reference conditions
        self.warm_excess = 0.0     # cold-tyre excess of f0 at the drive start (relative)
        self.warm_tau_s = 600.0
        self.segments: list[dict] = []
        self.shift_events: list[dict] = []

    # ------------------------------------------------------------------ helpers (scalars)
    def _level(self, v_kmh: float) -> str:
        if self.suspension == "auto":
            return self.veh.normal_below if v_kmh < self.veh.normal_switch_kmh else self.veh.normal_above
        return self.suspension

    def _tmax(self, w: float) -> float:
        m = self.motor
        if w > m.max_speed_radps * 1.001:
            return 0.0
        return min(m.max_torque_nm, m.max_power_w / max(w, 1e-6))

    def _tregen(self, w: float, v_kmh: float) -> float:
        m = self.motor
        lo, hi = self.veh.regen_fade_kmh
        fade = min(1.0, max(0.0, (v_kmh - lo) / max(hi - lo, 1e-6)))
        return fade * min(m.regen_max_torque_nm, m.regen_max_power_w / max(w, 1e-6))

    def _initial_gear(self) -> int:
        if self.strategy is not None and self.strategy.hold_gear is not None:
            return self.strategy.hold_gear
        return 1

    # ------------------------------------------------------------------ the loop
    def run(self, phases: list[Phase]) -> dict[str, np.ndarray]:
        veh, road, gb, dt = self.veh, self.road, self.gb, self.dt
        r = veh.wheel_radius_m
        ratios = veh.gear_ratios
        n_g = len(ratios)
        m_lin = veh.test_mass_kg + veh.rotating_mass_kg
        J = veh.rotor_inertia_kgm2
        eta = gb.mesh_efficiency
        grade_tab, n_road = road.grade.tolist(), len(road.grade)
        head_tab = road.heading_rad.tolist()
        wind_kmh, wind_from = road.wind_mps * 3.6, road.wind_from_rad
        gust = self.gust
        n_gust = len(gust)
        strat = self.strategy
        shifting_allowed = n_g > 1 and strat is not None and strat.hold_gear is None
        t_lo = veh.liftoff_regen_force_n
        rho_factor = self.rho_factor
        warm_excess, warm_tau = self.warm_excess, max(self.warm_tau_s, 1.0)
        rec = {k: [] for k in ("v", "a", "s", "dir", "gear", "neutral", "torque", "w", "pedal",
                               "brake", "steer", "level", "grade", "headwind", "f_brake",
                               "cruise")}
        # state
        t = 0.0
        v = 0.0
        s = float(self.rng.uniform(0, road.length_m)) if road.start_m is None else road.start_m
        direction = 1.0
        gear = self._initial_gear()
        neutral = False
        w_m = 0.0
        integ = 0.0
        v_ref = 0.0
        shift_t0 = -1.0
        shift_to = gear
        last_shift = -1e9
        k = 0
        for ph in phases:
            t_start = t
            v_start = v
            ph_done = False
            t_shift_in_phase = None
            n_shifts0 = len(self.shift_events)
            integ = 0.0
            v_ref = v
            while not ph_done:
                v_kmh = v * 3.6
                tau = t - t_start
                # ---------------- driver demand: motor torque request (N m) / neutral / brake
                brake_on = False
                steer = 0.0
                f_extra = 0.0
                f_fric = 0.0  # friction brake force the driver applies directly, N
                cruise = False
                i_cur = ratios[gear - 1]
                w_wheel = v / r
                w_eng = w_wheel * i_cur
                tmax = self._tmax(w_eng)
                want_neutral = False
                t_req = 0.0
                pedal = 0.0
                kind = ph.kind
                if kind == "standstill" or kind == "turn":
                    brake_on = True
                    f_fric = 3000.0 if v > 0 else 0.0
                    if kind == "turn":
                        direction = -direction
                        ph_done = True
                    elif tau >= ph.duration_s:
                        ph_done = True
                elif kind == "coast":
                    want_neutral = True
                    if ph.steer_at_s is not None and 0.0 <= tau - ph.steer_at_s <= 5.0:
                        steer = ph.steer_amp_deg * math.sin(2 * math.pi * (tau - ph.steer_at_s) / 5.0)
                        f_extra = veh.steering_drag_n_per_deg2 * steer * steer
                    if ph.brake_at_s is not None and 0.0 <= tau - ph.brake_at_s <= 1.2:
                        brake_on = True
                        f_fric = 1.2 * m_lin
                    if v_kmh <= ph.end_kmh:
                        ph_done = True
                else:
                    # speed-controlled kinds compute a wheel-force demand
                    if kind in ("speed", "cruise"):
                        tgt = ph.target_kmh / 3.6
                        if v_ref < tgt:
                            v_ref = min(tgt, v_ref + ph.accel_mps2 * dt)
                            a_ref = ph.accel_mps2 if v_ref < tgt else 0.0
                        else:
                            v_ref = max(tgt, v_ref - ph.decel_mps2 * dt)
                            a_ref = -ph.decel_mps2 if v_ref > tgt else 0.0
                        kp, ki = (1.2, 0.25) if kind == "cruise" else (0.8, 0.1)
                        cruise = kind == "cruise"
                    elif kind == "decel":
                        v_ref = max(0.0, v_ref - ph.decel_mps2 * dt)
                        a_ref = -ph.decel_mps2
                        kp, ki = 0.6, 0.1
                    else:  # pedal
                        a_ref = 0.0
                        kp = ki = 0.0
                    lvl = veh.road_load[self._level(v_kmh)]
                    f_ff = lvl[0] + lvl[1] * v_kmh + lvl[2] * v_kmh * v_kmh if v > 0.1 else 0.0
                    if v_ref > v + 3.0:  # the driver's reference does not run away
                        v_ref = v + 3.0
                    err = v_ref - v
                    integ = min(3.0, max(-3.0, integ + err * dt))
                    f_dem = m_lin * (a_ref + kp * err + ki * integ) + 0.9 * f_ff
                    if kind == "pedal":
                        pedal = ph.pedal_pct
                        t_req = -t_lo * r / i_cur + pedal / 100.0 * (tmax + t_lo * r / i_cur)
                    elif kind == "decel" and not ph.brake:
                        t_req = -t_lo * r / i_cur
                    else:
                        t_req = f_dem * r / i_cur
                        t_lo_m = t_lo * r / i_cur
                        if t_req >= -t_lo_m:
                            pedal = 100.0 * (t_req + t_lo_m) / max(tmax + t_lo_m, 1e-6)
                            if pedal > 100.0:
                                pedal, t_req = 100.0, tmax
                        else:
                            brake_on = True
                    if cruise:
                        pedal = 0.0
                    if kind == "speed" and tgt == 0.0 and v_ref <= 0.0 and v_kmh < 3.0:
                        brake_on, t_req, pedal = True, 0.0, 0.0  # stopping: brake firmly
                        f_fric = 3000.0 if v > 0 else 0.0
                    # end conditions
                    if kind == "speed" and abs(v_kmh - ph.target_kmh) < 0.6 and abs(v_ref - tgt) < 1e-9:
                        ph_done = True
                    elif kind == "speed" and tau > 300.0:  # unreachable target: give up
                        ph_done = True
                    elif kind == "cruise" and tau >= ph.duration_s:
                        ph_done = True
                    elif kind in ("pedal", "decel"):
                        if t_shift_in_phase is not None and t - t_shift_in_phase >= ph.after_shift_s:
                            ph_done = True
                        if kind == "pedal" and v_kmh >= ph.end_kmh > 0:
                            ph_done = True
                        if kind == "decel" and (v_kmh <= ph.end_kmh or v <= 0.0):
                            ph_done = True
                # ---------------- gearbox: neutral / engagement / shift logic
                if want_neutral:
                    neutral = True
                elif neutral:
                    neutral = False
                    if shifting_allowed:
                        g_new = gear
                        if gear == 2 and v_kmh <= strat.free_deceleration_speed_kmh:
                            g_new = 1
                        elif gear == 1 and v_kmh >= strat.upshift_speed_kmh(0.0):
                            g_new = 2
                        if g_new != gear:
                            self.shift_events.append(dict(t_s=t, kind="engage", from_gear=gear,
                                                          to_gear=g_new, vehicle_speed_kmh=v_kmh,
                                                          motor_torque_nm=0.0, brake=brake_on))
                            gear = g_new
                    i_cur = ratios[gear - 1]
                may_shift = (shifting_allowed and not neutral and shift_t0 < 0
                             and t - last_shift >= veh.shift_min_interval_s)
                if may_shift:
                    target = gear
                    if gear == 1 and v_kmh >= strat.upshift_speed_kmh(t_req):
                        target = 2
                    elif gear == 2:
                        lim = strat.braking_speed_kmh if brake_on else strat.free_deceleration_speed_kmh
                        if v_kmh <= lim:
                            target = 1
                    if target != gear:
                        shift_t0, shift_to = t, target
                        self.shift_events.append(dict(
                            t_s=t, kind="up" if target > gear else "down", from_gear=gear,
                            to_gear=target, vehicle_speed_kmh=v_kmh, motor_torque_nm=t_req,
                            accelerator_pedal_pct=pedal, brake=brake_on))
                        t_shift_in_phase = t
                factor = 1.0
                if shift_t0 >= 0:
                    ts = t - shift_t0
                    ramp = 0.375 * self.t_int
                    if ts < ramp:
                        factor = 1.0 - ts / ramp
                    elif ts < self.t_int - ramp:
                        factor = 0.0
                        if ts >= 0.5 * self.t_int:
                            gear = shift_to
                    elif ts < self.t_int:
                        gear = shift_to
                        factor = (ts - (self.t_int - ramp)) / ramp
                    else:
                        gear = shift_to
                        shift_t0 = -1.0
                        last_shift = t
                    i_cur = ratios[gear - 1]
                # ---------------- torque at the motor and forces
                w_eng = v / r * i_cur
                if neutral:
                    t_em = 0.0
                    w_m = w_m * (1.0 - dt / 3.0)
                    f_trac = 0.0
                    m_eff = m_lin
                    f_brake = 0.0
                else:
                    w_m = w_eng
                    tmax = self._tmax(w_eng)
                    treg = self._tregen(w_eng, v_kmh)
                    t_cmd = min(t_req * factor, tmax)
                    if t_cmd < -treg:
                        t_cmd = -treg
                    f_brake = 0.0
                    if brake_on and t_req < t_cmd:
                        f_brake = (t_cmd - t_req) * i_cur / r
                    t_em = t_cmd
                    t_net = t_em - (gb.drag_nm + gb.drag_nm_per_krpm * w_eng * 0.00954930)
                    e = eta if t_net >= 0 else 1.0 / eta
                    f_trac = t_net * i_cur * e / r
                    m_eff = m_lin + J * i_cur * i_cur * e / (r * r)
                f_brake += f_fric
                # road: grade, wind
                idx = int(s) % n_road
                grade = grade_tab[idx] * direction
                heading = head_tab[idx] + (0.0 if direction > 0 else math.pi)
                gi = int(t)
                gf = t - gi
                hw = wind_kmh * math.cos(heading - wind_from) + (
                    gust[gi] * (1.0 - gf) + gust[gi + 1] * gf if gi + 1 < n_gust else gust[-1])
                if v > 0.0:
                    lvl = veh.road_load[self._level(v_kmh)]
                    va = v_kmh + hw
                    warm = 1.0 + warm_excess * math.exp(-t / warm_tau)
                    f_road = lvl[0] * warm + lvl[1] * v_kmh + lvl[2] * rho_factor * va * abs(va)
                    f_res = f_road + _climb_n(veh.test_mass_kg, grade) + f_extra + f_brake
                    a = (f_trac - f_res) / m_eff
                else:
                    f_static = _climb_n(veh.test_mass_kg, grade)
                    breakaway = abs(f_static) + veh.road_load[self._level(0)][0]
                    a = (f_trac - f_static) / m_eff if f_trac > breakaway else 0.0
                    if brake_on:
                        a = 0.0
                v_new = v + a * dt
                if v_new < 0.0:
                    v_new = 0.0
                    a = -v / dt
                # record (state at t, acceleration over [t, t+dt))
                rec["v"].append(v)
                rec["a"].append(a)
                rec["s"].append(s)
                rec["dir"].append(direction)
                rec["gear"].append(gear)
                rec["neutral"].append(neutral)
                rec["torque"].append(t_em)
                rec["w"].append(w_m)
                rec["pedal"].append(pedal)
                rec["brake"].append(brake_on)
                rec["steer"].append(steer)
                rec["level"].append(SUSPENSION_CODES[self._level(v_kmh)])
                rec["grade"].append(grade)
                rec["headwind"].append(hw)
                rec["f_brake"].append(f_brake)
                rec["cruise"].append(cruise)
                s += direction * (v * dt + 0.5 * a * dt * dt)
                v = v_new
                t += dt
                k += 1
                if tau > 3600.0:
                    raise RuntimeError(
                        f"sample phase {ph.kind} ({ph.label}, target {ph.target_kmh:.1f} km/h) "
                        f"did not finish in 1 h: speed {v_kmh:.2f} km/h, gear {gear}, "
                        f"grade {grade:.4f} rad")
            if ph.label:
                self.segments.append(dict(
                    kind=ph.label, t_start_s=round(t_start, 3), t_end_s=round(t, 3),
                    speed_start_kmh=round(v_start * 3.6, 2), speed_end_kmh=round(v * 3.6, 2),
                    direction=int(direction), n_shifts=len(self.shift_events) - n_shifts0,
                    **ph.meta))
        out = {k2: np.asarray(vals) for k2, vals in rec.items()}
        out["t"] = np.arange(len(out["v"])) * dt
        return out


def _climb_n(mass_kg: float, grade_rad: float) -> float:
    """Climbing force m*g*sin(alpha) in N (equation 2.7)."""
    return mass_kg * G_MPS2 * math.sin(grade_rad)
