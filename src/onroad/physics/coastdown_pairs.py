"""Opposite-direction run pairs of the coastdown-time method (UN GTR 15 Annex 4 §4.3.1.3).

A run's direction is its mean GNSS heading or, without one, the bearing from its start to its
end position; :func:`pair_opposite_runs` pairs each run with the next later run of the same drive
driven the other way over the same stretch. Re-exported by
:mod:`onroad.physics.coastdown_precision`.

Plain numerics (numpy/pandas); nothing here knows about Kedro.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from onroad.physics.geodesy import distance_m


class CoastdownPrecisionError(ValueError):
    """A run or pair table lacks a column or holds values the method cannot use."""


def _heading_difference_deg(a: float, b: float) -> float:
    return float(abs((a - b + 180.0) % 360.0 - 180.0))


def _bearing_deg(lat1, lon1, lat2, lon2) -> float:
    """Initial bearing from point 1 to point 2, degrees clockwise from north."""
    p1, p2, dl = np.radians(lat1), np.radians(lat2), np.radians(lon2 - lon1)
    x = np.sin(dl) * np.cos(p2)
    y = np.cos(p1) * np.sin(p2) - np.sin(p1) * np.cos(p2) * np.cos(dl)
    return float(np.degrees(np.arctan2(x, y)) % 360.0)


def _distance_m(lat1, lon1, lat2, lon2) -> float:
    """Equirectangular distance in m (ample for points a few km apart)."""
    return float(distance_m(lat1, lon1, lat2, lon2))


_POSITION_COLUMNS = ("start_lat_deg", "start_lon_deg", "end_lat_deg", "end_lon_deg")
_PAIR_COLUMNS = ["drive", "segment_a", "segment_b", "method", "heading_difference_deg"]


def _run_direction(rec: dict, has_positions: bool) -> tuple[float, str | None, tuple | None]:
    """(direction deg, its source "heading" | "alternation" | None, midpoint (lat, lon) | None)."""
    pos = [float(rec[c]) for c in _POSITION_COLUMNS] if has_positions else [np.nan] * 4
    ok_pos = bool(np.all(np.isfinite(pos)))
    midpoint = ((pos[0] + pos[2]) / 2, (pos[1] + pos[3]) / 2) if ok_pos else None
    h = float(rec["heading_deg"]) if pd.notna(rec["heading_deg"]) else np.nan
    if np.isfinite(h):
        return h % 360.0, "heading", midpoint
    if ok_pos and _distance_m(*pos) > 1.0:
        return _bearing_deg(*pos), "alternation", midpoint
    return np.nan, None, midpoint


@dataclass(frozen=True)
class _PairRules:
    """What two runs must satisfy to be paired (the arguments of :func:`pair_opposite_runs`);
    ``check_speed``: the speed overlap is checked (its limit and columns are there)."""

    min_heading_difference_deg: float
    max_midpoint_distance_m: float | None
    max_gap_s: float | None
    min_speed_overlap_kmh: float | None
    check_speed: bool

    def too_far_apart(self, mid_a: tuple | None, mid_b: tuple | None) -> bool:
        """Both runs have midpoints (lat, lon) more than ``max_midpoint_distance_m`` apart."""
        return bool(
            self.max_midpoint_distance_m is not None
            and mid_a
            and mid_b
            and _distance_m(*mid_a, *mid_b) > self.max_midpoint_distance_m
        )

    def speeds_too_apart(self, a: dict, b: dict) -> bool:
        """The runs share less than ``min_speed_overlap_kmh`` of their speed spans (km/h)."""
        return bool(self.check_speed and (
            min(a["v_max_kmh"], b["v_max_kmh"]) - max(a["v_min_kmh"], b["v_min_kmh"])
            < self.min_speed_overlap_kmh
        ))


def _check_run_table(runs: pd.DataFrame) -> None:
    need = {"drive", "segment", "start_time_s", "heading_deg"}
    missing = need - set(runs.columns)
    if missing:
        raise CoastdownPrecisionError(
            f"the run table lacks column(s) {sorted(missing)}; it needs {sorted(need)} and "
            "optionally start_/end_ lat_deg/lon_deg"
        )


def _partner(i: int, recs: list[dict], direction: list[float], midpoint: list[tuple | None],
             used: list[bool], rules: _PairRules) -> tuple[int, float] | None:
    """The first unused later run that pairs with run ``i`` and their heading difference
    (deg); None when there is none (or the next run starts more than ``max_gap_s`` later)."""
    for j in range(i + 1, len(recs)):
        if used[j] or not np.isfinite(direction[j]):
            continue
        if (
            rules.max_gap_s is not None
            and recs[j]["start_time_s"] - recs[i]["start_time_s"] > rules.max_gap_s
        ):
            return None
        diff = _heading_difference_deg(direction[i], direction[j])
        if diff < rules.min_heading_difference_deg:
            continue
        if rules.too_far_apart(midpoint[i], midpoint[j]):
            continue
        if rules.speeds_too_apart(recs[i], recs[j]):
            continue
        return j, diff
    return None


def _drive_pairs(drive, recs: list[dict], has_positions: bool, rules: _PairRules) -> list[dict]:
    """The pairs of one drive's runs (``recs`` in start-time order), greedily in order."""
    info = [_run_direction(r, has_positions) for r in recs]
    direction = [d for d, _, _ in info]
    source = [src for _, src, _ in info]
    midpoint = [mid for _, _, mid in info]
    used = [False] * len(recs)
    rows = []
    for i in range(len(recs)):
        if used[i] or not np.isfinite(direction[i]):
            continue
        found = _partner(i, recs, direction, midpoint, used, rules)
        if found is None:
            continue
        j, diff = found
        used[i] = used[j] = True
        method = "heading" if source[i] == source[j] == "heading" else "alternation"
        rows.append({"drive": drive, "segment_a": recs[i]["segment"],
                     "segment_b": recs[j]["segment"], "method": method,
                     "heading_difference_deg": diff})
    return rows


