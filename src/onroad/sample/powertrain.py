"""True powertrain of the sample vehicle: motor limits, motor + inverter losses (scaled per seed),
the drivetrain loss behind the motor shaft, brake blending and lift-off recuperation, and the
battery (seed study sections 2.1.1-2.1.4, 2.3).

All functions are vectorised over numpy arrays. Conventions: motor torque ``torque_nm`` is the
electromagnetic (air-gap) torque the motor control estimates and sends on CAN, positive when
driving; motor speed ``speed_radps`` in rad/s (>= 0); powers in W; battery current positive when
discharging.

Loss model (motor + inverter), W::

    P_cu  = k_cu * (T^2 + (k_fw * T_max_base * max(0, w/w_base - 1))^2)      copper, incl. the
                                                                             field-weakening d-current
    P_fe  = (k_h * w + k_e * w^2) * (1 + c_fe_t * |T| / T_max_base)           iron (hysteresis, eddy)
    P_mech= c_fr * w + c_wind * w^3                                           friction and windage
    P_inv = P_standby + k_sw * I + k_cond * I^2,  I = |T| / T_max_base + ...  inverter (switching,
                                                                             conduction)

The drivetrain efficiency as equation 2.13 measures it (battery terminals minus auxiliary power
against the motor shaft power T*w) is then ``T*w / (T*w + P_loss)`` when motoring and
``(|T*w| - P_loss) / |T*w|`` when regenerating: the battery's internal resistance is on the
other side of the terminals and does not enter it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onroad.physics.units import RPM_PER_RADPS
from onroad.sample.errors import SampleError


LOSS_GROUPS = {"copper": ("k_cu_w_per_nm2",), "iron": ("k_h_w_per_radps", "k_e_w_per_radps2"),
               "mechanical": ("c_fr_w_per_radps", "c_wind_w_per_radps3"),
               "inverter": ("standby_w", "k_sw_w", "k_cond_w")}
"""Loss constants of each group that ``motor.loss_scale`` scales."""


@dataclass(frozen=True)
class MotorModel:
    """Torque limits and loss model of the traction motor with its inverter.

    Attributes (units in the names): ``max_torque_nm`` (base-speed region), ``max_power_w``
    (field-weakening region), ``max_speed_rpm``, ``regen_max_torque_nm``, ``regen_max_power_w``,
    ``regen_fade_kmh`` (handled by the simulation: regeneration fades out below this vehicle
    speed), loss constants ``k_cu_w_per_nm2``, ``k_fw``, ``k_h_w_per_radps``,
    ``k_e_w_per_radps2``, ``c_fe_torque``, ``c_fr_w_per_radps``, ``c_wind_w_per_radps3``,
    ``standby_w``, ``k_sw_w``, ``k_cond_w``.
    """

    max_torque_nm: float
    max_power_w: float
    max_speed_rpm: float
    regen_max_torque_nm: float
    regen_max_power_w: float
    k_cu_w_per_nm2: float
    k_fw: float
    k_h_w_per_radps: float
    k_e_w_per_radps2: float
    c_fe_torque: float
    c_fr_w_per_radps: float
    c_wind_w_per_radps3: float
    standby_w: float
    k_sw_w: float
    k_cond_w: float

    @classmethod
    def from_params(cls, p: dict) -> "MotorModel":
        """From a preset's ``motor`` mapping (powers given in kW there); an optional
        ``loss_scale`` mapping (``copper``, ``iron``, ``mechanical``, ``inverter``) multiplies
        the loss constants of each group (the per-seed draws)."""
        losses = dict(p["losses"])
        for group, keys in LOSS_GROUPS.items():
            f = float((p.get("loss_scale") or {}).get(group, 1.0))
            for k in keys:
                losses[k] = float(losses[k]) * f
        return cls(
            max_torque_nm=float(p["max_torque_nm"]),
            max_power_w=float(p["max_power_kw"]) * 1e3,
            max_speed_rpm=float(p["max_speed_rpm"]),
            regen_max_torque_nm=float(p["regen_max_torque_nm"]),
            regen_max_power_w=float(p["regen_max_power_kw"]) * 1e3,
            **{k: float(v) for k, v in losses.items()},
        )

    @property
    def base_speed_radps(self) -> float:
        """Speed where constant torque meets constant power, rad/s."""
        return self.max_power_w / self.max_torque_nm

    @property
    def max_speed_radps(self) -> float:
        return self.max_speed_rpm / RPM_PER_RADPS

    def max_torque_at(self, speed_radps) -> np.ndarray:
        """Motoring torque limit in N m at ``speed_radps``: constant up to base speed, then
        constant power; zero above the maximum motor speed."""
        w = np.abs(np.asarray(speed_radps, dtype=float))
        t = np.minimum(self.max_torque_nm, self.max_power_w / np.maximum(w, 1e-6))
        return np.where(w <= self.max_speed_radps * 1.001, t, 0.0)

    def regen_torque_at(self, speed_radps) -> np.ndarray:
        """Regeneration torque limit (a positive magnitude) in N m at ``speed_radps``."""
        w = np.abs(np.asarray(speed_radps, dtype=float))
        return np.minimum(self.regen_max_torque_nm, self.regen_max_power_w / np.maximum(w, 1e-6))

    def loss_w(self, speed_radps, torque_nm) -> np.ndarray:
        """Motor + inverter loss in W at an operating point (both directions; > 0)."""
        w = np.abs(np.asarray(speed_radps, dtype=float))
        t = np.abs(np.asarray(torque_nm, dtype=float))
        t_ref = self.max_torque_nm
        fw = self.k_fw * t_ref * np.maximum(0.0, w / self.base_speed_radps - 1.0)
        p_cu = self.k_cu_w_per_nm2 * (t * t + fw * fw)
        p_fe = (self.k_h_w_per_radps * w + self.k_e_w_per_radps2 * w * w) * (
            1.0 + self.c_fe_torque * t / t_ref
        )
        p_mech = self.c_fr_w_per_radps * w + self.c_wind_w_per_radps3 * w**3
        i_rel = np.hypot(t, fw) / t_ref
        p_inv = self.standby_w + self.k_sw_w * i_rel + self.k_cond_w * i_rel * i_rel
        return p_cu + p_fe + p_mech + p_inv

    def electrical_power_w(self, speed_radps, torque_nm) -> np.ndarray:
        """DC power the inverter draws from the HV bus in W (negative when regenerating)."""
        w = np.abs(np.asarray(speed_radps, dtype=float))
        t = np.asarray(torque_nm, dtype=float)
        return t * w + self.loss_w(w, t)

    def efficiency(self, motor_speed_rpm, motor_torque_nm, direction: str = "motoring"):
        """True drivetrain efficiency (equation 2.13) at motor speed (1/min) and torque (N m).

        ``direction="motoring"``: T*w / (T*w + P_loss); ``"regen"``: (|T*w| - P_loss) / |T*w|
        (the torque may be given with either sign). NaN where the shaft power is zero.
        """
        w = np.abs(np.asarray(motor_speed_rpm, dtype=float)) / RPM_PER_RADPS
        t = np.abs(np.asarray(motor_torque_nm, dtype=float))
        p_mech = t * w
        loss = self.loss_w(w, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            if direction == "motoring":
                eta = p_mech / (p_mech + loss)
            elif direction == "regen":
                eta = (p_mech - loss) / p_mech
            else:
                raise SampleError(f"direction must be 'motoring' or 'regen', got {direction!r}")
        return np.where(p_mech > 0.0, eta, np.nan)


@dataclass(frozen=True)
class DrivetrainModel:
    """Gearbox + final drive loss between the motor shaft and the wheels, as a loss torque at
    the motor side (N m, always >= 0, subtracted from the motor torque in either direction)::

        T_loss = (c_drag + c_churn * (n/1000)^2) * (1 + c_cold * (T_warm - T_oil)/60 K)
                 + |T| * (m0 + m1 * |T| / T_ref)
        T_oil(t) = T_warm - (T_warm - T_ambient) * exp(-t / tau_oil)

    a spin loss with oil churning (rising with the square of the motor speed ``n`` in
    1/min), more viscous when the oil is cold, plus a load-dependent mesh loss. In neutral zero
    where the motor is decoupled (the output-side bearings are part of the neutral road load);
    where it stays coupled (``vehicle.motor_coupled_in_neutral``: a single-speed reduction has
    no clutch) the spin loss at zero torque brakes the coasting car, and the preset's road load
    (the one a coastdown in neutral measures) contains its warm value
    (:meth:`neutral_spin_loss_coefficients`). No estimator of the project assumes this form. Attributes carry their units in their names;
    ``torque_ref_nm`` is the motor's maximum torque, ``oil_warm_c`` the warm oil temperature.
    """

    drag_nm: float
    churning_nm_per_krpm2: float
    mesh_loss: float
    mesh_loss_full_load: float
    cold_drag_factor: float
    oil_tau_s: float
    oil_warm_c: float
    torque_ref_nm: float

    @classmethod
    def from_params(cls, p: dict) -> "DrivetrainModel":
        """From a resolved preset's ``drivetrain`` mapping (see campaign.resolve_draws)."""
        return cls(**{k: float(p[k]) for k in (
            "drag_nm", "churning_nm_per_krpm2", "mesh_loss", "mesh_loss_full_load",
            "cold_drag_factor", "oil_tau_s", "oil_warm_c", "torque_ref_nm")})

    @property
    def mesh_efficiency(self) -> float:
        """An equivalent constant mesh efficiency (at half load; for summaries only), -."""
        return 1.0 - self.mesh_loss - 0.5 * self.mesh_loss_full_load

    def oil_temperature_c(self, time_s, ambient_c: float):
        """Oil temperature in deg C at ``time_s`` since the drive start (warming from ambient)."""
        return self.oil_warm_c - (self.oil_warm_c - ambient_c) * np.exp(
            -np.asarray(time_s, dtype=float) / self.oil_tau_s)

    def loss_torque_nm(self, torque_nm, speed_radps, oil_c):
        """Loss torque in N m at the motor side for motor torque ``torque_nm`` (either sign),
        motor speed ``speed_radps`` and oil temperature ``oil_c``; plain arithmetic, so it works
        on floats (the simulation loop) and on numpy arrays alike."""
        krpm = speed_radps * (RPM_PER_RADPS / 1000.0)
        cold = 1.0 + self.cold_drag_factor * (self.oil_warm_c - oil_c) / 60.0
        t = abs(torque_nm)
        return ((self.drag_nm + self.churning_nm_per_krpm2 * krpm * krpm) * cold
                + t * (self.mesh_loss + self.mesh_loss_full_load * t / self.torque_ref_nm))

    def neutral_spin_loss_coefficients(self, gear_ratio: float, wheel_radius_m: float
                                       ) -> tuple[float, float]:
        """``(df0_n, df2_n_per_kmh2)``: the warm spin loss at zero torque as road-load terms at
        the wheels, ``df0 + df2 v^2`` (N, v in km/h) — what a coastdown in neutral measures on
        top of the rolling and air resistance when the motor stays coupled."""
        krpm_per_kmh = gear_ratio / (3.6 * wheel_radius_m) * RPM_PER_RADPS / 1000.0
        to_wheel = gear_ratio / wheel_radius_m
        return self.drag_nm * to_wheel, self.churning_nm_per_krpm2 * krpm_per_kmh ** 2 * to_wheel

    def loss_force_n(self, motor_torque_nm, speed_kmh, gear_ratio: float, wheel_radius_m: float,
                     oil_c=None):
        """Force in N by which ``T*i/r`` exceeds the wheel force (the loss torque times
        ``i/r``), at speed ``speed_kmh``; ``oil_c`` None = warm oil. The bias a constant-speed
        estimate built on motor torque carries."""
        t = np.asarray(motor_torque_nm, dtype=float)
        w = np.asarray(speed_kmh, dtype=float) / 3.6 / wheel_radius_m * gear_ratio
        oil = self.oil_warm_c if oil_c is None else np.asarray(oil_c, dtype=float)
        return self.loss_torque_nm(t, w, oil) * gear_ratio / wheel_radius_m


