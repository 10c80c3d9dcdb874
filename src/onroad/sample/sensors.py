"""Sensors and logger: true traces -> what the vehicle's ECUs put on CAN, what the IMU/GNSS
records on its own clock, and a logger-export table (seed study 3.2, Table 3.2).

Error model (magnitudes from the resolved preset's ``sensors``, partly drawn per campaign):
- vehicle speed from the wheel speeds: ``(1 + speed_bias) * v(t - latency)`` (nominal vs true
  rolling radius, the drawn CAN latency), small noise, zero below walking speed, quantised by
  the DBC scale;
- steering-wheel angle: true angle + the sensor's zero offset + noise;
- motor torque is the motor control's *estimate*: ``torque_gain * T + torque_offset_nm`` + noise;
- current and voltage noise (and a current offset); latency per signal;
- ambient temperature (a slight heat soak at low speed), pressure, and the on-board
  anemometer (``speed_gain``, ``angle_gain``, ``angle_offset_deg``) where fitted;
- every message has its own phase, period (10 Hz or 1 Hz) and a few ms of jitter;
- the IMU clock is offset from the CAN clock (IMU minus CAN, unknown to the pipelines); GNSS
  speed noise; pitch = road grade + body pitch (low-passed, proportional to the longitudinal
  acceleration) + a constant mounting bias + noise; ``accel_x`` is the specific force.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from onroad.can.encode import encode_signals
from onroad.can.frames import FrameBatch
from onroad.physics.units import G_MPS2
from onroad.sample.dbc import Layout, map_to_physical
from onroad.sample.drive import DriveTruth


def _sampler(tr: pd.DataFrame):
    t = tr["time_s"].to_numpy()
    dt = float(t[1] - t[0])

    def num(col: str, ts: np.ndarray) -> np.ndarray:
        return np.interp(ts, t, tr[col].to_numpy(dtype=float))

    def held(col: str, ts: np.ndarray) -> np.ndarray:
        idx = np.clip(np.floor(ts / dt).astype(np.int64), 0, len(t) - 1)
        return tr[col].to_numpy()[idx]

    return num, held


class _Sources:
    """Sensor models: true traces -> what each signal role reads at times ``ts`` (s since the
    drive start), with the campaign's errors; canonical roles return canonical values."""

    def __init__(self, drive: DriveTruth, sens: dict, rng: np.random.Generator, extras: dict):
        self.tr = drive.traces
        self.num, self.held = _sampler(self.tr)
        self.drive, self.sens, self.rng, self.extras = drive, sens, rng, extras
        self.lat = sens["latency_s"]
        self.odo0 = float(rng.uniform(8000, 30000))
        self._dist_km = np.cumsum(self.tr["speed_kmh"].to_numpy()) / 3.6 * (
            float(self.tr["time_s"].iloc[1] - self.tr["time_s"].iloc[0])) / 1000.0

    def _noise(self, std: float, n: int) -> np.ndarray:
        return self.rng.normal(scale=std, size=n)

    def canonical(self, role: str, ts: np.ndarray) -> np.ndarray:
        num, held, sens, n = self.num, self.held, self.sens, ts.size
        if role == "vehicle_speed":
            v = num("speed_kmh", ts - self.lat["speed"])
            meas = v * (1.0 + sens["speed_bias"]) + self._noise(sens["speed_noise_kmh"], n)
            return np.where(v < sens["speed_zero_below_kmh"], 0.0, np.maximum(meas, 0.0))
        if role == "steering_wheel_angle":
            return (num("steering_wheel_angle_deg", ts) + sens["steering_offset_deg"]
                    + self._noise(sens["steering_noise_deg"], n))
        if role == "rear_motor_torque":
            return (sens["torque_gain"] * num("motor_torque_nm", ts - self.lat["torque"])
                    + sens["torque_offset_nm"] + self._noise(sens["torque_noise_nm"], n))
        if role == "engine_rpm":
            return num("motor_speed_rpm", ts - self.lat["torque"]) + self._noise(sens["rpm_noise"], n)
        if role == "hv_battery_current":
            return (num("battery_current_a", ts - self.lat["current"]) + sens["current_offset_a"]
                    + self._noise(sens["current_noise_a"], n))
        if role == "hv_battery_voltage":
            return num("battery_voltage_v", ts - self.lat["voltage"]) + self._noise(
                sens["voltage_noise_v"], n)
        if role == "dcdc_power_hv":
            return num("aux_power_w", ts) + self._noise(15.0, n)
        if role == "ambient_temperature":  # the logger's sensor box: slight heat soak when slow
            v = num("speed_kmh", ts)
            return (self.drive.temperature_c + 0.6 * np.exp(-v / 15.0) + self._noise(0.1, n))
        if role == "ambient_pressure":
            return np.full(n, self.drive.conditions["ambient_pressure_kpa"]) + self._noise(0.03, n)
        if role in ("relative_air_speed", "relative_air_angle"):
            an = self.extras["anemometer"]
            if role == "relative_air_speed":
                return an["speed_gain"] * num("relative_air_speed_kmh", ts) + self._noise(0.3, n)
            return (an["angle_gain"] * num("yaw_angle_deg", ts) + an["angle_offset_deg"]
                    + self._noise(0.3, n))
        direct = {"brake_pedal_activated": ("brake", True), "gear_selected": ("gear", True),
                  "gear_selected_neutral": ("neutral", True),
                  "accelerator_pedal": ("accelerator_pedal_pct", False),
                  "hv_battery_soc": ("soc_pct", False),
                  "suspension_level": ("suspension_level", True),
                  "spoiler_level": ("spoiler_level", True),
                  "air_intake_level_1": ("air_intake_level_1_pct", False),
                  "air_intake_level_2": ("air_intake_level_2_pct", False)}
        if role == "drive_mode":
            return np.full(n, self.drive.drive_mode, dtype=object)
        col, is_held = direct[role]
        x = held(col, ts) if is_held else num(col, ts)
        return x.astype(float) if x.dtype == bool else x

    def extra(self, role: str, ts: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Unmapped signals (DBC physical values)."""
        num = self.num
        if role == "x:counter":
            return (k % 16).astype(float)
        if role == "x:brake_pressure":
            return num("friction_brake_force_n", ts) / 60.0
        if role == "x:odometer":
            return np.floor(self.odo0 + np.interp(ts, self.tr["time_s"].to_numpy(), self._dist_km))
        if role == "x:car_outside_temperature":  # the car's own sensor: heat soak when slow
            v = num("speed_kmh", ts)
            return np.round((self.drive.temperature_c + 2.5 * np.exp(-v / 20.0)) * 2) / 2
        if role == "x:gear_lever":
            neutral = self.held("neutral", ts)
            drive_pos = "B" if self.drive.conditions.get("recuperation") == "high" else "D"
            return np.where(neutral, "N", drive_pos)
        raise ValueError(f"unknown sample signal role {role!r}")


def can_frames(drive: DriveTruth, layout: Layout, sens: dict, rng: np.random.Generator,
               extras: dict | None = None) -> tuple[FrameBatch, dict]:
    """All CAN frames of a drive (absolute Unix time on the logger clock), plus a dict of what
    was done to them (dropout window, duplicated frame count, lost frames). ``extras``:
    ``ambient_on_can`` (send the ambient sensor box's message on this drive), ``anemometer``
    (its calibration, or None when not fitted)."""
    extras = extras or {}
    src = _Sources(drive, sens, rng, extras)
    dur = drive.duration_s
    t0 = drive.start_unix_s
    skip = set()
    if not extras.get("ambient_on_can"):
        skip |= {"ambient_temperature", "ambient_pressure"}
    if not extras.get("anemometer"):
        skip |= {"relative_air_speed", "relative_air_angle"}
    batches = []
    for name, _fid, rate, sigs in layout.messages:
        if {s[9] for s in sigs} & skip:
            continue
        period = 1.0 / rate
        phase = float(rng.uniform(0, period))
        k = np.arange(int((dur - phase) / period))
        ts = phase + k * period + rng.normal(scale=sens["jitter_s"], size=k.size)
        ts = np.clip(ts, 0.0, dur)
        msg = layout.db.get_message_by_name(name)
        vals: dict[str, np.ndarray] = {}
        for sdef in sigs:
            sname, role = sdef[0], str(sdef[9])
            if role.startswith("x:"):
                x = src.extra(role, ts, k)
            else:
                x = map_to_physical(layout.signal_map[role], src.canonical(role, ts))
            if x.dtype.kind == "f":
                sig = msg.get_signal_by_name(sname)
                x = np.clip(x, sig.minimum, sig.maximum)
            vals[sname] = x
        batches.append(encode_signals(layout.db, name, vals, t0 + ts))
    frames = FrameBatch.concat(batches).sorted_by_time()
    info: dict = {"n_frames_lost": 0, "dropout": None, "n_duplicates": 0}
    keep = rng.uniform(size=len(frames)) > 0.001  # single frames lost on the bus
    info["n_frames_lost"] = int((~keep).sum())
    if drive.spec.get("dropout"):
        d = float(sens["dropout"]["duration_s"])
        td = float(rng.uniform(0.3, 0.7) * dur)
        rel = frames.timestamp_s - t0
        keep &= ~((rel >= td) & (rel < td + d))
        info["dropout"] = {"t_start_s": round(td, 3), "t_end_s": round(td + d, 3)}
    frames = frames.take(np.flatnonzero(keep))
    if drive.spec.get("duplicates"):
        nd = int(sens["duplicates"]["n"])
        dup = np.sort(rng.choice(len(frames), size=nd, replace=False))
        idx = np.sort(np.concatenate([np.arange(len(frames)), dup]))
        frames = frames.take(idx)
        info["n_duplicates"] = nd
    return frames, info


def imu_table(drive: DriveTruth, imu: dict, offset_s: float, bias_deg: float,
              rng: np.random.Generator) -> pd.DataFrame:
    """The IMU/GNSS export (contract ``imu/<drive>.csv``) on the IMU clock: ``time`` = CAN
    time + ``offset_s``. Starts a little after and ends a little before the CAN recording."""
    tr = drive.traces
    num, _held = _sampler(tr)
    dt_imu = 1.0 / float(imu["rate_hz"])
    t_can = np.arange(float(rng.uniform(1.0, 4.0)), drive.duration_s - float(rng.uniform(1, 4)),
                      dt_imu)
    n = t_can.size
    a = num("acceleration_mps2", t_can)
    # body pitch: first-order lag of k*a (nose up when accelerating)
    tau = float(imu["body_pitch_tau_s"])
    alpha = dt_imu / (tau + dt_imu)
    target = float(imu["body_pitch_deg_per_mps2"]) * a
    body = lfilter([alpha], [1.0, -(1.0 - alpha)], target, zi=[target[0] * (1 - alpha)])[0]
    grade_deg = np.rad2deg(num("grade_rad", t_can))
    pitch = grade_deg + body + bias_deg + rng.normal(scale=imu["pitch_noise_deg"], size=n)
    theta = np.deg2rad(grade_deg + body + bias_deg)
    v = num("speed_kmh", t_can)
    return pd.DataFrame({
        "time": drive.start_unix_s + t_can + offset_s,
        "speed_gnss": np.maximum(v + rng.normal(scale=imu["gnss_speed_noise_kmh"], size=n), 0.0),
        "pitch": pitch,
        "latitude": num("latitude_deg", t_can),
        "longitude": num("longitude_deg", t_can),
        "altitude": num("altitude_m", t_can) + rng.normal(scale=imu["altitude_noise_m"], size=n),
        "accel_x": a + G_MPS2 * np.sin(theta) + rng.normal(scale=imu["accel_noise_mps2"], size=n),
    })


DECODED_COLUMNS = {
    "vehicle_speed": ("Velocity [km/h]", 1.0),
    "engine_rpm": ("Motor Speed [rpm]", 1.0),
    "rear_motor_torque": ("Motor Torque [Nm]", 1.0),
    "gear_selected": ("Gear [-]", 1.0),
    "gear_selected_neutral": ("Neutral [-]", 1.0),
    "accelerator_pedal": ("Accelerator Pedal [%]", 1.0),
    "brake_pedal_activated": ("Brake Pedal [-]", 1.0),
    "steering_wheel_angle": ("Steering Wheel Angle [deg]", 1.0),
    "hv_battery_current": ("Battery Current [A]", -1.0),
    "hv_battery_voltage": ("Battery Voltage [V]", 1.0),
    "hv_battery_soc": ("SOC [%]", 1.0),
    "suspension_level": ("Suspension Level", 1.0),
    "drive_mode": ("Drive Mode", 1.0),
}
"""Logger-export columns of the decoded drive: canonical -> (column, scale to canonical)."""


def decoded_table(drive: DriveTruth, sens: dict, rng: np.random.Generator,
                  logged: list[str]) -> tuple[pd.DataFrame, dict]:
    """A 10 Hz logger export with its own column names and units (time from drive start), and
    the matching ``columns.yml`` mapping. The sensor errors are those of the CAN signals (speed
    bias and latency, torque gain, steering offset). Battery current is exported
    charging-positive, the auxiliary power as three kW columns (air conditioning, heating, DCDC)
    that ``columns.yml`` sums into ``dcdc_power_hv`` (without ``dcdc_power_hv`` in ``logged``
    the DCDC column is missing, as in public datasets that log only heating and air
    conditioning); GNSS altitude is included, pitch is not."""
    tr = drive.traces
    num, held = _sampler(tr)
    ts = np.arange(0.0, drive.duration_s, 0.1)
    n = ts.size
    v = num("speed_kmh", ts - sens["latency_s"]["speed"])
    vals = {
        "vehicle_speed": np.round(np.where(v < sens["speed_zero_below_kmh"], 0.0,
                                           v * (1 + sens["speed_bias"])), 2),
        "engine_rpm": np.round(num("motor_speed_rpm", ts), 1),
        "rear_motor_torque": np.round(sens["torque_gain"] * num("motor_torque_nm", ts)
                                      + sens["torque_offset_nm"]
                                      + rng.normal(scale=sens["torque_noise_nm"], size=n), 1),
        "gear_selected": held("gear", ts).astype(int),
        "gear_selected_neutral": held("neutral", ts).astype(int),
        "accelerator_pedal": np.round(num("accelerator_pedal_pct", ts), 1),
        "brake_pedal_activated": held("brake", ts).astype(int),
        "steering_wheel_angle": np.round(num("steering_wheel_angle_deg", ts)
                                         + sens["steering_offset_deg"], 1),
        "hv_battery_current": np.round(-(num("battery_current_a", ts) + sens["current_offset_a"]
                                         + rng.normal(scale=sens["current_noise_a"], size=n)), 2),
        "hv_battery_voltage": np.round(num("battery_voltage_v", ts)
                                       + rng.normal(scale=sens["voltage_noise_v"], size=n), 2),
        "hv_battery_soc": np.round(num("soc_pct", ts), 2),
        "suspension_level": held("suspension_level", ts),
        "drive_mode": np.full(n, drive.drive_mode, dtype=object),
    }
    df = pd.DataFrame({"Time [s]": np.round(ts, 3)})
    signals: dict[str, dict] = {}
    for canonical, (col, scale) in DECODED_COLUMNS.items():
        if canonical not in logged:
            continue
        df[col] = vals[canonical]
        signals[canonical] = {"column": col} if scale == 1.0 else {"column": col, "scale": scale}
    aux, heat, cool = (num(c, ts) for c in ("aux_power_w", "heating_power_w", "cooling_power_w"))
    df["AirCon Power [kW]"] = np.round(cool / 1000.0, 4)
    df["Heating Power CAN [kW]"] = np.round(heat / 1000.0, 4)
    aux_columns = ["AirCon Power [kW]", "Heating Power CAN [kW]"]
    if "dcdc_power_hv" in logged:  # else, as in public datasets, the DCDC (12 V) load is missing
        df["DCDC Power [kW]"] = np.round((aux - heat - cool) / 1000.0, 4)
        aux_columns.append("DCDC Power [kW]")
    signals["dcdc_power_hv"] = {"columns": aux_columns, "scale": 1000.0}
    df["Elevation [m]"] = np.round(num("altitude_m", ts) + rng.normal(scale=0.3, size=n), 2)
    signals["altitude"] = {"column": "Elevation [m]"}
    columns_yml = {
        "csv": {"sep": ";", "decimal": ".", "encoding": "utf-8"},
        "time": {"column": "Time [s]", "unit": "s", "origin": "drive_start"},
        "signals": signals,
    }
    return df, columns_yml
