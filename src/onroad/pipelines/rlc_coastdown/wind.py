"""The along-road wind's linear drag, removed run by run (stage ``remove_along_road_wind``).

With an along-road headwind u (m/s) a coastdown run at ground speed v feels the air at v + u,
and its aerodynamic drag is ``3.6²·f2·(v + u)²`` (f2 in N/(km/h)², v and u in m/s): the
no-wind ``f2·v²`` plus a *linear* term ``3.6²·f2·2·v·u`` plus ``3.6²·f2·u²``. GTR 15's
stationary-anemometry correction removes only the last one (w1, at reference conditions), on
the premise that out-and-back runs cancel the linear term: the same speeds, driven in both
directions in the same wind.

On public roads that premise often fails. An auto-levelling car engages a suspension level
only above some speed; a brake tap or the steering filter removes one direction's bins; gusts
differ between the legs; the road bends. Then a speed bin holds the linear term of one
direction at full weight: at 140 km/h, 5 m/s of headwind is ``3.6²·0.025·2·38.9·5 = 126 N`` on
a saloon. On taycan seed 6060 (winter) the `low` level's bins above 110 km/h came from one
windy drive whose two directions both had a headwind (the wind was quartering, the legs were
not straight opposites): +87…+135 N per run, 24.7 N RMSE from the truth.

Where the wind of a run is known (drives.yml's station wind projected on the run's GNSS
heading), this stage subtracts the linear term from every contribution of the run before the
direction balance and the fit::

    F' = F − 3.6²·f2·2·(v / 3.6)·u        (v in km/h, u in m/s)

with f2 from a plain fit of the contributions (the term is a few per cent of the force, so the
fit's own wind error is second order). Balanced out-and-back pairs lose nothing (their linear
terms cancel either way); unbalanced runs lose the bias. The u² and crosswind terms stay for the
reference-conditions step (docs/road_load_reference_conditions.md).

``source: drives_yml`` (default) or ``none``. The on-board anemometer is not used here: its
speed gain g reads a headwind (g − 1)·v on every run, and its linear term would put 2·(g − 1)
into f2 (−2 % for g = 0.99), where out-and-back cancellation is immune to it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.units import KMH_PER_MPS
from onroad.rlc import RoadLoadParameterError, aggregate_points, conditions_of
from onroad.rlc.ambient import station_headwind_mps

SOURCES = ("drives_yml", "none")
"""``remove_along_road_wind.source``."""


def remove_along_road_wind(data, params: dict, drives_meta: dict | None = None):
    """Stage: subtract each run's along-road wind linear drag ``3.6²·f2·2·v·u`` from its
    contributions (module docstring). ``params``: ``source`` (:data:`SOURCES`), ``fit`` (the
    ``fit_road_load``-style block of the plain fit that gives f2). A run without a heading or
    whose drive has no drives.yml ``wind_speed_mps`` / ``wind_from_deg`` keeps its force. The
    headwind per drive is in ``extra["along_road_wind"]`` and a funnel row."""
    from onroad.rlc import InsufficientPointsError, fit_points

    source = str(params.get("source", "drives_yml"))
    if source not in SOURCES:
        raise RoadLoadParameterError(
            f"remove_along_road_wind.source must be one of {SOURCES}, got {source!r}")
    c = data.contributions
    if source == "none" or c.empty or not drives_meta:
        return data
    cond = conditions_of(data)
    runs = pd.unique(c["segment"])  # the runs that still have contributions
    cond = cond.loc[cond.index.isin(runs)]
    u_seg = station_headwind_mps(cond, drives_meta)
    known = u_seg.dropna()
    if known.empty:
        return data
    try:
        fit = fit_points(aggregate_points(c), dict(params.get("fit") or {}),
                         f"coastdown case {data.case!r} (remove_along_road_wind)",
                         funnel=data.funnel)
    except InsufficientPointsError:
        return data  # too few bins for any fit: fit_road_load says so with its own message
    f2 = float(fit.f2_n_per_kmh2)
    u = c["segment"].map(u_seg).to_numpy(float)
    v = c["speed_kmh"].to_numpy(float)
    shift = np.where(np.isfinite(u), KMH_PER_MPS**2 * f2 * 2.0 * (v / KMH_PER_MPS) * u, 0.0)
    out = c.assign(force_n=c["force_n"].to_numpy(float) - shift)
    by_drive = cond.loc[known.index].assign(u=known).groupby("drive")["u"].agg(["min", "max"])
    table = {str(d): {"headwind_min_mps": float(r["min"]), "headwind_max_mps": float(r["max"])}
             for d, r in by_drive.iterrows()}
    note = "; ".join(f"{d}: u {t['headwind_min_mps']:+.1f} .. {t['headwind_max_mps']:+.1f} m/s"
                     for d, t in table.items())
    row = {"step": "remove_along_road_wind", "kdd_step": "transformation",
           "n_segments": int(out["segment"].nunique()), "n_samples": int(out["n_samples"].sum()),
           "duration_s": float(out["n_samples"].sum() / data.sample_rate_hz),
           "note": f"along-road wind's linear drag 3.6²·f2·2·v·u removed on {len(known)} of "
                   f"{len(cond)} runs (drives.yml wind on the GNSS heading, f2 {f2:.5f}); "
                   f"{note}; shift {shift.min():+.1f} .. {shift.max():+.1f} N"}
    extra: dict[str, Any] = {**data.extra, "along_road_wind": table}
    return replace(data, contributions=out, funnel=(*data.funnel, row), extra=extra)
