"""VectorDecoder equals cantools' decode_message on every frame, and the full chain
encode -> write (each format) -> read -> decode recovers the truth within the DBC resolution."""

from __future__ import annotations

import numpy as np
import pytest
from can_testlib import TEXT_FORMATS

from onroad.can.decode import VectorDecoder
from onroad.can.encode import encode_signals
from onroad.can.frames import FrameBatch
from onroad.can.io import read_recording, write_recording
from onroad.can.signal_map import SignalRef, load_signal_map


def all_signal_refs(db) -> dict[str, SignalRef]:
    return {f"{m.name}.{s.name}": SignalRef(message=m.name, signal=s.name) for m in db.messages for s in m.signals}


def test_equals_cantools_decode_message_on_every_frame(db, frames):
    decoded = VectorDecoder([db], all_signal_refs(db)).decode(frames)
    seen: dict[str, list] = {name: [] for name in decoded}
    times: dict[str, list] = {name: [] for name in decoded}
    for i in range(len(frames)):
        msg = db.get_message_by_frame_id(int(frames.arbitration_id[i]))
        for k, v in db.decode_message(msg.frame_id, frames.payload_bytes(i)).items():
            seen[f"{msg.name}.{k}"].append(v)
            times[f"{msg.name}.{k}"].append(frames.timestamp_s[i])
    assert len(seen) == sum(len(m.signals) for m in db.messages)
    for name, ref in seen.items():
        got = decoded[name]
        np.testing.assert_array_equal(got.time_s, times[name])
        assert got.source == name
        if got.is_enum:
            assert got.values.tolist() == [str(v) for v in ref], name
        else:
            np.testing.assert_allclose(got.values, np.asarray(ref, dtype=float), rtol=1e-12, atol=1e-9, err_msg=name)


@pytest.mark.parametrize("suffix", TEXT_FORMATS)
def test_round_trip_through_each_format(tmp_path, db, map_path, truth, frames, suffix):
    path = tmp_path / f"drive{suffix}"
    write_recording(path, frames)
    refs = load_signal_map(map_path, [db], [])
    decoded = VectorDecoder([db], refs).decode(read_recording(path).frames)
    assert set(decoded) == set(refs)
    for canonical, ref in refs.items():
        sig = truth[ref.message]
        order = np.argsort(sig["_t"], kind="stable")
        want = np.asarray(sig[ref.signal])[order]
        got = decoded[canonical]
        np.testing.assert_allclose(got.time_s, sig["_t"][order], atol=3e-6, rtol=0)
        if ref.values:
            lookup = {str(k): v for k, v in ref.values.items()}
            dbc_sig = db.get_message_by_name(ref.message).get_signal_by_name(ref.signal)
            raw_of = {str(n): str(r) for r, n in dbc_sig.choices.items()}
            expected = [lookup.get(w, lookup.get(raw_of.get(w))) for w in want.astype(str)]
            assert got.values.tolist() == expected, canonical
        else:
            resolution = db.get_message_by_name(ref.message).get_signal_by_name(ref.signal).scale
            np.testing.assert_allclose(got.values, want * ref.scale, atol=resolution / 2 + 1e-9, rtol=0,
                                       err_msg=canonical)


def test_units_signs_and_enumerations_in_canonical_form(db, map_path, truth, frames):
    decoded = VectorDecoder([db], load_signal_map(map_path, [db], [])).decode(frames)
    assert decoded["vehicle_speed"].unit == "km/h"  # not m/s: 60 +/- 40 km/h in the truth
    assert 19 < decoded["vehicle_speed"].values.min() and decoded["vehicle_speed"].values.max() < 101
    assert decoded["rear_motor_torque"].unit == "N m"
    # the map flips the BMS sign convention (charging positive) to discharging positive
    bms = np.asarray(truth["BMS_10"]["BMS_IstStrom"])[np.argsort(truth["BMS_10"]["_t"], kind="stable")]
    np.testing.assert_allclose(decoded["hv_battery_current"].values, -bms, atol=0.05 + 1e-9)
    assert set(decoded["suspension_level"].values) <= {"very_low", "low", "medium", "high"}
    assert set(decoded["drive_mode"].values) <= {"range", "normal", "sport", "sport_plus"}
    # 10 Hz signals have ~10x the samples of 1 Hz signals over the same minute
    assert len(decoded["vehicle_speed"]) == 600 and len(decoded["drive_mode"]) == 60


