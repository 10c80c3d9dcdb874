"""Forward simulation of one drive at a fine internal step (seed study 2.2, equations 2.1-2.11).

Longitudinal dynamics with the rotating mass, per step ``dt_s`` (100 Hz by default)::

    (m + m_rot + J*i^2/r^2) * a = (T_em - T_loss) * i / r - F_road - m*g*sin(grade)
                                  - F_brake - F_corner

    F_road = f0_day*(1 + c_warm*exp(-t/tau_warm)) + f1_day*v
             + f2_day*(1 + k_yaw*b^2)*(1 - d)*v_x*|v_air|

with the day's coefficients (:class:`~onroad.sample.sim_model.VehicleDyn`), ``v_x = v +
headwind`` and ``v_air`` the relative air velocity including the crosswind (yaw angle ``b``),
``d`` the drafting reduction behind a truck, ``T_loss`` the drivetrain loss
(:class:`~onroad.sample.powertrain.DrivetrainModel`; in neutral zero where the motor is
decoupled, its zero-torque spin loss where ``motor_coupled_in_neutral``: a single-speed
reduction without a clutch) and the cornering drag ``F_corner = (m*a_y)^2 / C`` of the bicycle model, with
``a_y = v^2 tan(delta)/L`` from the steering-wheel angle (road curvature + the driver's
corrections + manoeuvres) over the steering ratio.

The driver is a PI speed controller (or a fixed pedal) acting through a pedal map
``T = -T_liftoff + p*(T_max + T_liftoff)`` (``T_liftoff`` from the drive's recuperation
setting); a demand below the lift-off recuperation presses the brake pedal and is blended:
regeneration takes the share :class:`~onroad.sample.powertrain.BrakeBlend` gives (up to the
motor's limit), friction brakes the rest. Gear changes follow :mod:`onroad.sample.shift` with a
torque interruption; the suspension level follows :mod:`onroad.sample.levelling`. The loop is
sequential and written with plain floats; everything downstream is vectorised.
"""

from __future__ import annotations

import math

import numpy as np

from onroad.physics.units import G_MPS2
from onroad.sample.environment import DayTables
from onroad.sample.levelling import LevellingState
from onroad.sample.powertrain import MotorModel
from onroad.sample.road import Road
from onroad.sample.shift import ModeStrategy
from onroad.sample.sim_model import SUSPENSION_CODES, Phase, VehicleDyn

__all__ = ["DriveSimulator", "Phase", "VehicleDyn", "SUSPENSION_CODES"]

RECORDED = ("v", "a", "s", "dir", "gear", "neutral", "torque", "w", "pedal", "brake", "steer",
            "level", "grade", "headwind", "crosswind", "draft", "f_brake", "f_roll", "f_aero",
            "f_corner", "t_loss", "cruise")
DRAFT_MIN_KMH, DRAFT_MAX_KMH = 40.0, 105.0
PEDAL_TIMEOUT_S = 180.0


