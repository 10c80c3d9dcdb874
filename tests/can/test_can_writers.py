"""Writers: encode with the vectorised encoder, write each format, read back with python-can's
own readers and decode with cantools: the truth comes back within the DBC resolution."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.can.io import write_recording

from can_testlib import TEXT_FORMATS, TIME_TOL_S, python_can_reader


@pytest.mark.parametrize("suffix", TEXT_FORMATS)
def test_python_can_reads_our_files(tmp_path, db, truth, frames, suffix):
    path = tmp_path / f"drive{suffix}"
    write_recording(path, frames)
    with python_can_reader(path) as reader:
        msgs = [m for m in reader]
    assert len(msgs) == len(frames)
    t = np.array([m.timestamp for m in msgs])
    np.testing.assert_allclose(t, frames.timestamp_s, rtol=0, atol=TIME_TOL_S[suffix])
    assert [m.arbitration_id for m in msgs] == frames.arbitration_id.tolist()
    assert [m.is_extended_id for m in msgs] == frames.is_extended_id.tolist()
    assert all(bytes(m.data) == frames.payload_bytes(i) for i, m in enumerate(msgs))

    # cantools decodes python-can's messages back to the truth within the DBC resolution
    decoded: dict[str, dict[str, list]] = {name: {} for name in truth}
    for m in msgs:
        msg = db.get_message_by_frame_id(m.arbitration_id)
        for k, v in msg.decode(bytes(m.data), decode_choices=True).items():
            decoded[msg.name].setdefault(k, []).append(v)
    for name, sig in truth.items():
        order = np.argsort(sig["_t"], kind="stable")
        for k, want in sig.items():
            if k == "_t":
                continue
            got = decoded[name][k]
            want = np.asarray(want)[order]
            if want.dtype.kind == "U":
                assert [str(g) for g in got] == want.tolist(), k
            else:
                res = db.get_message_by_name(name).get_signal_by_name(k).scale
                got = [getattr(g, "value", g) for g in got]  # raw ints given for a VAL_ signal
                np.testing.assert_allclose(np.asarray(got, dtype=float), want, atol=res / 2 + 1e-9, rtol=0,
                                           err_msg=f"{name}.{k}")


def test_non_monotonic_and_duplicate_timestamps_are_written_as_given(tmp_path, frames):
    jumbled = frames.take(np.r_[np.arange(10), 5, 3, np.arange(10, 20)])
    for suffix in TEXT_FORMATS:
        path = tmp_path / f"j{suffix}"
        write_recording(path, jumbled)
        with python_can_reader(path) as reader:
            t = np.array([m.timestamp for m in reader])
        np.testing.assert_allclose(t, jumbled.timestamp_s, atol=TIME_TOL_S[suffix], rtol=0)
