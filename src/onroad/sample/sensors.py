"""Sensors and logger: true traces -> what the vehicle's ECUs put on CAN, what the IMU/GNSS
records on its own clock, and a logger-export table (seed study 3.2, Table 3.2).

Error model (magnitudes from the preset's ``sensors``):
- vehicle speed from the wheel speeds: ``(1 + speed_bias) * v`` (nominal vs true rolling
  radius), small noise, zero below walking speed, quantised by the DBC scale (0.01 km/h);
- motor torque is the motor control's *estimate*: ``torque_gain * T + torque_offset_nm`` + noise;
- current and voltage noise (and a current offset); latency per signal;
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
from onroad.sample.dbc import SUSPENSION_RAW, Layout
from onroad.sample.drive import DriveTruth

_DRIVE_MODE_NAME = {"range": "Range", "normal": "Normal", "sport": "Sport",
                    "sport_plus": "Sport_Plus"}
_SPOILER_NAME = {"retracted": "eingefahren", "eco": "Eco", "performance": "Performance"}


def _sampler(tr: pd.DataFrame):
    t = tr["time_s"].to_numpy()
    dt = float(t[1] - t[0])

    def num(col: str, ts: np.ndarray) -> np.ndarray:
        return np.interp(ts, t, tr[col].to_numpy(dtype=float))

    def held(col: str, ts: np.ndarray) -> np.ndarray:
        idx = np.clip(np.floor(ts / dt).astype(np.int64), 0, len(t) - 1)
        return tr[col].to_numpy()[idx]

    return num, held


def can_frames(drive: DriveTruth, layout: Layout, sens: dict, rng: np.random.Generator
               ) -> tuple[FrameBatch, dict]:
    """All CAN frames of a drive (absolute Unix time on the logger clock), plus a dict of what
    was done to them (dropout window, duplicated frame count, lost frames)."""
    tr = drive.traces
    num, held = _sampler(tr)
    dur = drive.duration_s
    t0 = drive.start_unix_s
    lat = sens["latency_s"]
    mode = drive.drive_mode
    odo0 = float(rng.uniform(8000, 30000))
    temp = drive.temperature_c
    batches = []
    for name, _fid, rate, sigs in layout.messages:
        period = 1.0 / rate
        phase = float(rng.uniform(0, period))
        k = np.arange(int((dur - phase) / period))
        ts = phase + k * period + rng.normal(scale=sens["jitter_s"], size=k.size)
        ts = np.clip(ts, 0.0, dur)
        n = ts.size
        vals: dict[str, np.ndarray] = {}
        for sname, *_rest, canonical, _table in sigs:
            if sname.endswith("_BZ"):
                vals[sname] = (k % 16).astype(float)
            elif sname == "ESP_v_Signal":
                v = num("speed_kmh", ts - lat["speed"])
                meas = v * (1.0 + sens["speed_bias"]) + rng.normal(scale=sens["speed_noise_kmh"], size=n)
                vals[sname] = np.clip(np.where(v < sens["speed_zero_below_kmh"], 0.0, meas), 0, 650)
            elif sname == "ESP_Bremsdruck":
                vals[sname] = np.clip(num("friction_brake_force_n", ts) / 60.0, 0, 300)
            elif sname == "ESP_Fahrer_bremst":
                vals[sname] = held("brake", ts).astype(float)
            elif sname == "LWI_Lenkradwinkel":
                vals[sname] = np.clip(num("steering_wheel_angle_deg", ts)
                                      + rng.normal(scale=sens["steering_noise_deg"], size=n), -800, 800)
            elif sname == "MO_HA_Ist_Moment":
                tq = num("motor_torque_nm", ts - lat["torque"])
                vals[sname] = np.clip(sens["torque_gain"] * tq + sens["torque_offset_nm"]
                                      + rng.normal(scale=sens["torque_noise_nm"], size=n), -999, 999)
            elif sname == "MO_HA_Drehzahl":
                vals[sname] = np.clip(num("motor_speed_rpm", ts - lat["torque"])
                                      + rng.normal(scale=sens["rpm_noise"], size=n), 0, 32000)
            elif sname == "GE_Gang_Ist":
                vals[sname] = held("gear", ts).astype(float)
            elif sname == "GE_Neutral":
                vals[sname] = held("neutral", ts).astype(float)
            elif sname == "MO_Fahrpedalrohwert_01":
                vals[sname] = np.clip(num("accelerator_pedal_pct", ts), 0, 100)
            elif sname == "BMS_IstStrom":  # the DBC counts charging positive
                i = num("battery_current_a", ts - lat["current"]) + sens["current_offset_a"]
                vals[sname] = -(i + rng.normal(scale=sens["current_noise_a"], size=n))
            elif sname == "BMS_IstSpannung":
                vals[sname] = num("battery_voltage_v", ts - lat["voltage"]) + rng.normal(
                    scale=sens["voltage_noise_v"], size=n)
            elif sname == "BMS_SOC_HiRes":
                vals[sname] = np.clip(num("soc_pct", ts), 0, 100)
            elif sname == "DC_HV_Leistung":
                p = num("aux_power_w", ts) + rng.normal(scale=15.0, size=n)
                vals[sname] = np.clip(p, 0, 65000) / 1000.0
            elif sname == "FW_Niveau":
                vals[sname] = np.array([SUSPENSION_RAW[x] for x in held("suspension_level", ts)],
                                       dtype=np.int64)
            elif sname == "FP_Fahrprofil":
                vals[sname] = np.full(n, _DRIVE_MODE_NAME[mode], dtype=object).astype(str)
            elif sname == "SPL_Position":
                vals[sname] = np.array([_SPOILER_NAME[x] for x in held("spoiler_level", ts)])
            elif sname == "KL_Luftklappe_1":
                vals[sname] = num("air_intake_level_1_pct", ts)
            elif sname == "KL_Luftklappe_2":
                vals[sname] = num("air_intake_level_2_pct", ts)
            elif sname == "KBI_Kilometerstand":
                dist_km = np.cumsum(tr["speed_kmh"].to_numpy()) / 3.6 * 0.01 / 1000.0
                vals[sname] = np.floor(odo0 + np.interp(ts, tr["time_s"].to_numpy(), dist_km))
            elif sname == "KBI_Aussentemperatur":
                vals[sname] = np.full(n, round(temp * 2) / 2)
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
    the matching ``columns.yml`` mapping. Battery current is exported charging-positive, the
    auxiliary power as two kW columns, GNSS altitude is included, pitch is not."""
    tr = drive.traces
    num, held = _sampler(tr)
    ts = np.arange(0.0, drive.duration_s, 0.1)
    n = ts.size
    v = num("speed_kmh", ts)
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
        "steering_wheel_angle": np.round(num("steering_wheel_angle_deg", ts), 1),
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
    aux = num("aux_power_w", ts)
    share = np.clip(0.6 + 0.1 * np.sin(ts / 300.0), 0, 1)
    df["AirCon Power [kW]"] = np.round(aux * share / 1000.0, 4)
    df["Heating Power CAN [kW]"] = np.round(aux * (1 - share) / 1000.0, 4)
    signals["dcdc_power_hv"] = {"columns": ["AirCon Power [kW]", "Heating Power CAN [kW]"],
                                "scale": 1000.0}
    df["Elevation [m]"] = np.round(num("altitude_m", ts) + rng.normal(scale=0.3, size=n), 2)
    signals["altitude"] = {"column": "Elevation [m]"}
    columns_yml = {
        "csv": {"sep": ";", "decimal": ".", "encoding": "utf-8"},
        "time": {"column": "Time [s]", "unit": "s", "origin": "drive_start"},
        "signals": signals,
    }
    return df, columns_yml
