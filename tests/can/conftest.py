"""Shared fixtures of the CAN-layer tests: a realistic DBC and synthetic drives built with it."""

from __future__ import annotations

from pathlib import Path

import cantools
import numpy as np
import pytest

from onroad.can.encode import encode_signals
from onroad.can.frames import FrameBatch

DBC_TEXT = """VERSION ""

NS_ :

BS_:

BU_: ESP MO BMS FW DCDC LWI

BO_ 253 ESP_21: 8 ESP
 SG_ ESP_v_Signal : 0|16@1+ (0.01,0) [0|655.32] "km/h" Vector__XXX
 SG_ ESP_Counter : 52|4@1+ (1,0) [0|15] "" Vector__XXX

BO_ 168 MO_HA_01: 8 MO
 SG_ MO_Ist_Moment : 0|14@1- (0.25,0) [-2048|2047.75] "Nm" Vector__XXX
 SG_ MO_Drehzahl : 16|16@1+ (0.5,0) [0|32767.5] "1/min" Vector__XXX
 SG_ MO_Gang : 32|3@1+ (1,0) [0|7] "" Vector__XXX
 SG_ MO_Neutral : 35|1@1+ (1,0) [0|1] "" Vector__XXX
 SG_ MO_Fahrpedal : 40|8@1+ (0.4,0) [0|100] "%" Vector__XXX
 SG_ MO_Bremse : 48|1@1+ (1,0) [0|1] "" Vector__XXX

BO_ 401 BMS_10: 8 BMS
 SG_ BMS_IstStrom : 7|16@0- (0.1,0) [-3276.8|3276.7] "A" Vector__XXX
 SG_ BMS_IstSpannung : 23|12@0+ (0.25,-10) [-10|1013.75] "V" Vector__XXX
 SG_ BMS_SOC : 39|8@0+ (0.5,0) [0|100] "%" Vector__XXX
 SG_ BMS_Temp : 47|10@0- (0.1,20) [-31.2|71.1] "degC" Vector__XXX

BO_ 134 LWI_01: 8 LWI
 SG_ LWI_Lenkradwinkel : 0|32@1- (1,0) [-1000|1000] "deg" Vector__XXX
 SG_ LWI_Geschw : 32|16@1+ (0.1,0) [0|1000] "deg/s" Vector__XXX

BO_ 960 FW_01: 8 FW
 SG_ FW_Niveau : 0|3@1+ (1,0) [0|7] "" Vector__XXX
 SG_ FW_Fahrmodus : 8|2@1+ (1,0) [0|3] "" Vector__XXX
 SG_ FW_Spoiler : 16|4@1+ (1,0) [0|15] "" Vector__XXX
 SG_ FW_Luft1 : 24|8@1+ (0.5,0) [0|100] "%" Vector__XXX
 SG_ FW_Luft2 : 39|8@0+ (0.5,0) [0|100] "%" Vector__XXX

BO_ 2566853172 DCDC_01: 8 DCDC
 SG_ DCDC_Leistung : 0|16@1+ (2,0) [0|131070] "W" Vector__XXX
 SG_ DCDC_Status : 16|2@1+ (1,0) [0|3] "" Vector__XXX

SIG_VALTYPE_ 134 LWI_Lenkradwinkel : 1;

VAL_ 960 FW_Niveau 1 "Hoch" 2 "Mittel" 3 "Tief" 4 "SehrTief" ;
VAL_ 960 FW_Fahrmodus 0 "Range" 1 "Normal" 2 "Sport" 3 "SportPlus" ;
VAL_ 2566853172 DCDC_Status 0 "Aus" 1 "Ein" 2 "Fehler" ;
"""

MAP_TEXT = """\
vehicle_speed: ESP_21.ESP_v_Signal
rear_motor_torque: {message: MO_HA_01, signal: MO_Ist_Moment}
engine_rpm: MO_HA_01.MO_Drehzahl
gear_selected: MO_HA_01.MO_Gang
gear_selected_neutral: MO_HA_01.MO_Neutral
accelerator_pedal: MO_HA_01.MO_Fahrpedal
brake_pedal_activated: MO_HA_01.MO_Bremse
steering_wheel_angle: LWI_01.LWI_Lenkradwinkel
hv_battery_current: {message: BMS_10, signal: BMS_IstStrom, scale: -1.0}
hv_battery_voltage: BMS_10.BMS_IstSpannung
hv_battery_soc: BMS_10.BMS_SOC
dcdc_power_hv: DCDC_01.DCDC_Leistung
suspension_level: {message: FW_01, signal: FW_Niveau, values: {1: high, 2: medium, 3: low, 4: very_low}}
drive_mode: {message: FW_01, signal: FW_Fahrmodus, values: {Range: range, Normal: normal, Sport: sport, SportPlus: sport_plus}}
spoiler_level: FW_01.FW_Spoiler
air_intake_level_1: FW_01.FW_Luft1
air_intake_level_2: FW_01.FW_Luft2
"""

