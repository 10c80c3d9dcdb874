"""FrameBatch invariants, and our text readers on files written by python-can's own writers."""

from __future__ import annotations

import can
import numpy as np
import pytest
from can_testlib import python_can_reader

from onroad.can.frames import FrameBatch
from onroad.can.io import read_recording


def test_concat_widens_and_sort_is_stable():
    a = FrameBatch(np.array([2.0, 1.0]), np.array([1, 2]), np.zeros(2, bool), np.array([8, 8]),
                   np.ones((2, 8), np.uint8))
    b = FrameBatch(np.array([1.0]), np.array([3]), np.ones(1, bool), np.array([64]), np.full((1, 64), 7, np.uint8))
    c = FrameBatch.concat([a, b])
    assert len(c) == 3 and c.width == 64
    assert np.all(c.data[:2, 8:] == 0) and np.all(c.data[2] == 7)
    s = c.sorted_by_time()
    assert s.arbitration_id.tolist() == [2, 3, 1]  # equal times keep their order
    assert len(FrameBatch.concat([])) == 0
    assert FrameBatch(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0)).data.shape == (0, 8)


def test_column_length_mismatch_is_refused():
    with pytest.raises(ValueError, match="arbitration_id has 1 rows"):
        FrameBatch(np.zeros(2), np.zeros(1), np.zeros(2, bool), np.zeros(2), np.zeros((2, 8)))


@pytest.mark.parametrize("writer_cls,suffix", [(can.ASCWriter, ".asc"), (can.CanutilsLogWriter, ".log"),
                                               (can.TRCWriter, ".trc"), (can.BLFWriter, ".blf")])
def test_files_written_by_python_can(tmp_path, frames, writer_cls, suffix):
    path = tmp_path / f"pc{suffix}"
    sub = frames.take(np.arange(300))
    with writer_cls(str(path)) as writer:
        for i in range(len(sub)):
            writer.on_message_received(can.Message(
                timestamp=float(sub.timestamp_s[i]), arbitration_id=int(sub.arbitration_id[i]),
                is_extended_id=bool(sub.is_extended_id[i]), data=sub.payload_bytes(i), channel=0))
    got = read_recording(path)
    assert not got.truncated, got.problem
    with python_can_reader(path) as reader:
        ref = list(reader)
    np.testing.assert_allclose(got.frames.timestamp_s, [m.timestamp for m in ref], atol=1e-6, rtol=0)
    assert [got.frames.payload_bytes(i) for i in range(len(ref))] == [bytes(m.data) for m in ref]
    assert got.frames.arbitration_id.tolist() == [m.arbitration_id for m in ref]
    assert got.frames.is_extended_id.tolist() == [m.is_extended_id for m in ref]