GearboxModel = DrivetrainModel
"""Former name (kept for imports)."""


@dataclass(frozen=True)
class BrakeBlend:
    """How braking is shared between regeneration and the friction brakes, and the lift-off
    recuperation per setting.

    The regenerated share of a braking demand of deceleration ``a`` (m/s^2) at speed ``v``
    (km/h) is ``share(a) * fade(v)``: 1 up to ``full_regen_decel_mps2``, falling linearly over
    ``ramp_mps2`` to ``min_regen_share``; ``fade`` rises from 0 at ``fade_low_kmh`` to 1 at
    ``fade_high_kmh`` (friction takes over at high deceleration and at low speed). The motor's
    regeneration limit caps it further. ``liftoff_n`` maps a recuperation setting
    (off | low | high) to its lift-off force at the wheels, N."""

    full_regen_decel_mps2: float
    ramp_mps2: float
    min_regen_share: float
    fade_low_kmh: float
    fade_high_kmh: float
    liftoff_n: dict

    @classmethod
    def from_params(cls, p: dict) -> "BrakeBlend":
        return cls(float(p["full_regen_decel_mps2"]), float(p["ramp_mps2"]),
                   float(p["min_regen_share"]), float(p["fade_low_kmh"]),
                   float(p["fade_high_kmh"]), {k: float(v) for k, v in p["liftoff_n"].items()})

    def fade(self, v_kmh: float) -> float:
        """Low-speed fade of regeneration, 0..1 (scalar)."""
        lo, hi = self.fade_low_kmh, self.fade_high_kmh
        return min(1.0, max(0.0, (v_kmh - lo) / max(hi - lo, 1e-6)))

    def share(self, decel_mps2: float) -> float:
        """Regenerated share of the braking force at a demanded deceleration, 0..1 (scalar)."""
        x = (decel_mps2 - self.full_regen_decel_mps2) / max(self.ramp_mps2, 1e-6)
        return 1.0 - min(1.0, max(0.0, x)) * (1.0 - self.min_regen_share)

    def regen_share(self, decel_mps2, speed_kmh) -> np.ndarray:
        """Vectorised ``share(a) * fade(v)`` (the truth of the blending), 0..1."""
        a = np.asarray(decel_mps2, dtype=float)
        v = np.asarray(speed_kmh, dtype=float)
        x = np.clip((a - self.full_regen_decel_mps2) / max(self.ramp_mps2, 1e-6), 0.0, 1.0)
        f = np.clip((v - self.fade_low_kmh) / max(self.fade_high_kmh - self.fade_low_kmh, 1e-6),
                    0.0, 1.0)
        return (1.0 - x * (1.0 - self.min_regen_share)) * f


