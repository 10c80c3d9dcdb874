"""Helpers shared by the CAN tests (not fixtures)."""

from __future__ import annotations

import can

TEXT_FORMATS = [".blf", ".asc", ".log", ".trc"]
TIME_TOL_S = {".blf": 1e-6, ".asc": 1.5e-6, ".log": 1.5e-6, ".trc": 3e-6}


def python_can_reader(path):
    suffix = path.suffix
    if suffix == ".blf":
        return can.BLFReader(str(path))
    if suffix == ".asc":
        return can.ASCReader(str(path), relative_timestamp=False)
    if suffix == ".log":
        return can.CanutilsLogReader(str(path))
    return can.TRCReader(str(path))
