"""Read a generated campaign back through the project's CAN layer (no mocks)."""

from __future__ import annotations

from pathlib import Path

import cantools
import numpy as np

from onroad.can.decode import DecodedSignal, VectorDecoder
from onroad.can.io import read_recording
from onroad.can.signal_map import load_signal_map
from onroad.schema import CAN_SIGNALS


def decoder(campaign_dir: Path) -> VectorDecoder:
    dbcs = sorted((campaign_dir / "can").glob("*.dbc"))
    dbs = [cantools.database.load_file(p) for p in dbcs]
    refs = load_signal_map(campaign_dir / "can" / "signal_map.yml", dbs, list(CAN_SIGNALS))
    return VectorDecoder(dbs, refs)


def decode_drive(campaign_dir: Path, truth, drive: str) -> dict[str, DecodedSignal]:
    rel = truth.drives[drive]["file"]
    rec = read_recording(campaign_dir / rel)
    assert not rec.truncated, rec.problem
    return decoder(campaign_dir).decode(rec.frames)


def on_truth_time(sig: DecodedSignal, truth, drive: str) -> np.ndarray:
    """Signal times as seconds since the drive start (the truth's time base)."""
    return sig.time_s - truth.drives[drive]["start_unix_s"]
