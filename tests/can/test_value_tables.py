"""Value tables (VAL_) on numeric canonical signals, as real DBCs have them: a speed's
``"SNA"`` code becomes NaN and every other frame decodes as cantools' number, a boolean's state
names and a gear signal's names are read as numbers, a map's ``values:`` gives numbers; through
the ingestion nodes a DBC with such tables gives the same primary table as one without."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import cantools
import numpy as np
import pytest

from onroad.can.decode import VectorDecoder
from onroad.can.encode import encode_signals
from onroad.can.frames import FrameBatch
from onroad.can.signal_map import SignalRef
from onroad.can.value_tables import as_number, gear_number, marker_codes

DBC = """VERSION ""

BS_:

BU_: ECU

BO_ 599 DI_speed: 8 ECU
 SG_ DI_vehicleSpeed : 12|12@1+ (0.08,-40) [-40|285] "kph" ECU
 SG_ DI_brake : 0|2@1+ (1,0) [0|1] "" ECU
 SG_ DI_gear : 4|3@1+ (1,0) [0|7] "" ECU
 SG_ DI_torque : 24|16@1- (0.25,0) [-8000|8000] "Nm" ECU

VAL_ 599 DI_vehicleSpeed 4095 "SNA" ;
VAL_ 599 DI_brake 0 "NOT_PRESSED" 1 "PRESSED" 3 "SNA" ;
VAL_ 599 DI_gear 0 "INVALID" 1 "P" 2 "R" 3 "N" 4 "D" 7 "SNA" ;
VAL_ 599 DI_torque 0 "ZERO" ;
"""


@pytest.fixture(scope="module")
def db():
    return cantools.database.load_string(DBC, "dbc")


def _frames(db, n: int = 200) -> tuple[FrameBatch, dict[str, np.ndarray]]:
    rng = np.random.default_rng(3)
    values = {"DI_vehicleSpeed": rng.uniform(0.0, 200.0, n), "DI_brake": rng.integers(0, 2, n),
              "DI_gear": rng.choice(np.array(["P", "R", "N", "D"]), n),
              "DI_torque": rng.uniform(-300.0, 300.0, n)}
    frames = encode_signals(db, "DI_speed", values, 1.7e9 + np.arange(n) * 0.1)
    frames.data[:10, 1] |= 0xF0  # raw 4095 ("SNA") in the speed field of the first 10 frames
    frames.data[:10, 2] = 0xFF
    return frames, values


def test_marker_codes_gears_and_numbers(db):
    msg = db.get_message_by_name("DI_speed")
    assert marker_codes(msg.get_signal_by_name("DI_vehicleSpeed")) == [4095]
    assert marker_codes(msg.get_signal_by_name("DI_brake")) == [3]  # outside [0, 1]
    assert marker_codes(msg.get_signal_by_name("DI_torque")) == []  # 0 N m is a value
    assert gear_number("Gang_1") == 1.0 and gear_number("2nd") == 2.0
    assert all(math.isnan(gear_number(x)) for x in ("P", "DI_GEAR_D", "Gang_10", None))
    assert as_number(True) == 1.0 and as_number("False") == 0.0 and as_number("2") == 2.0
    assert math.isnan(as_number("neutral")) and math.isnan(as_number(None))


def test_numeric_signals_with_value_tables_decode_as_numbers(db):
    frames, values = _frames(db)
    refs = {"vehicle_speed": SignalRef(message="DI_speed", signal="DI_vehicleSpeed"),
            "brake_pedal_activated": SignalRef(message="DI_speed", signal="DI_brake"),
            "gear_selected": SignalRef(message="DI_speed", signal="DI_gear"),
            "rear_motor_torque": SignalRef(message="DI_speed", signal="DI_torque"),
            "gear_selected_neutral": SignalRef(message="DI_speed", signal="DI_gear",
                                               values={"N": True, "P": False, "R": False,
                                                       "D": "false"})}
    decoder = VectorDecoder([db], refs)
    out = decoder.decode(frames)
    speed = out["vehicle_speed"].values
    assert speed.dtype == np.float64 and np.isnan(speed[:10]).all()
    reference = np.array([db.decode_message(599, bytes(frames.data[i]), decode_choices=False)
                          ["DI_vehicleSpeed"] for i in range(10, len(frames))])
    np.testing.assert_allclose(speed[10:], reference, atol=1e-9)  # cantools' number
    np.testing.assert_allclose(speed[10:], values["DI_vehicleSpeed"][10:], atol=0.04)
    np.testing.assert_array_equal(out["brake_pedal_activated"].values, values["DI_brake"])
    assert np.isnan(out["gear_selected"].values).all()  # P/R/N/D name no gear
    neutral = out["gear_selected_neutral"].values
    np.testing.assert_array_equal(neutral, (values["DI_gear"] == "N").astype(float))
    np.testing.assert_allclose(out["rear_motor_torque"].values, values["DI_torque"], atol=0.13)
    assert "4095 'SNA'" in decoder.notes["vehicle_speed"]
    assert "name no gear" in decoder.notes["gear_selected"]
    assert "3 'SNA'" in decoder.notes["brake_pedal_activated"]  # outside the signal's [0, 1]
    assert "`values:`" in decoder.notes["gear_selected_neutral"]  # 0 INVALID, 7 SNA unmapped
    assert "rear_motor_torque" not in decoder.notes  # 0 "ZERO" is a value
    # a gear table that names gears
    geared = cantools.database.load_string(DBC.replace(
        '0 "INVALID" 1 "P" 2 "R" 3 "N" 4 "D" 7 "SNA"', '1 "Gang_1" 2 "Gang_2" 7 "SNA"'), "dbc")
    g = encode_signals(geared, "DI_speed", {"DI_vehicleSpeed": 50.0, "DI_brake": 0,
                                            "DI_gear": np.array(["Gang_1", "Gang_2", "SNA"]),
                                            "DI_torque": 0.0}, 1.7e9 + np.arange(3.0))
    gear = VectorDecoder([geared], {"gear_selected": refs["gear_selected"]}).decode(g)
    np.testing.assert_array_equal(gear["gear_selected"].values, [1.0, 2.0, np.nan])


def test_a_dbc_with_value_tables_ingests_like_one_without(tmp_path):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "ingestion"))
    from campaign_builder import build_campaign
    from ingestion_testlib import run_nodes

    outs = {}
    for kind in ("plain", "tables"):
        root = tmp_path / kind
        build_campaign(root)
        if kind == "tables":
            dbc = root / "can" / "vehicle.dbc"
            dbc.write_text(dbc.read_text() + (
                'VAL_ 256 ESP_v_Signal 65535 "SNA" ;\n'
                'VAL_ 256 BR_Pedal 0 "not_pressed" 1 "pressed" ;\n'
                'VAL_ 257 GE_Neutral 0 "engaged" 1 "neutral" ;\n'
                'VAL_ 257 GE_Gang 1 "Gang_1" 2 "Gang_2" 15 "Fehler" ;\n'))
        outs[kind] = run_nodes(root)
    cols = ["vehicle_speed_kmh", "motor_torque_nm", "gear", "neutral", "brake"]
    a, b = (outs[k]["drives_primary"][cols] for k in ("plain", "tables"))
    assert a.equals(b)
    log = outs["tables"]["decode_log"]
    notes = log.loc[log["source"] == "can", "signal_notes"]
    assert notes.str.contains("65535 'SNA'").all()


def test_a_speed_with_a_value_table_is_still_converted_by_its_dbc_unit(db):
    """The unit label and the value table act together: mph converted, "SNA" NaN."""
    from onroad.can.signal_map import with_dbc_units
    from onroad.physics.units import KMH_PER_MPH

    mph = cantools.database.load_string(DBC.replace('"kph"', '"mph"'), "dbc")
    frames, values = _frames(db)
    refs, notes = with_dbc_units(
        {"vehicle_speed": SignalRef(message="DI_speed", signal="DI_vehicleSpeed")}, [mph])
    assert "converted to km/h" in notes["vehicle_speed"]
    speed = VectorDecoder([mph], refs).decode(frames)["vehicle_speed"].values
    assert np.isnan(speed[:10]).all()
    np.testing.assert_allclose(speed[10:], values["DI_vehicleSpeed"][10:] * KMH_PER_MPH, atol=0.07)


def test_a_gnss_speed_on_the_bus_is_a_number_in_kmh(db):
    """An IMU/GNSS signal logged on CAN (here speed_gnss in mph with an "SNA" code) is treated
    like the CAN signals: converted by its DBC unit, the marker code NaN."""
    from onroad.can.signal_map import with_dbc_units
    from onroad.physics.units import KMH_PER_MPH

    mph = cantools.database.load_string(DBC.replace('"kph"', '"mph"'), "dbc")
    frames, values = _frames(db)
    refs, notes = with_dbc_units(
        {"speed_gnss": SignalRef(message="DI_speed", signal="DI_vehicleSpeed")}, [mph])
    decoder = VectorDecoder([mph], refs)
    speed = decoder.decode(frames)["speed_gnss"]
    assert speed.unit == "km/h" and "converted to km/h" in notes["speed_gnss"]
    assert np.isnan(speed.values[:10]).all() and "4095 'SNA'" in decoder.notes["speed_gnss"]
    np.testing.assert_allclose(speed.values[10:], values["DI_vehicleSpeed"][10:] * KMH_PER_MPH,
                               atol=0.07)
