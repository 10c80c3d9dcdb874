"""Readers: every format returns exactly what python-can's reader returns (absolute time),
keeps non-monotonic timestamps, and reports truncation / corruption with a useful sentence."""

from __future__ import annotations

import can
import numpy as np
import pytest

from onroad.can.errors import RecordingError
from onroad.can.frames import FrameBatch
from onroad.can.io import read_recording, write_recording

from can_testlib import TEXT_FORMATS, TIME_TOL_S, python_can_reader


def _python_can_batch(path) -> FrameBatch:
    with python_can_reader(path) as reader:
        msgs = [m for m in reader if not (m.is_error_frame or m.is_remote_frame)]
    return FrameBatch(
        timestamp_s=np.array([m.timestamp for m in msgs]),
        arbitration_id=np.array([m.arbitration_id for m in msgs]),
        is_extended_id=np.array([m.is_extended_id for m in msgs]),
        dlc=np.array([len(m.data) for m in msgs]),
        data=np.array([bytes(m.data).ljust(8, b"\0") for m in msgs], dtype="S8").view(np.uint8).reshape(-1, 8),
    )


def assert_same_frames(a: FrameBatch, b: FrameBatch, atol_s: float) -> None:
    assert len(a) == len(b)
    np.testing.assert_allclose(a.timestamp_s, b.timestamp_s, rtol=0, atol=atol_s)
    np.testing.assert_array_equal(a.arbitration_id, b.arbitration_id)
    np.testing.assert_array_equal(a.is_extended_id, b.is_extended_id)
    np.testing.assert_array_equal(a.dlc, b.dlc)
    np.testing.assert_array_equal(a.data[:, :8], b.data[:, :8])


@pytest.mark.parametrize("suffix", TEXT_FORMATS)
def test_reader_equals_python_can_and_truth(tmp_path, frames, suffix):
    path = tmp_path / f"drive{suffix}"
    write_recording(path, frames)
    before = path.read_bytes()
    res = read_recording(path)
    assert not res.truncated and res.problem is None
    assert path.read_bytes() == before  # read-only
    assert_same_frames(res.frames, _python_can_batch(path), atol_s=1e-6)
    assert_same_frames(res.frames, frames, atol_s=TIME_TOL_S[suffix])
    assert res.n_expected == (len(frames) if suffix == ".blf" else None)
    assert res.frames.timestamp_s[0] > 1.5e9  # absolute Unix time, not seconds since start


def test_blf_written_by_python_can(tmp_path, frames):
    """A file from python-can's BLFWriter (other object packing) reads identically."""
    path = tmp_path / "pc.blf"
    with can.BLFWriter(str(path)) as writer:
        for i in range(len(frames)):
            writer.on_message_received(can.Message(
                timestamp=float(frames.timestamp_s[i]), arbitration_id=int(frames.arbitration_id[i]),
                is_extended_id=bool(frames.is_extended_id[i]), data=frames.payload_bytes(i)))
        writer.log_event("marker", float(frames.timestamp_s[5]))  # a non-frame object
    res = read_recording(path)
    assert not res.truncated
    assert res.n_expected == len(frames)
    assert_same_frames(res.frames, _python_can_batch(path), atol_s=1e-7)


def test_can_fd_frames_in_blf_and_log(tmp_path):
    rng = np.random.default_rng(3)
    n = 50
    dlc = rng.choice([8, 12, 64], n)
    data = rng.integers(0, 256, (n, 64)).astype(np.uint8) * (np.arange(64) < dlc[:, None])
    fd = FrameBatch(1.6e9 + np.arange(n) * 0.01, rng.integers(0, 0x7FF, n), np.zeros(n, bool), dlc, data)
    for suffix in (".blf", ".log", ".asc", ".trc"):
        path = tmp_path / f"fd{suffix}"
        write_recording(path, fd)
        res = read_recording(path)
        np.testing.assert_array_equal(res.frames.dlc, dlc)
        np.testing.assert_array_equal(res.frames.data, data)
        with python_can_reader(path) as reader:
            assert [bytes(m.data) for m in reader] == [fd.payload_bytes(i) for i in range(n)], suffix