def pair_opposite_runs(
    runs: pd.DataFrame,
    min_heading_difference_deg: float = 135.0,
    max_midpoint_distance_m: float | None = 1000.0,
    max_gap_s: float | None = None,
    min_speed_overlap_kmh: float | None = None,
) -> pd.DataFrame:
    """Pair coastdown runs driven in opposite directions (GTR 15 §4.3.1.3: alternating runs).

    ``runs``: one row per run with ``drive``, ``segment`` (the run's id within the drive),
    ``start_time_s``, ``heading_deg`` (mean GNSS heading, deg from north, NaN if unknown) and
    optionally ``start_lat_deg``, ``start_lon_deg``, ``end_lat_deg``, ``end_lon_deg``.

    Runs are taken in start-time order within each drive; each unpaired run is paired with the
    next unpaired later run of the same drive whose direction differs by at least
    ``min_heading_difference_deg`` (and, if ``max_gap_s`` is given, starts at most that many
    seconds after it). The direction is the mean heading (``method = "heading"``); without it,
    the bearing from start to end position (``method = "alternation"``: consecutive runs over
    the same stretch in opposite directions). When both runs have positions, their midpoints
    must lie within ``max_midpoint_distance_m`` (same stretch of road; None = not checked).
    With ``min_speed_overlap_kmh`` and the optional columns ``v_min_kmh``, ``v_max_kmh`` (the
    speeds a run spans), the two runs must share at least that speed range (a high-speed run is
    not paired with a low-speed one). Runs with neither heading nor positions are not paired.
    Returns ``pair, drive, segment_a, segment_b, method, heading_difference_deg`` (one row per
    pair; ``pair`` numbers from 0).

    Steps: :func:`_check_run_table` -> the rules (:class:`_PairRules`) -> per drive
    :func:`_drive_pairs` (each run's direction, then :func:`_partner`) -> numbered table.
    """
    _check_run_table(runs)
    has_pos_cols = all(c in runs.columns for c in _POSITION_COLUMNS)
    check_speed = min_speed_overlap_kmh is not None and {"v_min_kmh", "v_max_kmh"} <= set(runs)
    rules = _PairRules(min_heading_difference_deg, max_midpoint_distance_m, max_gap_s,
                       min_speed_overlap_kmh, check_speed)
    rows = []
    for drive, g in runs.sort_values(["drive", "start_time_s"]).groupby("drive", sort=True):
        rows += _drive_pairs(drive, g.to_dict("records"), has_pos_cols, rules)
    out = pd.DataFrame(rows, columns=_PAIR_COLUMNS)
    out.insert(0, "pair", np.arange(len(out)))
    return out
