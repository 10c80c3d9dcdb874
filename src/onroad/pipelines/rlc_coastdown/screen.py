"""Coasts on roads of unknown grade, checked against the graded ones (stage
``screen_ungraded_drives``).

A drive without any grade source (no IMU pitch, no GNSS altitude, not corrected by
``choose_speed_signal``) carries the climbing force ``m g sin(alpha)`` of its road in every
contribution: on a test track nothing, on a public road with 0.5-1 % grade 120-250 N on a 2.5 t
car. The direction balance removes only what changes sign with the direction (one mean grade
per direction of an out-and-back stretch), not a grade that varies along the road. Such a drive
cannot be corrected, but where the case also has drives *with* a grade source it can be
checked: over the speeds both cover, its force should follow the graded drives' road load.

The stage fits, on the graded drives' contributions,
``F_c = f0 + f1 v_c + f2 v_c^2 + s_c a_d`` (``s_c = ±1`` the direction, ``a_d`` one offset per
graded drive with both directions, as in :mod:`.balance`; a quadratic for three or more speed
bins, lower with fewer), then per ungraded drive the residuals of its contributions within the
graded drives' speed range, less its own direction offset, averaged per speed bin. Two
numbers come out: their standard deviation over the bins, the *scatter*, which a grade that
varies along the road produces and a flat track does not; and their mean, the *offset*, which
holds a mean grade the two directions do not balance but also whatever the graded drives
themselves carry (one public-road drive with wind and drafting is a reference 30-40 N off). A
drive is left out when its scatter exceeds the climbing force of ``max_grade_variation_pct`` or
its offset that of ``max_grade_offset_pct`` (``m g grade``, m the mass while driven), with a
funnel row naming the drive and both numbers; a drive sharing fewer than ``min_common_bins``
speed bins with the graded drives cannot be checked and is kept (noted). A case whose drives
all lack a grade source (a car without an IMU, a track drives.yml does not declare
``road_grade: flat``) is not screened: nothing to check against, and the
``choose_speed_signal`` warning stands. A drive declared flat is a grade source of its own.

On the taycan campaigns the ungraded test-track coasts scatter 4-23 N (up to 0.1 % of grade on
2.5 t) with offsets within ±15 N, and one referenced to a single windy autobahn drive 31 N with
a +33 N offset: all kept. A public-road drive that lost its IMU file (unseen campaign 6161,
0.4-1.1 % grade) scatters 241 N and is left out (docs/road_load.md, step 10).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.pitch import GRADE_SOURCES
from onroad.physics.units import G_MPS2
from onroad.pipelines.rlc_coastdown.balance import has_both_directions, segment_directions
from onroad.rlc import RoadLoadParameterError, check_survivors, mass_during_test_kg

UNGRADED = GRADE_SOURCES[-1]
"""``"none"``: the ``grade_sources`` value of a drive without any grade source (``drive_grades``)."""


@dataclass(frozen=True)
class DriveDeviation:
    """One ungraded drive against the graded drives' road load over ``n_bins`` common speed
    bins: ``scatter_n`` the standard deviation of its per-bin deviation, ``offset_n`` their
    mean, in N (NaN when not checkable)."""

    drive: str
    n_bins: int
    scatter_n: float
    offset_n: float

    @property
    def checked(self) -> bool:
        return bool(np.isfinite(self.scatter_n))


@dataclass(frozen=True)
class ScreenSettings:
    """``screen_ungraded_drives`` block: grades in %, counts, share 0..1."""

    enabled: bool
    variation_pct: float
    offset_pct: float
    min_bins: int
    min_n: int
    share: float


def _settings(params: dict) -> ScreenSettings:
    st = ScreenSettings(bool(params.get("enabled", True)),
                        float(params.get("max_grade_variation_pct", 0.2)),
                        float(params.get("max_grade_offset_pct", 0.5)),
                        int(params.get("min_common_bins", 3)),
                        int(params.get("min_contributions_per_direction", 3)),
                        float(params.get("min_heading_share", 0.5)))
    if (not st.variation_pct > 0 or not st.offset_pct > 0 or st.min_bins < 2 or st.min_n < 1
            or not 0 <= st.share <= 1):
        raise RoadLoadParameterError(
            "screen_ungraded_drives (conf/base/parameters_rlc_coastdown.yml): "
            "max_grade_variation_pct and max_grade_offset_pct must be grades > 0 in %, "
            "min_common_bins >= 2, min_contributions_per_direction >= 1, min_heading_share in "
            f"[0, 1] (got {st.variation_pct}, {st.offset_pct}, {st.min_bins}, {st.min_n}, "
            f"{st.share})")
    return st


def graded_road_load(v_kmh: np.ndarray, force_n: np.ndarray, drive: np.ndarray, s: np.ndarray,
                     bins: np.ndarray, min_n: int) -> np.ndarray:
    """Polynomial coefficients (``numpy.polyval`` order, N per (km/h)^k) of the graded drives'
    road load fitted jointly with one direction offset ``s a_d`` per drive that has both
    directions (non-empty input)."""
    degree = min(2, np.unique(bins).size - 1)
    powers = [v_kmh**k for k in range(degree, -1, -1)]
    offsets = [np.where(drive == d, s, 0.0) for d in pd.unique(drive)
               if has_both_directions(s[drive == d], min_n)]
    x = np.column_stack(powers + offsets)
    coef = np.linalg.lstsq(x, force_n, rcond=None)[0]
    return coef[:degree + 1]


def drive_deviation(drive_name: str, residual_n: np.ndarray, s: np.ndarray, bins: np.ndarray,
                    min_n: int, min_bins: int) -> DriveDeviation:
    """Scatter (standard deviation) and mean over speed bins of one drive's residual force (N)
    less its own direction offset."""
    if residual_n.size == 0 or np.unique(bins).size < min_bins:
        return DriveDeviation(drive_name, int(np.unique(bins).size), np.nan, np.nan)
    cols = [np.ones_like(residual_n)]
    if has_both_directions(s, min_n):
        cols.append(s)
    coef = np.linalg.lstsq(np.column_stack(cols), residual_n, rcond=None)[0]
    symmetric = residual_n - (s * coef[1] if len(coef) > 1 else 0.0)
    per_bin = pd.Series(symmetric).groupby(bins).mean()
    return DriveDeviation(drive_name, int(per_bin.size), float(per_bin.std(ddof=0)),
                          float(per_bin.mean()))


def ungraded_deviations(data, drive: np.ndarray, sources: dict[str, str], min_n: int,
                        min_bins: int, share: float) -> list[DriveDeviation]:
    """Every ungraded drive of ``data`` against the graded drives' road load (module docstring);
    ``drive``: the drive of each contribution. Empty when the case has no graded or no
    ungraded drive."""
    c = data.contributions
    drives = pd.unique(drive)
    ungraded = [d for d in drives if sources.get(d) == UNGRADED]
    graded = [d for d in drives if d in sources and sources[d] != UNGRADED]
    if not ungraded or not graded:
        return []
    dirs = segment_directions(data.samples, c, share)
    s = c["segment"].map(dirs["direction"]).fillna(0).to_numpy(float)
    v = c["speed_kmh"].to_numpy(float)
    f = c["force_n"].to_numpy(float)
    bins = c["group"].to_numpy()
    ref = np.isin(drive, graded)
    coef = graded_road_load(v[ref], f[ref], drive[ref], s[ref], bins[ref], min_n)
    lo, hi = float(v[ref].min()), float(v[ref].max())
    out = []
    for d in ungraded:
        m = (drive == d) & (v >= lo) & (v <= hi)
        out.append(drive_deviation(str(d), f[m] - np.polyval(coef, v[m]), s[m], bins[m], min_n,
                                   min_bins))
    return out


def screen_ungraded_drives(data, params: dict, vehicle: dict):
    """Stage: leave out the drives without a grade source whose force departs from the graded
    drives' road load by more than a grade's climbing force (module docstring). ``params``:
    ``enabled``, ``max_grade_variation_pct``, ``max_grade_offset_pct`` (%), ``min_common_bins``,
    ``min_contributions_per_direction``, ``min_heading_share`` (as ``balance_directions``).
    The deviations are in ``extra["ungraded_screen"]``, a funnel row and the notes."""
    st = _settings(params)
    sources = dict(data.extra.get("grade_sources") or {})
    c = data.contributions
    if not st.enabled or c.empty or UNGRADED not in sources.values():
        return data
    seg_drive = data.samples.groupby("segment")["drive"].first().astype(str)
    drive = c["segment"].map(seg_drive).to_numpy(object)
    devs = ungraded_deviations(data, drive, sources, st.min_n, st.min_bins, st.share)
    if not devs:
        return data
    weight_n = mass_during_test_kg(vehicle) * G_MPS2 / 100.0  # climbing force per % of grade
    scatter_n, offset_n = st.variation_pct * weight_n, st.offset_pct * weight_n
    drop = sorted(d.drive for d in devs
                  if d.checked and (d.scatter_n > scatter_n or abs(d.offset_n) > offset_n))
    unchecked = sorted(d.drive for d in devs if not d.checked)
    notes = list(data.notes)
    for d in (d for d in devs if d.drive in drop):
        notes.append(
            f"drive {d.drive}: no grade source, and over {d.n_bins} speed bins its coasts depart "
            f"from the graded drives' road load by a scatter of {d.scatter_n:.0f} N and an offset "
            f"of {d.offset_n:+.0f} N, beyond the climbing force of a {st.variation_pct:g} % grade "
            f"varying along the road ({scatter_n:.0f} N) or of a {st.offset_pct:g} % mean grade "
            f"({offset_n:.0f} N; screen_ungraded_drives.max_grade_variation_pct / "
            "max_grade_offset_pct): a road of unknown grade, left out")
    if unchecked:
        notes.append(f"drives {unchecked}: no grade source and fewer than {st.min_bins} speed "
                     "bins in common with the graded drives (screen_ungraded_drives."
                     "min_common_bins): not checked, kept uncorrected")
    out_c = c.loc[~np.isin(drive, drop)].reset_index(drop=True)
    samples = data.samples.loc[~data.samples["drive"].astype(str).isin(drop).to_numpy(bool)]
    summary = "; ".join(
        f"{d.drive}: scatter {d.scatter_n:.0f} N, offset {d.offset_n:+.0f} N over {d.n_bins} bins"
        if d.checked else f"{d.drive}: {d.n_bins} bins, not checked" for d in devs)
    row = {"step": "screen_ungraded_drives", "kdd_step": "transformation",
           "n_segments": int(out_c["segment"].nunique()),
           "n_samples": int(out_c["n_samples"].sum()),
           "duration_s": float(out_c["n_samples"].sum() / data.sample_rate_hz),
           "note": f"drives without a grade source vs the graded drives (limits: scatter "
                   f"{scatter_n:.0f} N = {st.variation_pct:g} % grade, offset {offset_n:.0f} N = "
                   f"{st.offset_pct:g} %): {summary}" + (f"; left out: {drop}" if drop else "")}
    funnel = (*data.funnel, row)
    check_survivors(data.case, "coastdown", funnel)
    table: dict[str, Any] = {d.drive: {"n_bins": d.n_bins, "scatter_n": d.scatter_n,
                                       "offset_n": d.offset_n, "left_out": d.drive in drop}
                             for d in devs}
    return replace(data, contributions=out_c, samples=samples, funnel=funnel,
                   notes=tuple(dict.fromkeys(notes)),
                   extra={**data.extra, "ungraded_screen": table})