def test_non_monotonic_and_duplicates_are_kept(tmp_path, frames):
    jumbled = frames.take(np.r_[np.arange(10), 5, 5, 3, np.arange(10, 30)])
    for suffix in TEXT_FORMATS:
        path = tmp_path / f"j{suffix}"
        write_recording(path, jumbled)
        got = read_recording(path).frames
        np.testing.assert_allclose(got.timestamp_s, jumbled.timestamp_s, atol=TIME_TOL_S[suffix], rtol=0)


def test_truncated_blf_is_detected_where_python_can_is_silent(tmp_path, frames):
    big = FrameBatch.concat([frames] * 6)  # several 128 KiB containers
    path = tmp_path / "cut.blf"
    write_recording(path, big)
    raw = path.read_bytes()
    for cut_at in (len(raw) * 2 // 3, len(raw) - 1000):
        cut = tmp_path / f"cut_{cut_at}.blf"
        cut.write_bytes(raw[:cut_at])
        with can.BLFReader(str(cut)) as reader:
            n_python_can = sum(1 for _ in reader)  # no exception, fewer frames
        assert n_python_can < len(big)
        res = read_recording(cut)
        assert res.truncated
        assert res.n_expected == len(big)
        assert n_python_can <= len(res.frames) < len(big)
        assert_same_frames(res.frames, big.take(np.arange(len(res.frames))), atol_s=1e-6)
        assert str(cut) in res.problem and "byte" in res.problem and "re-copy" in res.problem


def test_blf_cut_at_a_container_boundary_is_found_from_the_header_count(tmp_path, frames):
    big = FrameBatch.concat([frames] * 6)
    path = tmp_path / "full.blf"
    write_recording(path, big)
    raw = path.read_bytes()
    second = raw.index(b"LOBJ", 144 + 16)  # start of the second container
    cut = tmp_path / "boundary.blf"
    cut.write_bytes(raw[:second])
    res = read_recording(cut)
    assert res.truncated and 0 < len(res.frames) < len(big)
    assert f"{len(big)} objects" in res.problem


def test_corrupt_blf_container(tmp_path, frames):
    big = FrameBatch.concat([frames] * 6)
    path = tmp_path / "bad.blf"
    write_recording(path, big)
    raw = bytearray(path.read_bytes())
    second = raw.index(b"LOBJ", 144 + 16)
    raw[second + 40 : second + 140] = b"\xff" * 100  # destroy deflate data of container 2
    path.write_bytes(bytes(raw))
    res = read_recording(path)
    assert res.truncated and 0 < len(res.frames) < len(big)
    assert "inflate" in res.problem or "corrupt" in res.problem


@pytest.mark.parametrize("suffix", [".asc", ".log", ".trc"])
def test_truncated_text_line_reports_its_line_number(tmp_path, frames, suffix):
    path = tmp_path / f"drive{suffix}"
    write_recording(path, frames)
    text = path.read_text()
    lines = text.split("\n")
    # cut in the middle of the last frame line (ASC: drop End TriggerBlock too)
    last = len(lines) - (3 if suffix == ".asc" else 2)
    cut_lines = lines[:last] + [lines[last][: len(lines[last]) - 8]]
    path.write_text("\n".join(cut_lines))
    res = read_recording(path)
    assert res.truncated
    assert f"line {len(cut_lines)}" in res.problem and str(path) in res.problem
    assert len(res.frames) == len(frames) - 1


def test_asc_without_end_of_trigger_block(tmp_path, frames):
    path = tmp_path / "drive.asc"
    write_recording(path, frames)
    path.write_text(path.read_text().replace("End TriggerBlock\n", ""))
    res = read_recording(path)
    assert res.truncated and "End TriggerBlock" in res.problem
    assert len(res.frames) == len(frames)


@pytest.mark.parametrize("suffix", TEXT_FORMATS)
def test_recording_without_frames(tmp_path, suffix):
    path = tmp_path / f"empty{suffix}"
    write_recording(path, FrameBatch())
    with pytest.raises(RecordingError, match=rf"{path.name}.*no CAN data frames"):
        read_recording(path)


def test_zero_byte_file_and_wrong_content(tmp_path):
    path = tmp_path / "zero.blf"
    path.write_bytes(b"")
    with pytest.raises(RecordingError, match=r"zero\.blf.*empty \(0 bytes\)"):
        read_recording(path)
    path = tmp_path / "text.blf"
    path.write_text("this is not a BLF file\n" * 20)
    with pytest.raises(RecordingError, match=r"text\.blf is not a BLF file.*LOGG"):
        read_recording(path)


def test_unknown_suffix_and_missing_file(tmp_path, frames):
    with pytest.raises(RecordingError, match=r"drive\.csv.*'\.csv'.*\.blf, \.asc"):
        read_recording(tmp_path / "drive.csv")
    with pytest.raises(RecordingError, match="unknown suffix|not a CAN recording format"):
        write_recording(tmp_path / "drive.xyz", frames)
    with pytest.raises(RecordingError, match="missing.blf.*does not exist"):
        read_recording(tmp_path / "missing.blf")


def test_trc_versions_through_python_can(tmp_path, frames):
    """TRC 1.x is read through python-can's TRCReader; 1.0 has no start time and is refused."""
    from can.io.trc import TRCFileVersion

    sub = frames.take(np.arange(50))
    path = tmp_path / "v10.trc"
    with can.TRCWriter(str(path)) as writer:
        writer.file_version = TRCFileVersion.V1_0
        for i in range(len(sub)):
            writer.on_message_received(can.Message(timestamp=float(sub.timestamp_s[i]),
                                                   arbitration_id=int(sub.arbitration_id[i]),
                                                   is_extended_id=bool(sub.is_extended_id[i]), data=sub.payload_bytes(i)))
    with pytest.raises(RecordingError, match=r"v10\.trc.*no absolute time.*TRC 1\.1"):
        read_recording(path)
    v11 = tmp_path / "v11.trc"  # hand-written TRC 1.1 (PCAN-View layout)
    days = float(sub.timestamp_s[0] + 2209161600.0) / 86400.0  # days since 1899-12-30
    lines = [";$FILEVERSION=1.1", f";$STARTTIME={days!r}", ";"]
    for i in range(len(sub)):
        ident = int(sub.arbitration_id[i])
        sid = f"{ident:08X}" if sub.is_extended_id[i] else f"{ident:04X}"
        off = (sub.timestamp_s[i] - sub.timestamp_s[0]) * 1000
        data = sub.payload_bytes(i).hex(" ").upper()
        lines.append(f"{i + 1:>6}) {off:11.1f}  Rx {sid:>8}  {int(sub.dlc[i])}  {data}")
    v11.write_text("\n".join(lines) + "\n")
    got = read_recording(v11).frames
    np.testing.assert_allclose(got.timestamp_s, sub.timestamp_s, atol=1e-4, rtol=0)
    np.testing.assert_array_equal(got.data, sub.data)


def test_asc_event_lines_are_skipped_and_cut_lines_reported(tmp_path, frames):
    path = tmp_path / "events.asc"
    write_recording(path, frames.take(np.arange(20)))
    lines = path.read_text().split("\n")
    events = ["   0.010000 1  Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%",
              "   0.011000 1  ErrorFrame", "   0.012000 CAN 1 Status:chip status error active",
              "   0.013000 1  1F3             Rx   r 8", "// a comment"]
    path.write_text("\n".join(lines[:7] + events + lines[7:]))
    res = read_recording(path)
    assert not res.truncated, res.problem
    assert len(res.frames) == 20
    cut = lines[:-3] + ["  12.3"]  # the logger stopped right after a timestamp
    path.write_text("\n".join(cut))
    res = read_recording(path)
    assert res.truncated and f"line {len(cut)}" in res.problem and len(res.frames) == 19