@dataclass(frozen=True)
class BatteryModel:
    """HV battery: open-circuit voltage vs SOC (piecewise linear table) and a constant internal
    resistance ``r_int_ohm``; ``capacity_ah``; the terminal current for a terminal power P is the
    physical root of ``P = (U_ocv - R*I) * I``."""

    soc_points_pct: tuple[float, ...]
    ocv_points_v: tuple[float, ...]
    r_int_ohm: float
    capacity_ah: float

    @classmethod
    def from_params(cls, p: dict) -> "BatteryModel":
        soc = tuple(float(x) for x in p["ocv_soc_pct"])
        ocv = tuple(float(x) for x in p["ocv_v"])
        if len(soc) != len(ocv) or any(np.diff(soc) <= 0):
            raise SampleError("sample_data battery.ocv_soc_pct must increase and match "
                              "battery.ocv_v in length")
        return cls(soc, ocv, float(p["r_int_ohm"]), float(p["capacity_ah"]))

    def ocv_v(self, soc_pct) -> np.ndarray:
        return np.interp(np.asarray(soc_pct, dtype=float), self.soc_points_pct, self.ocv_points_v)

    def current_a(self, power_w, soc_pct) -> tuple[np.ndarray, np.ndarray]:
        """Terminal current (A, + discharging) and terminal voltage (V) for terminal power P."""
        u0 = self.ocv_v(soc_pct)
        r = self.r_int_ohm
        disc = np.maximum(u0 * u0 - 4.0 * r * np.asarray(power_w, dtype=float), 0.0)
        i = (u0 - np.sqrt(disc)) / (2.0 * r)
        return i, u0 - r * i

    def simulate(self, power_w: np.ndarray, dt_s: float, soc0_pct: float):
        """SOC (%), current (A) and terminal voltage (V) over a power trace sampled every
        ``dt_s`` seconds. Two fixed-point passes make SOC and current consistent (the SOC
        changes by << 1 % per step, so this converges)."""
        p = np.asarray(power_w, dtype=float)
        soc = np.full(p.shape, soc0_pct)
        for _ in range(2):
            i, _u = self.current_a(p, soc)
            charge_ah = np.concatenate([[0.0], np.cumsum(i[:-1]) * dt_s / 3600.0])
            soc = soc0_pct - 100.0 * charge_ah / self.capacity_ah
        i, u = self.current_a(p, soc)
        return soc, i, u
