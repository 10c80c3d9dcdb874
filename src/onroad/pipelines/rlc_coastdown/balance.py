"""Balancing the two directions of out-and-back coastdowns (stage ``balance_directions``).

A coastdown pair runs out and back over the same stretch so that what depends on the direction
cancels in the mean: the grade force ``m g sin(alpha)`` the pitch correction missed (a drive
without IMU or altitude, a residual pitch bias) changes sign with the direction, and the
along-road wind ``h`` adds ``2 f2 h v`` to one direction and takes it from the other. The
cancellation only holds where a speed bin has both directions in equal measure. When a filter
(the steering limit, the derivative limits, a brake tap) removes the bins of one direction, the
plain per-bin mean takes the other direction's grade and wind at full weight: on a stretch with
a 0.25 % mean slope that is ±60 N in a bin with one direction only.

The stage estimates, per drive, the antisymmetric part jointly with the road load over all
contributions::

    F_c = f0 + f1 v_c + f2 v_c^2 + s_c (a_d + b_d v_c)        (s_c = +1 / -1: direction)

(``a_d`` in N: the drive's grade / offset half-difference; ``b_d`` in N/(km/h): its wind
half-difference, with ``terms: offset_and_speed``) and removes ``s_c (a_d + b_d v_c)`` from
every contribution: each bin then carries the direction-balanced force whatever mix of
directions survived, and the later stages (mean per bin, fit, bootstrap, compound merge) are
unchanged. A drive whose contributions go in one direction only gets no term (nothing to
balance against).

The direction of a segment: its GNSS heading (within 90 deg of the drive's longest segment =
+1, else -1); on a drive without positions, its *leg*: the coasting between two standstills
(an out-and-back coastdown turns round at standstill), the legs of a drive being split in two
groups at the largest gap of their mean residual force against a plain fit (the two
directions differ by twice the grade and wind effect; with no such effect the split does not
matter).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from onroad.rlc import RoadLoadParameterError, aggregate_points
from onroad.rlc import conditions_of
from onroad.rlc.ambient import segment_conditions

BALANCE_TERMS = ("none", "offset", "offset_and_speed")


def leg_ids(primary: pd.DataFrame, standstill_kmh: float) -> np.ndarray:
    """Per sample of ``primary`` the index of its *leg* within the drive: the count of
    standstill samples (CAN speed <= ``standstill_kmh``, km/h) before it, so that the coasting
    between two standstills shares one leg. Without speed every sample is leg 0."""
    v = primary["vehicle_speed_kmh"].to_numpy(float)
    stop = (np.nan_to_num(v, nan=np.inf) <= standstill_kmh).astype(np.int64)
    return pd.Series(stop, index=primary.index).groupby(
        primary["drive"].to_numpy(), sort=False).cumsum().to_numpy()


def _heading_labels(heading: pd.Series, weight: pd.Series) -> pd.Series:
    """+1 within 90 deg of the heading of the most-weighted segment with a heading, else -1
    (0 without a heading)."""
    ok = heading.notna()
    out = pd.Series(0, index=heading.index, dtype=int)
    if not ok.any():
        return out
    ref = float(heading[ok].loc[weight[ok].idxmax()])
    diff = np.abs((heading[ok] - ref + 180.0) % 360.0 - 180.0)
    out[ok] = np.where(diff < 90.0, 1, -1)
    return out


def _leg_labels(leg: pd.Series, residual: pd.Series) -> pd.Series:
    """+1 / -1 per segment: the drive's legs split at the largest gap of their mean residual
    force (N), upper group +1; one leg: 0."""
    per_leg = residual.groupby(leg).mean().sort_values()
    out = pd.Series(0, index=leg.index, dtype=int)
    if per_leg.size < 2:
        return out
    cut = int(np.argmax(np.diff(per_leg.to_numpy()))) + 1
    upper = set(per_leg.index[cut:])
    return pd.Series(np.where(leg.isin(upper), 1, -1), index=leg.index)


def segment_directions(samples: pd.DataFrame, contributions: pd.DataFrame,
                       min_heading_share: float) -> pd.DataFrame:
    """Per segment (index) ``drive``, ``direction`` (+1 / -1 / 0) and ``source`` (``heading`` |
    ``legs`` | ``none``). A drive uses headings when at least ``min_heading_share`` of its
    segments have one; else its legs (``leg`` column, :func:`leg_ids`)."""
    cond = segment_conditions(samples)
    legs = (samples.groupby("segment")["leg"].first() if "leg" in samples.columns
            else pd.Series(0, index=cond.index))
    weight = contributions.groupby("segment")["n_samples"].sum().reindex(cond.index).fillna(0)
    points = aggregate_points(contributions)
    mean_f = contributions["group"].map(points.set_index("group")["force_n"])
    resid = (contributions["force_n"] - mean_f).groupby(contributions["segment"]).mean()
    parts = []
    for drive, idx in cond.groupby("drive", sort=False).groups.items():
        used = [i for i in idx if weight.get(i, 0) > 0]
        if not used:
            continue
        heading = cond.loc[used, "heading_deg"]
        if heading.notna().mean() >= min_heading_share:
            lab, src = _heading_labels(heading, weight.loc[used]), "heading"
        else:
            lab, src = _leg_labels(legs.loc[used], resid.reindex(used).fillna(0.0)), "legs"
        parts.append(pd.DataFrame({"drive": drive, "direction": lab, "source": src}, index=used))
    if not parts:
        return pd.DataFrame(columns=["drive", "direction", "source"])
    return pd.concat(parts)


def has_both_directions(s: np.ndarray, min_n: int) -> bool:
    """Whether directions ``s`` (+1 / -1 / 0) hold at least ``min_n`` of each sign: enough to
    fit a direction offset."""
    return bool((s > 0).sum() >= min_n and (s < 0).sum() >= min_n)


def _significant_speed_terms(x: np.ndarray, f: np.ndarray, coef: np.ndarray, names: list,
                             min_t: float) -> list[bool]:
    """Per directional term whether to keep it: offsets always; a speed (wind) term only when
    its |t| (coefficient / standard error of the least-squares fit) reaches ``min_t``, so that
    a drive without wind does not get a noise-fitted term."""
    keep = [True] * len(names)
    dof = len(f) - x.shape[1]
    if min_t <= 0 or dof <= 0:
        return keep
    resid = f - x @ coef
    cov = np.linalg.pinv(x.T @ x) * float(resid @ resid) / dof
    se = np.sqrt(np.maximum(np.diag(cov), 1e-300))
    for i, (_, key) in enumerate(names):
        if key == "speed_n_per_kmh" and abs(coef[3 + i]) < min_t * se[3 + i]:
            keep[i] = False
    return keep


def balance_directions(data, params: dict):
    """Stage: remove each drive's direction-antisymmetric force ``s (a + b v)`` from the
    contributions (module docstring). ``params``: ``terms`` (``none`` | ``offset`` |
    ``offset_and_speed``), ``min_contributions_per_direction`` (fewer in either direction: no
    term for the drive), ``min_speed_span_kmh`` (the speed term needs each direction to span
    at least this, km/h), ``speed_term_min_t`` (a speed term is kept only when its |t| reaches
    this; 0 = always), ``min_heading_share`` (0..1). The estimated terms are in
    ``extra["direction_balance"]`` and a funnel row."""
    terms = str(params.get("terms", "offset"))
    if terms not in BALANCE_TERMS:
        raise RoadLoadParameterError(
            f"balance_directions.terms must be one of {BALANCE_TERMS}, got {terms!r}")
    min_n = int(params.get("min_contributions_per_direction", 2))
    span_kmh = float(params.get("min_speed_span_kmh", 30.0))
    share = float(params.get("min_heading_share", 0.5))
    if min_n < 1 or span_kmh < 0 or not 0 <= share <= 1:
        raise RoadLoadParameterError(
            "balance_directions: min_contributions_per_direction must be >= 1, "
            f"min_speed_span_kmh >= 0, min_heading_share in [0, 1] (got {min_n}, {span_kmh}, {share})")
    c = data.contributions
    if terms == "none" or c.empty:
        return data
    dirs = segment_directions(data.samples, c, share)
    s = c["segment"].map(dirs["direction"]).fillna(0).to_numpy(float)
    drive = c["segment"].map(dirs["drive"]).to_numpy()
    v = c["speed_kmh"].to_numpy(float)
    f = c["force_n"].to_numpy(float)
    cols, names = [np.ones_like(v), v, v * v], []
    for d in pd.unique(drive[s != 0]):
        m = drive == d
        if not has_both_directions(s[m], min_n):
            continue
        pos, neg = m & (s > 0), m & (s < 0)
        cols.append(np.where(m, s, 0.0))
        names.append((d, "offset_n"))
        spans = [np.ptp(v[k]) for k in (pos, neg)]
        if terms == "offset_and_speed" and min(spans) >= span_kmh:
            cols.append(np.where(m, s * v, 0.0))
            names.append((d, "speed_n_per_kmh"))
    if not names:
        return data
    coef = np.linalg.lstsq(np.column_stack(cols), f, rcond=None)[0]
    keep = _significant_speed_terms(np.column_stack(cols), f, coef, names,
                                    float(params.get("speed_term_min_t", 0.0)))
    if not all(keep):
        cols = cols[:3] + [col for col, k in zip(cols[3:], keep) if k]
        names = [n for n, k in zip(names, keep) if k]
        coef = np.linalg.lstsq(np.column_stack(cols), f, rcond=None)[0]
    directional = np.column_stack(cols[3:]) @ coef[3:]
    out = c.assign(force_n=f - directional, direction=s.astype(int))
    table: dict[str, dict[str, float]] = {}
    for (d, key), value in zip(names, coef[3:]):
        table.setdefault(str(d), {"source": str(dirs.loc[dirs["drive"] == d, "source"].iloc[0])})
        table[str(d)][key] = float(value)
    note = "; ".join(f"{d}: ±{t.get('offset_n', 0.0):.1f} N"
                     + (f" ±{t['speed_n_per_kmh']:.3f} N/(km/h)" if "speed_n_per_kmh" in t else "")
                     + f" ({t['source']})" for d, t in table.items())
    row = {"step": "balance_directions", "kdd_step": "transformation",
           "n_segments": int(out["segment"].nunique()), "n_samples": int(out["n_samples"].sum()),
           "duration_s": float(out["n_samples"].sum() / data.sample_rate_hz),
           "note": f"direction-antisymmetric force removed ({terms}): {note}"}
    return replace(data, contributions=out, funnel=(*data.funnel, row),
                   extra={**data.extra, "direction_balance": table})


DRY_AIR_J_PER_KG_K = 287.058
"""Specific gas constant of dry air, J/(kg K)."""


def normalise_conditions(data, params: dict):
    """Stage: bring every contribution to the case's mean ambient conditions before the fit.

    A case mixes drives of different days: at 13 degC and 102 kPa the tyres roll harder and
    the air is denser than at 29 degC and 98 kPa, and when those drives cover different speed
    ranges the plain fit bends the difference into f1 / f2 (a quadratic cannot be corrected
    afterwards with one mean temperature). Per segment (its mean T in degC, p in kPa), with
    the rolling part ``R(v) = f0 + f1 v`` and the aerodynamic part ``A(v) = f2 v^2`` of the fit
    at the mean conditions (a plain fit first, then ``iterations`` refits of the normalised
    forces)::

        F' = F + R(v) (1 - 1 / r_c) + A(v) (1 - rho_c / rho_m),
        r_c = (1 + K0 (T_c - 20)) / (1 + K0 (T_m - 20))

    (``rho = p / (R_air T)``; ``_m`` the duration-weighted case mean the reference-conditions
    step uses afterwards, so the later correction to reference conditions stays valid).
    ``params``: ``enabled`` (bool), ``k0_per_k`` (rolling-resistance temperature factor, 1/K),
    ``fit`` (the ``fit_road_load`` block of those fits), ``iterations``. Segments without T or p
    keep their force for that part. Works on a merged compound case too (its segments'
    conditions from ``extra["segment_conditions"]``; ``at_temperature_c`` / ``at_pressure_kpa``
    of the contributions: the conditions each force is at after an earlier normalisation)."""
    from onroad.rlc import fit_points

    if not bool(params.get("enabled", True)) or data.contributions.empty:
        return data
    k0 = float(params.get("k0_per_k", 0.0086))
    if not 0 <= k0 < 0.1:
        raise RoadLoadParameterError(f"normalise_conditions.k0_per_k must be in [0, 0.1) 1/K, got {k0}")
    c = data.contributions
    cond = conditions_of(data)
    w = c.groupby("segment")["n_samples"].sum().reindex(cond.index).fillna(0.0)
    t = cond["temperature_c"].where(cond["temperature_share"] > 0)
    p = cond["pressure_kpa"].where(cond["pressure_share"] > 0)
    if t.notna().sum() == 0 and p.notna().sum() == 0:
        return data
    v = c["speed_kmh"].to_numpy(float)

    def mean(x: pd.Series) -> float:
        ok = x.notna() & (w > 0)
        return float(np.average(x[ok], weights=w[ok])) if ok.any() else float("nan")

    t_m, p_m = mean(t), mean(p)
    # the conditions each force is at now: its segment's, or those an earlier normalisation
    # (a level case merged into a compound one) brought it to
    tc = (c["at_temperature_c"] if "at_temperature_c" in c else c["segment"].map(t)).to_numpy(float)
    pc = (c["at_pressure_kpa"] if "at_pressure_kpa" in c else c["segment"].map(p)).to_numpy(float)
    roll_f = np.where(np.isfinite(tc), (1 + k0 * (tc - 20.0)) / (1 + k0 * (t_m - 20.0)), 1.0)
    t_for_rho = np.where(np.isfinite(tc), tc, t_m if np.isfinite(t_m) else 20.0)
    rho_c = pc / (t_for_rho + 273.15)
    rho_m = p_m / ((t_m if np.isfinite(t_m) else 20.0) + 273.15)
    aero_f = np.where(np.isfinite(rho_c), rho_m / rho_c, 1.0)
    force = c["force_n"].to_numpy(float)
    shift = np.zeros_like(force)
    for _ in range(max(1, int(params.get("iterations", 3)))):
        # the split of the fit at the mean conditions: F_c = R_m / roll_f + A_m / aero_f
        fit = fit_points(aggregate_points(c.assign(force_n=force + shift)),
                         dict(params.get("fit") or {}),
                         f"coastdown case {data.case!r} (normalise_conditions)",
                         funnel=data.funnel)
        rolling = fit.f0_n + fit.f1_n_per_kmh * v
        aero = fit.f2_n_per_kmh2 * v * v
        shift = rolling * (1.0 - 1.0 / roll_f) + aero * (1.0 - 1.0 / aero_f)
    out = c.assign(force_n=force + shift, at_temperature_c=np.where(np.isfinite(tc), t_m, tc),
                   at_pressure_kpa=np.where(np.isfinite(pc), p_m, pc))
    row = {"step": "normalise_conditions", "kdd_step": "transformation",
           "n_segments": int(out["segment"].nunique()), "n_samples": int(out["n_samples"].sum()),
           "duration_s": float(out["n_samples"].sum() / data.sample_rate_hz),
           "note": f"forces brought to the case mean {t_m:.1f} degC, {p_m:.2f} kPa "
                   f"(K0 {k0:g} 1/K); shift {np.min(shift):+.1f} .. {np.max(shift):+.1f} N"}
    return replace(data, contributions=out, funnel=(*data.funnel, row))
