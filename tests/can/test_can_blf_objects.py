"""BLF object variants as Vector tools write them (CAN_MESSAGE2, CAN_FD_MESSAGE_64, object
header version 2, 10 µs timestamps, padding, b"LOBJ" inside payloads, remote and error frames):
our numpy reader returns what python-can's BLFReader returns."""

from __future__ import annotations

import struct
import zlib

import can
import numpy as np
from can.io.blf import (
    CAN_ERROR_EXT,
    CAN_ERROR_EXT_STRUCT,
    CAN_FD_MSG_64_STRUCT,
    CAN_MSG_STRUCT,
    FILE_HEADER_STRUCT,
    LOG_CONTAINER_STRUCT,
    OBJ_HEADER_BASE_STRUCT,
    OBJ_HEADER_V1_STRUCT,
    OBJ_HEADER_V2_STRUCT,
    timestamp_to_systemtime,
)

from onroad.can.io import read_recording

START_S = 1_700_000_000.0


def _object(obj_type: int, body: bytes, ticks: int, version: int = 1, ten_us: bool = False) -> bytes:
    flags = 1 if ten_us else 2
    if version == 1:
        head = OBJ_HEADER_V1_STRUCT.pack(flags, 0, 0, ticks)
    else:
        head = OBJ_HEADER_V2_STRUCT.pack(flags, 0, 0, ticks)
    header_size = OBJ_HEADER_BASE_STRUCT.size + len(head)
    size = header_size + len(body)
    obj = OBJ_HEADER_BASE_STRUCT.pack(b"LOBJ", header_size, version, size, obj_type) + head + body
    return obj + b"\x00" * (size % 4)


def _blf(path, objects: list[bytes], container_bytes: int = 300) -> None:
    inner = b"".join(objects)
    out = bytearray(b"\x00" * 144)
    for lo in range(0, len(inner), container_bytes):
        chunk = inner[lo : lo + container_bytes]
        packed = zlib.compress(chunk)
        size = 32 + len(packed)
        out += OBJ_HEADER_BASE_STRUCT.pack(b"LOBJ", 16, 1, size, 10) + LOG_CONTAINER_STRUCT.pack(2, len(chunk))
        out += packed + b"\x00" * (size % 4)
    header = [b"LOGG", 144, 5, 0, 0, 0, 2, 6, 8, 1, len(out), len(inner), len(objects), 0]
    header += list(timestamp_to_systemtime(START_S)) + list(timestamp_to_systemtime(START_S + 10))
    out[: FILE_HEADER_STRUCT.size] = FILE_HEADER_STRUCT.pack(*header)
    path.write_bytes(bytes(out))


def _objects(rng) -> list[bytes]:
    objs = []
    for i in range(120):
        kind = i % 6
        payload = bytes(rng.integers(0, 256, 8).astype(np.uint8))
        if i % 7 == 0:
            payload = b"LOBJ" + payload[4:]  # a false object signature inside the data
        ident = int(rng.integers(1, 0x7FF))
        if kind == 0:  # CAN_MESSAGE, header v1, ns
            objs.append(_object(1, CAN_MSG_STRUCT.pack(1, 0, 8, ident, payload), i * 1_000_000))
        elif kind == 1:  # CAN_MESSAGE2 (8 more bytes), header v2, 10 µs ticks
            body = CAN_MSG_STRUCT.pack(1, 0, 8, ident | 0x8000_0000, payload) + struct.pack("<LBBH", 111, 0, 0, 0)
            objs.append(_object(86, body, i * 100, version=2, ten_us=True))
        elif kind == 2:  # CAN_FD_MESSAGE_64 with 12 data bytes (DLC code 9)
            data = bytes(rng.integers(0, 256, 12).astype(np.uint8))
            body = CAN_FD_MSG_64_STRUCT.pack(1, 9, 12, 0, ident, 0, 0x1000 | 0x2000, 0, 0, 0, 0, 0, 0, 0, 0) + data
            objs.append(_object(101, body, i * 1_000_000))
        elif kind == 3:  # remote frame: not a data frame
            objs.append(_object(1, CAN_MSG_STRUCT.pack(1, 0x80, 4, ident, b"\x00" * 8), i * 1_000_000))
        elif kind == 4:  # error frame: not a data frame
            objs.append(_object(CAN_ERROR_EXT, CAN_ERROR_EXT_STRUCT.pack(1, 0, 0, 0, 0, 0, 0, 0, 0, b"\x00" * 8),
                                i * 1_000_000))
        else:  # CAN_MESSAGE with DLC 3 (garbage after the payload must not leak)
            objs.append(_object(1, CAN_MSG_STRUCT.pack(1, 0, 3, ident, payload), i * 1_000_000))
    return objs


def test_object_variants_match_python_can(tmp_path):
    path = tmp_path / "vector.blf"
    _blf(path, _objects(np.random.default_rng(11)))
    with can.BLFReader(str(path)) as reader:
        ref = [m for m in reader if not (m.is_error_frame or m.is_remote_frame)]
    res = read_recording(path)
    assert not res.truncated, res.problem
    got = res.frames
    assert len(got) == len(ref) == 80
    assert res.n_expected == 80  # 120 objects in the header, 40 remote/error frames read
    np.testing.assert_allclose(got.timestamp_s, [m.timestamp for m in ref], atol=1e-7, rtol=0)
    assert got.arbitration_id.tolist() == [m.arbitration_id for m in ref]
    assert got.is_extended_id.tolist() == [m.is_extended_id for m in ref]
    assert [got.payload_bytes(i) for i in range(len(got))] == [bytes(m.data) for m in ref]
    assert np.all(got.data[got.dlc == 3, 3:] == 0)


def test_truncated_variant_file(tmp_path):
    path = tmp_path / "vector.blf"
    _blf(path, _objects(np.random.default_rng(12)))
    raw = path.read_bytes()
    cut = tmp_path / "cut.blf"
    cut.write_bytes(raw[: int(len(raw) * 0.6)])
    with can.BLFReader(str(cut)) as reader:
        n_ref = sum(1 for m in reader if not (m.is_error_frame or m.is_remote_frame))
    res = read_recording(cut)
    assert res.truncated and "cut.blf" in res.problem
    assert len(res.frames) >= n_ref > 0