def test_short_frames_unknown_enum_values_and_missing_messages(db):
    t = np.arange(4.0)
    batch = encode_signals(db, "FW_01", {"FW_Niveau": np.array([1, 2, 5, 4]), "FW_Luft2": np.full(4, 50.0)}, t)
    batch.dlc[1] = 4  # FW_Luft2 sits in byte 4: the short frame carries FW_Niveau only
    refs = {"suspension_level": SignalRef(message="FW_01", signal="FW_Niveau", values={1: "high", "Tief": "low"}),
            "air_intake_level_2": SignalRef(message="FW_01", signal="FW_Luft2"),
            "vehicle_speed": SignalRef(message="ESP_21", signal="ESP_v_Signal")}
    out = VectorDecoder([db], refs).decode(batch)
    assert out["suspension_level"].values.tolist() == ["high", "Mittel", None, "SehrTief"]
    np.testing.assert_array_equal(out["air_intake_level_2"].time_s, [0.0, 2.0, 3.0])
    assert len(out["vehicle_speed"]) == 0 and out["vehicle_speed"].values.dtype == np.float64


def test_extended_and_standard_ids_are_not_confused(db):
    # a standard-ID frame whose 11-bit ID equals the low bits of the extended DCDC_01 ID
    dcdc = encode_signals(db, "DCDC_01", {"DCDC_Leistung": np.array([1000.0])}, np.zeros(1))
    fake = FrameBatch(np.ones(1), dcdc.arbitration_id & 0x7FF, np.zeros(1, bool), dcdc.dlc, dcdc.data)
    out = VectorDecoder([db], {"p": SignalRef(message="DCDC_01", signal="DCDC_Leistung")}).decode(
        FrameBatch.concat([dcdc, fake]))
    np.testing.assert_array_equal(out["p"].time_s, [0.0])


MUX_DBC = """VERSION ""
BU_: ECU
BO_ 500 MUX_01: 8 ECU
 SG_ Page M : 0|4@1+ (1,0) [0|15] "" ECU
 SG_ Temp_A m0 : 8|12@1- (0.1,0) [-204.8|204.7] "degC" ECU
 SG_ Temp_B m1 : 8|12@1- (0.1,0) [-204.8|204.7] "degC" ECU
 SG_ Common : 32|8@1+ (1,0) [0|255] "" ECU
"""


def test_multiplexed_signals_equal_cantools():
    import cantools

    mux_db = cantools.database.load_string(MUX_DBC)
    msg = mux_db.get_message_by_name("MUX_01")
    rng = np.random.default_rng(7)
    payloads = [msg.encode({"Page": int(p), "Temp_A" if p == 0 else "Temp_B": round(float(v), 1), "Common": int(c)})
                for p, v, c in zip(rng.integers(0, 2, 30), rng.uniform(-100, 100, 30), rng.integers(0, 255, 30))]
    batch = FrameBatch(np.arange(30.0), np.full(30, 500), np.zeros(30, bool), np.full(30, 8),
                       np.frombuffer(b"".join(payloads), np.uint8).reshape(30, 8))
    refs = {n: SignalRef(message="MUX_01", signal=n) for n in ("Page", "Temp_A", "Temp_B", "Common")}
    out = VectorDecoder([mux_db], refs).decode(batch)
    for name in refs:
        want_t, want_v = [], []
        for i, p in enumerate(payloads):
            dec = mux_db.decode_message(500, p)
            if name in dec:
                want_t.append(float(i))
                want_v.append(float(dec[name]))
        np.testing.assert_array_equal(out[name].time_s, want_t)
        np.testing.assert_allclose(out[name].values, want_v, atol=1e-9)
