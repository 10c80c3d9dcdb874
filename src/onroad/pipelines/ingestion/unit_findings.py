"""What the unit checks' findings do to the drives (no Kedro, no I/O): carried over within a
source (:func:`propagate_by_source`), then applied (:func:`apply_findings`). The checks
themselves are :mod:`onroad.pipelines.ingestion.unit_checks`."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np
import pandas as pd

from onroad.pipelines.ingestion.unit_checks import IDLE, WHOLE_DRIVE, CheckResult


def propagate_by_source(results: Mapping[str, list[CheckResult]], source_of: Mapping[str, str],
                        min_drives: int) -> dict[str, list[CheckResult]]:
    """Findings carried over to the drives a check could not run on (a short drive).

    A finding that removes a signal is a property of the map the drive was decoded with (one
    ``can/signal_map.yml`` for every CAN drive, one ``decoded/columns.yml`` for every decoded
    table), not of the drive. So where a check could not run on a drive that logs its signal
    (``not_checked``: too few qualifying samples) it takes the finding of its source's other
    drives, when at least ``min_drives`` of them ran it and all found the same. ``source_of``:
    drive -> ``can`` | ``decoded`` (drives without one are left as they are)."""
    out = {d: list(r) for d, r in results.items()}
    sources: dict[str, list[str]] = {}
    for drive in out:
        if source_of.get(drive):
            sources.setdefault(str(source_of[drive]), []).append(drive)
    for source, drives in sources.items():
        for check in dict.fromkeys(r.check for d in drives for r in out[d]):
            ran = [(d, r) for d in drives for r in out[d]
                   if r.check == check and r.verdict not in IDLE]
            agreed = len(ran) >= min_drives and len({r.verdict for _, r in ran}) == 1
            if not agreed or not ran[0][1].remove:
                continue
            model_drive, model = ran[0]
            lost = ("the drive is left out" if WHOLE_DRIVE in model.remove else
                    f"{', '.join(model.remove)} are left out of it")
            for drive in drives:
                out[drive] = [replace(r, verdict=model.verdict, remove=model.remove, problem=(
                    f"drive {drive}: {check} could not be checked on this drive ({r.n_samples} "
                    f"qualifying samples), but all {len(ran)} {source} drives that could be "
                    f"found {model.verdict}, and they share its map, so {lost} (the fix: see "
                    f"drive {model_drive})."))
                    if r.check == check and r.verdict == "not_checked" else r
                    for r in out[drive]]
    return out


def apply_findings(frame: pd.DataFrame, results: list[CheckResult]) -> pd.DataFrame | None:
    """The drive without what the findings invalidate: None when the drive is left out, else a
    copy with those columns NaN (not logged)."""
    remove = {c for r in results for c in r.remove}
    if WHOLE_DRIVE in remove:
        return None
    if not remove:
        return frame
    out = frame.copy()
    for col in sorted(remove):
        out[col] = np.nan
    return out