class DriveSimulator:
    """Runs a list of :class:`Phase` on one road and returns 100 Hz true traces."""

    def __init__(self, veh: VehicleDyn, motor: MotorModel, road: Road, mode: str,
                 strategy: ModeStrategy | None, suspension: str, interruption_s: float,
                 tables: DayTables, rng: np.random.Generator, dt_s: float = 0.01):
        self.veh, self.motor, self.road, self.tables = veh, motor, road, tables
        self.mode, self.strategy, self.suspension = mode, strategy, suspension
        self.t_int = max(interruption_s, 0.0)
        self.rng = rng
        self.dt = dt_s
        self.segments: list[dict] = []
        self.shift_events: list[dict] = []

    def _treg_limit(self, w: float) -> float:
        m = self.motor
        return min(m.regen_max_torque_nm, m.regen_max_power_w / max(w, 1e-6))

    def _initial_gear(self) -> int:
        if self.strategy is not None and self.strategy.hold_gear is not None:
            return self.strategy.hold_gear
        return 1

    def run(self, phases: list[Phase]) -> dict[str, np.ndarray]:  # noqa: C901 (one loop)
        veh, road, dt = self.veh, self.road, self.dt
        dtm, blend = veh.drivetrain, veh.blend
        r = veh.wheel_radius_m
        ratios = veh.gear_ratios
        n_g = len(ratios)
        m_lin = veh.test_mass_kg + veh.rotating_mass_kg
        mass = veh.test_mass_kg
        J = veh.rotor_inertia_kgm2
        L, i_s = veh.wheelbase_m, veh.steering_ratio
        c_alpha, k_yaw = veh.cornering_stiffness_n_per_rad, veh.yaw_drag_per_rad2
        grade_tab, n_road = road.grade.tolist(), len(road.grade)
        head_tab = road.heading_rad.tolist()
        kappa = road.curvature_per_m if road.curvature_per_m is not None else np.zeros(n_road)
        road_sw_tab = np.rad2deg(i_s * np.arctan(L * kappa)).tolist()
        tb = self.tables
        wind_tab, wdir_tab = tb.wind_mps.tolist(), tb.wind_from_rad.tolist()
        draft_tab, corr_tab = tb.drafting.tolist(), tb.steer_corr_deg.tolist()
        n_tab = len(wind_tab)
        strat = self.strategy
        shifting_allowed = n_g > 1 and strat is not None and strat.hold_gear is None
        t_lo = veh.liftoff_regen_force_n
        warm_excess, warm_tau = veh.tyre_warmup_f0_excess, max(veh.tyre_warmup_tau_s, 1.0)
        oil_warm, amb = dtm.oil_warm_c, veh.ambient_c
        oil_tau = max(dtm.oil_tau_s, 1.0)
        coupled = veh.motor_coupled_in_neutral
        level_state = LevellingState(veh.levelling) if (
            self.suspension == "auto" and veh.levelling is not None) else None
        fixed_level = self.suspension
        rl_ref, rl_day = veh.road_load, veh.road_load_day
        t_max_nm, p_max_w = self.motor.max_torque_nm, self.motor.max_power_w
        w_max = self.motor.max_speed_radps * 1.001
        rec = {k: [] for k in RECORDED}
        ap = {k: rec[k].append for k in RECORDED}
        # state
        t = 0.0
        v = 0.0
        s = float(self.rng.uniform(0, road.length_m)) if road.start_m is None else road.start_m
        direction = 1.0
        gear = self._initial_gear()
        neutral = False
        w_m = 0.0
        shift_t0 = -1.0
        shift_to = gear
        last_shift = -1e9
        level = fixed_level if level_state is None else veh.levelling.below
        for ph in phases:
            t_start = t
            v_start = v
            ph_done = False
            t_shift_in_phase = None
            n_shifts0 = len(self.shift_events)
            integ = 0.0
            v_ref = v
            tgt = 0.0
            stall_s = 0.0      # time the pedal/free-deceleration phase makes no progress
            boost = 0.0        # pedal the driver adds on a hill the pass cannot climb, %
            forced_brake = False  # a free deceleration downhill: the driver brakes after all
            decel_rate = ph.decel_mps2
            while not ph_done:
                v_kmh = v * 3.6
                tau = t - t_start
                if level_state is not None:
                    level = level_state.step(v_kmh, dt)
                # ---------------- driver demand: motor torque request (N m) / neutral / brake
                brake_on = False
                sw_man = 0.0
                f_fric = 0.0  # friction brake force the driver applies directly, N
                cruise = False
                i_cur = ratios[gear - 1]
                w_eng = v / r * i_cur
                tmax = 0.0 if w_eng > w_max else min(t_max_nm, p_max_w / max(w_eng, 1e-6))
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
                    if ph.steer_at_s is not None and 0.0 <= tau - ph.steer_at_s <= 5.0 and v > 1.0:
                        amp = math.degrees(i_s * math.atan(L * ph.steer_ay_mps2 / (v * v)))
                        sw_man = amp * math.sin(2 * math.pi * (tau - ph.steer_at_s) / 5.0)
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
                        v_ref = max(0.0, v_ref - decel_rate * dt)
                        a_ref = -decel_rate
                        kp, ki = 0.6, 0.1
                    else:  # pedal
                        a_ref = 0.0
                        kp = ki = 0.0
                    lvl = rl_ref[level]
                    f_ff = lvl[0] + lvl[1] * v_kmh + lvl[2] * v_kmh * v_kmh if v > 0.1 else 0.0
                    if v_ref > v + 3.0:  # the driver's reference does not run away
                        v_ref = v + 3.0
                    err = v_ref - v
                    integ = min(3.0, max(-3.0, integ + err * dt))
                    f_dem = m_lin * (a_ref + kp * err + ki * integ) + 0.9 * f_ff
                    t_lo_m = t_lo * r / i_cur
                    if kind == "pedal":
                        pedal = min(100.0, ph.pedal_pct + boost)
                        t_req = -t_lo_m + pedal / 100.0 * (tmax + t_lo_m)
                    elif kind == "decel" and not (ph.brake or forced_brake):
                        t_req = -t_lo_m
                    else:
                        t_req = f_dem * r / i_cur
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
                        if tau > PEDAL_TIMEOUT_S:  # a hill the pedal cannot climb, a long descent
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
                # ---------------- torque at the motor: lift-off, blended braking, losses
                w_eng = v / r * i_cur
                t_loss = 0.0
                oil = oil_warm - (oil_warm - amb) * math.exp(-t / oil_tau)
                if neutral and coupled:  # a single-speed reduction has no clutch: the motor
                    t_em = 0.0           # turns with the wheels, its spin loss brakes them
                    w_m = w_eng
                    t_loss = dtm.loss_torque_nm(0.0, w_eng, oil)
                    f_trac = -t_loss * i_cur / r
                    m_eff = m_lin + J * i_cur * i_cur / (r * r)
                    f_brake = 0.0
                elif neutral:
                    t_em = 0.0
                    w_m = w_m * (1.0 - dt / 3.0)
                    f_trac = 0.0
                    m_eff = m_lin
                    f_brake = 0.0
                else:
                    w_m = w_eng
                    tmax = 0.0 if w_eng > w_max else min(t_max_nm, p_max_w / max(w_eng, 1e-6))
                    t_cmd = min(t_req * factor, tmax)
                    f_brake = 0.0
                    if brake_on and t_req < 0.0:  # blended braking: the regenerated share
                        decel = -t_req * i_cur / r / m_lin
                        t_cmd = max(t_cmd * blend.share(decel) * blend.fade(v_kmh),
                                    -self._treg_limit(w_eng))
                        f_brake = (t_cmd - t_req) * i_cur / r  # friction: the rest
                    elif t_cmd < 0.0:  # lift-off recuperation, faded and limited
                        t_cmd = max(t_cmd * blend.fade(v_kmh), -self._treg_limit(w_eng))
                    t_em = t_cmd
                    t_loss = dtm.loss_torque_nm(t_em, w_eng, oil)
                    f_trac = (t_em - t_loss) * i_cur / r
                    m_eff = m_lin + J * i_cur * i_cur / (r * r)
                f_brake += f_fric
                # ---------------- road: grade, curvature, wind, drafting
                idx = int(s) % n_road
                grade = grade_tab[idx] * direction
                heading = head_tab[idx] + (0.0 if direction > 0 else math.pi)
                gi = int(t)
                if gi + 1 < n_tab:
                    gf = t - gi
                    wind = wind_tab[gi] + (wind_tab[gi + 1] - wind_tab[gi]) * gf
                    wdir = wdir_tab[gi] + (wdir_tab[gi + 1] - wdir_tab[gi]) * gf
                    corr = corr_tab[gi] + (corr_tab[gi + 1] - corr_tab[gi]) * gf
                    draft = draft_tab[gi]
                else:
                    wind, wdir, corr, draft = wind_tab[-1], wdir_tab[-1], corr_tab[-1], draft_tab[-1]
                steer = road_sw_tab[idx] * direction + corr + sw_man
                rel = heading - wdir
                hw = wind * 3.6 * math.cos(rel)
                cw = -wind * 3.6 * math.sin(rel)  # air from the right positive
                if not DRAFT_MIN_KMH <= v_kmh <= DRAFT_MAX_KMH:
                    draft = 0.0
                f_roll = f_aero = f_corner = 0.0
                if v > 0.0:
                    day = rl_day[level]
                    vx = v_kmh + hw
                    beta = math.atan2(cw, vx)
                    f_roll = day[0] * (1.0 + warm_excess * math.exp(-t / warm_tau)) + day[1] * v_kmh
                    f_aero = (day[2] * (1.0 + k_yaw * beta * beta) * (1.0 - draft)
                              * vx * math.sqrt(vx * vx + cw * cw))
                    a_y = v * v * math.tan(math.radians(steer) / i_s) / L
                    f_corner = (mass * a_y) ** 2 / c_alpha
                    f_res = (f_roll + f_aero + _climb_n(mass, grade) + f_corner + f_brake)
                    a = (f_trac - f_res) / m_eff
                else:
                    f_static = _climb_n(mass, grade)
                    breakaway = abs(f_static) + rl_day[level][0]
                    a = (f_trac - f_static) / m_eff if f_trac > breakaway else 0.0
                    if brake_on:
                        a = 0.0
                v_new = v + a * dt
                if v_new < 0.0:
                    v_new = 0.0
                    a = -v / dt
                if kind == "pedal" or (kind == "decel" and not (ph.brake or forced_brake)):
                    stuck = a < 0.05 if kind == "pedal" else a > 0.0
                    stall_s = stall_s + dt if stuck and not neutral else 0.0
                    if stall_s > 6.0 and kind == "pedal":  # a hill: press the pedal further
                        boost, stall_s = boost + 10.0, 0.0
                    elif stall_s > 15.0:  # downhill, speeding up: brake after all
                        forced_brake, v_ref, decel_rate = True, v, max(ph.decel_mps2, 0.8)
                # record (state at t, acceleration over [t, t+dt))
                ap["v"](v)
                ap["a"](a)
                ap["s"](s)
                ap["dir"](direction)
                ap["gear"](gear)
                ap["neutral"](neutral)
                ap["torque"](t_em)
                ap["w"](w_m)
                ap["pedal"](pedal)
                ap["brake"](brake_on)
                ap["steer"](steer)
                ap["level"](SUSPENSION_CODES[level])
                ap["grade"](grade)
                ap["headwind"](hw)
                ap["crosswind"](cw)
                ap["draft"](draft)
                ap["f_brake"](f_brake)
                ap["f_roll"](f_roll)
                ap["f_aero"](f_aero)
                ap["f_corner"](f_corner)
                ap["t_loss"](t_loss)
                ap["cruise"](cruise)
                s += direction * (v * dt + 0.5 * a * dt * dt)
                v = v_new
                t += dt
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
