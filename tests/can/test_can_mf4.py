"""MF4 bus logging: raw frames round trip, python-can's MF4Reader agrees, asammdf's
extract_bus_logging equals the VectorDecoder, and damaged files are reported."""

from __future__ import annotations

import can
import numpy as np
import pytest
from asammdf import MDF, Signal

from onroad.can.decode import VectorDecoder
from onroad.can.errors import RecordingError
from onroad.can.frames import FrameBatch
from onroad.can.io import read_recording, write_recording
from onroad.can.mf4 import decode_bus_logging, read_mf4
from onroad.can.signal_map import load_signal_map


def test_round_trip_absolute_time(tmp_path, frames):
    path = tmp_path / "drive.mf4"
    write_recording(path, frames)
    before = path.read_bytes()
    res = read_recording(path)
    assert path.read_bytes() == before
    assert not res.truncated and res.n_expected == len(frames)
    np.testing.assert_allclose(res.frames.timestamp_s, frames.timestamp_s, atol=1e-6, rtol=0)
    np.testing.assert_array_equal(res.frames.arbitration_id, frames.arbitration_id)
    np.testing.assert_array_equal(res.frames.is_extended_id, frames.is_extended_id)
    np.testing.assert_array_equal(res.frames.data, frames.data)
    with MDF(str(path)) as mdf:  # the layout a Vector/CSS logger writes
        group = mdf.groups[0]
        assert group.channel_group.acq_source.bus_type == 2  # BUS_TYPE_CAN
        assert "CAN_DataFrame.DataBytes" in {c.name for c in group.channels}
        assert abs(mdf.header.start_time.timestamp() - frames.timestamp_s.min()) < 1e-6


def test_python_can_mf4_reader_agrees(tmp_path, frames):
    path = tmp_path / "drive.mf4"
    write_recording(path, frames)
    with can.MF4Reader(str(path)) as reader:
        msgs = list(reader)
    assert len(msgs) == len(frames)
    np.testing.assert_allclose([m.timestamp for m in msgs], frames.timestamp_s, atol=1e-6, rtol=0)
    assert [bytes(m.data) for m in msgs] == [frames.payload_bytes(i) for i in range(len(frames))]


def test_file_from_python_can_mf4_writer(tmp_path, frames):
    path = tmp_path / "pc.mf4"
    sub = frames.take(np.arange(200))
    with can.MF4Writer(str(path)) as writer:
        for i in range(len(sub)):
            writer.on_message_received(can.Message(
                timestamp=float(sub.timestamp_s[i]), arbitration_id=int(sub.arbitration_id[i]),
                is_extended_id=bool(sub.is_extended_id[i]), data=sub.payload_bytes(i), channel=0))
    res = read_recording(path)
    # python-can stores times relative to its own start (the wall clock when the writer opened);
    # absolute time = header start + offset must reproduce the frames' timestamps
    np.testing.assert_allclose(res.frames.timestamp_s, sub.timestamp_s, atol=1e-5, rtol=0)
    np.testing.assert_array_equal(res.frames.data, sub.data)


def test_extract_bus_logging_equals_vector_decoder(tmp_path, db, dbc_path, map_path, frames):
    path = tmp_path / "drive.mf4"
    write_recording(path, frames)
    refs = load_signal_map(map_path, [db], [])
    ours = VectorDecoder([db], refs).decode(read_recording(path).frames)
    theirs = decode_bus_logging(path, [dbc_path], [db], refs)
    assert set(ours) == set(theirs) == set(refs)
    for name in refs:
        np.testing.assert_allclose(theirs[name].time_s, ours[name].time_s, atol=1e-9, rtol=0)
        assert theirs[name].unit == ours[name].unit and theirs[name].source == ours[name].source
        if ours[name].is_enum:
            assert theirs[name].values.tolist() == ours[name].values.tolist(), name
        else:
            np.testing.assert_allclose(theirs[name].values, ours[name].values, rtol=1e-12, atol=1e-9, err_msg=name)


def test_can_fd_round_trip(tmp_path):
    n = 40
    dlc = np.where(np.arange(n) % 2, 64, 8)
    data = (np.arange(n * 64).reshape(n, 64) % 251).astype(np.uint8) * (np.arange(64) < dlc[:, None])
    fd = FrameBatch(1.7e9 + np.arange(n) * 0.01, np.full(n, 0x123), np.zeros(n, bool), dlc, data)
    path = tmp_path / "fd.mf4"
    write_recording(path, fd)
    got = read_recording(path).frames
    np.testing.assert_array_equal(got.dlc, dlc)
    np.testing.assert_array_equal(got.data, data)


def test_truncated_mf4_names_the_file(tmp_path, frames):
    path = tmp_path / "drive.mf4"
    write_recording(path, frames)
    cut = tmp_path / "cut.mf4"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(RecordingError, match=r"cut\.mf4.*truncated"):
        read_recording(cut)


def test_corrupt_data_block_keeps_the_readable_chunks(tmp_path, frames):
    big = FrameBatch.concat([frames] * 120)  # 302 400 frames in several DZ blocks
    path = tmp_path / "big.mf4"
    write_recording(path, big)
    raw = bytearray(path.read_bytes())
    blocks = [i for i in range(len(raw)) if raw[i : i + 4] == b"##DZ"]
    assert len(blocks) >= 3
    raw[blocks[-1] + 100 : blocks[-1] + 160] = b"\xff" * 60  # damage the last data block
    path.write_bytes(bytes(raw))
    res = read_recording(path)  # read in chunks of 65536 records after the first failure
    assert res.truncated and "big.mf4" in res.problem and "cannot be read from record" in res.problem
    assert 0 < len(res.frames) < len(big) and len(res.frames) % 65536 == 0
    assert res.n_expected == len(big)
    np.testing.assert_array_equal(res.frames.data, big.data[: len(res.frames)])
    small = read_mf4(path, chunk_records=4096)  # finer chunks salvage more
    assert len(res.frames) <= len(small.frames) < len(big)


def test_mf4_without_can_group(tmp_path):
    path = tmp_path / "analog.mf4"
    with MDF(version="4.10") as mdf:
        mdf.append(Signal(np.arange(10.0), np.arange(10.0), name="speed"))
        mdf.save(str(path), overwrite=True)
    with pytest.raises(RecordingError, match=r"analog\.mf4.*no CAN bus logging channel group"):
        read_recording(path)
