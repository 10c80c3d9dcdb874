"""The vectorised encoder produces cantools' bytes, and refuses values it cannot carry."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.can.encode import encode_signals
from onroad.can.errors import CanError, EncodeError


def test_payload_equals_cantools_encode(db, truth):
    for name, sig in truth.items():
        values = {k: v for k, v in sig.items() if k != "_t"}
        batch = encode_signals(db, name, values, sig["_t"])
        msg = db.get_message_by_name(name)
        assert len(batch) == len(sig["_t"])
        assert np.all(batch.arbitration_id == msg.frame_id)
        assert np.all(batch.is_extended_id == msg.is_extended_frame)
        for i in range(len(batch)):
            row = {k: (str(v[i]) if v.dtype.kind == "U" else v[i].item()) for k, v in values.items()}
            assert batch.payload_bytes(i) == msg.encode(row, scaling=True, strict=False), (name, i, row)


def test_out_of_range_names_message_and_signal(db):
    t = np.arange(3.0)
    with pytest.raises(EncodeError, match=r"ESP_21\.ESP_v_Signal.*700.*maximum") as err:
        encode_signals(db, "ESP_21", {"ESP_v_Signal": np.array([10.0, 700.0, 20.0])}, t)
    assert isinstance(err.value, CanError) and isinstance(err.value, ValueError)


def test_raw_overflow_without_dbc_range(db):
    # ESP_Counter is 4 bits: 16 does not fit even though [0|15] is also the range
    with pytest.raises(EncodeError, match=r"ESP_21\.ESP_Counter"):
        encode_signals(db, "ESP_21", {"ESP_Counter": np.array([16])}, np.zeros(1))


def test_enumeration_names_and_raw_ints(db):
    t = np.arange(2.0)
    by_name = encode_signals(db, "FW_01", {"FW_Niveau": np.array(["Tief", "Hoch"])}, t)
    by_raw = encode_signals(db, "FW_01", {"FW_Niveau": np.array([3, 1])}, t)
    np.testing.assert_array_equal(by_name.data, by_raw.data)
    with pytest.raises(EncodeError, match=r"FW_01\.FW_Niveau.*'Tif'.*Tief"):
        encode_signals(db, "FW_01", {"FW_Niveau": np.array(["Tif", "Hoch"])}, t)


def test_unknown_message_and_signal(db):
    with pytest.raises(EncodeError, match="ESP_22.*ESP_21"):
        encode_signals(db, "ESP_22", {}, np.zeros(1))
    with pytest.raises(EncodeError, match="ESP_v_Signall.*ESP_v_Signal"):
        encode_signals(db, "ESP_21", {"ESP_v_Signall": np.zeros(1)}, np.zeros(1))


def test_length_mismatch_and_nan(db):
    with pytest.raises(EncodeError, match="2 values for 3 timestamps"):
        encode_signals(db, "ESP_21", {"ESP_v_Signal": np.zeros(2)}, np.zeros(3))
    with pytest.raises(EncodeError, match="NaN"):
        encode_signals(db, "ESP_21", {"ESP_v_Signal": np.array([np.nan])}, np.zeros(1))