T0_S = 1_561_468_874.25  # 2019-06-25 13:21:14.25 UTC


@pytest.fixture(scope="session")
def dbc_path(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("dbc") / "vehicle.dbc"
    path.write_text(DBC_TEXT, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def db(dbc_path) -> cantools.database.Database:
    return cantools.database.load_file(str(dbc_path))


@pytest.fixture(scope="session")
def map_path(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("map") / "signal_map.yml"
    path.write_text(MAP_TEXT, encoding="utf-8")
    return path


def drive_truth(duration_s: float, seed: int = 0) -> dict[str, dict[str, np.ndarray]]:
    """Physical values per message (10 Hz and 1 Hz messages with jitter), keyed by message."""
    rng = np.random.default_rng(seed)
    out: dict[str, dict[str, np.ndarray]] = {}

    def times(rate_hz: float, phase_s: float) -> np.ndarray:
        n = int(duration_s * rate_hz)
        t = T0_S + phase_s + np.arange(n) / rate_hz
        return t + rng.uniform(-0.002, 0.002, n)

    t = times(10.0, 0.003)
    speed = 60 + 40 * np.sin(np.arange(len(t)) / 300)
    out["ESP_21"] = {"_t": t, "ESP_v_Signal": speed, "ESP_Counter": np.arange(len(t)) % 16}
    t = times(10.0, 0.011)
    out["MO_HA_01"] = {
        "_t": t,
        "MO_Ist_Moment": rng.uniform(-300, 350, len(t)),
        "MO_Drehzahl": rng.uniform(0, 16000, len(t)),
        "MO_Gang": rng.integers(1, 3, len(t)),
        "MO_Neutral": rng.integers(0, 2, len(t)),
        "MO_Fahrpedal": rng.uniform(0, 100, len(t)),
        "MO_Bremse": rng.integers(0, 2, len(t)),
    }
    t = times(10.0, 0.027)
    out["BMS_10"] = {
        "_t": t,
        "BMS_IstStrom": rng.uniform(-300, 600, len(t)),
        "BMS_IstSpannung": rng.uniform(600, 850, len(t)),
        "BMS_SOC": rng.uniform(10, 95, len(t)),
        "BMS_Temp": rng.uniform(-20, 60, len(t)),
    }
    t = times(10.0, 0.041)
    out["LWI_01"] = {"_t": t, "LWI_Lenkradwinkel": rng.uniform(-500, 500, len(t)).astype(np.float32).astype(float),
                     "LWI_Geschw": rng.uniform(0, 500, len(t))}
    t = times(1.0, 0.5)
    out["FW_01"] = {
        "_t": t,
        "FW_Niveau": rng.choice(np.array(["Hoch", "Mittel", "Tief", "SehrTief"]), len(t)),
        "FW_Fahrmodus": rng.choice(np.array(["Range", "Normal", "Sport", "SportPlus"]), len(t)),
        "FW_Spoiler": rng.integers(0, 4, len(t)),
        "FW_Luft1": rng.uniform(0, 100, len(t)),
        "FW_Luft2": rng.uniform(0, 100, len(t)),
    }
    t = times(1.0, 0.7)
    out["DCDC_01"] = {"_t": t, "DCDC_Leistung": rng.uniform(0, 5000, len(t)),
                      "DCDC_Status": rng.integers(0, 3, len(t))}
    return out


def drive_frames(db, truth) -> FrameBatch:
    """All messages of a drive, merged in time order (as a logger writes them)."""
    batches = [
        encode_signals(db, name, {k: v for k, v in sig.items() if k != "_t"}, sig["_t"])
        for name, sig in truth.items()
    ]
    return FrameBatch.concat(batches).sorted_by_time()


@pytest.fixture(scope="session")
def truth(db):
    return drive_truth(60.0)


@pytest.fixture(scope="session")
def frames(db, truth) -> FrameBatch:
    return drive_frames(db, truth)
