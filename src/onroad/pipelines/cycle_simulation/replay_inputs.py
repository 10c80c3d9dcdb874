"""What of a drive's log the replay leaves out or reads differently: charging stops
(:mod:`onroad.simulation.charging`) and the signals a drive does not log (the primary table
fills a flag that is not logged with False). Steps of
:func:`onroad.pipelines.cycle_simulation.replay_nodes.replay_drives`."""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.simulation.charging import find_charging_stops

log = logging.getLogger(__name__)


def without_charging_stops(drives_primary: pd.DataFrame, params: Mapping[str, Any] | None
                            ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """``drives_primary`` with its charging stops (:mod:`onroad.simulation.charging`, conf
    ``replay.charging``) left out of the replay as a gap is, and the per-drive summary of what
    was left out (a warning names each drive)."""
    mask, charged = find_charging_stops(drives_primary, params)
    for drive, row in charged.iterrows():
        log.warning("replay: drive %s charged at standstill for %.0f s (%.2f kWh into the battery, "
                    "up to %.1f kW): that standstill is left out of its measured and simulated "
                    "energy (replay.charging)", drive, row["charging_s"], row["charging_kwh"],
                    row["charging_max_kw"])
    if not mask.any():
        return drives_primary, charged
    gap = (drives_primary["gap"].fillna(False).to_numpy(bool) if "gap" in drives_primary
           else np.zeros(len(drives_primary), dtype=bool))
    return drives_primary.assign(gap=gap | mask), charged


def drives_without(ingestion_report: pd.DataFrame | None, signal: str) -> set[str]:
    """Drives whose ``signals_missing`` (ingestion report, ``;``-separated canonical names)
    name ``signal``: the primary table fills such a flag with False, which reads as "never
    pressed"."""
    if ingestion_report is None or "signals_missing" not in ingestion_report:
        return set()
    missing = ingestion_report["signals_missing"].fillna("").astype(str)
    return {str(d) for d, m in zip(ingestion_report["drive"], missing) if signal in m.split(";")}
