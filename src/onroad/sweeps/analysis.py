"""Global sensitivity of the loss to the design parameters (seed sections 2.7.2, 2.7.3, ch. 4).

* :func:`anova_table` — ANOVA of the loss on every factor as a categorical main effect
  (statsmodels OLS, type II sums of squares), as the seed's Figures 4.1/4.6/4.10/4.17:
  ``factor, sum_sq, df, F, p_value, share`` (share = the factor's sum of squares over the total
  sum of squares, so the shares of the factors and of the residual add up to 1);
* :func:`level_statistics` — the loss per factor level: n, median, quartiles, IQR, whiskers
  (the seed's boxplots, Figures 4.2-4.9);
* :func:`pair_means` — mean loss for each combination of two factors' levels (Figures 4.4, 4.11);
* :func:`sobol_indices` — variance-based first-order and total Sobol indices computed exactly
  from the full factorial grid, each level equally likely (beyond the seed).

Configurations that could not be scored (``loss`` NaN) are left out and counted.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import pandas as pd


class SweepAnalysisError(ValueError):
    """The results cannot be analysed (no scored configuration, unknown factor, ...)."""


def _scored(results: pd.DataFrame, factors: Sequence[str]) -> pd.DataFrame:
    missing = [f for f in [*factors, "loss"] if f not in results.columns]
    if missing:
        raise SweepAnalysisError(f"sweep results lack the columns {missing}")
    ok = results[np.isfinite(results["loss"].to_numpy(dtype=float))]
    if ok.empty:
        raise SweepAnalysisError("no configuration of the sweep has a finite loss; nothing to analyse")
    return ok


def anova_table(results: pd.DataFrame, factors: Sequence[str]) -> pd.DataFrame:
    """Type II ANOVA of ``loss`` on the categorical ``factors`` (main effects).

    Returns one row per factor with more than one observed level, plus ``Residual``, sorted by
    F (most influential first; the residual last). ``share`` is ``sum_sq / total sum_sq``.
    """
    import statsmodels.api as sm
    from statsmodels.formula.api import ols

    ok = _scored(results, factors)
    active = [f for f in factors if ok[f].nunique() > 1]
    names = {f: f"x{i}" for i, f in enumerate(active)}
    frame = pd.DataFrame({names[f]: ok[f].astype(str).to_numpy() for f in active})
    frame["loss"] = ok["loss"].to_numpy(dtype=float)
    cols = ["factor", "sum_sq", "df", "F", "p_value", "share"]
    if not active:
        total = float(((frame["loss"] - frame["loss"].mean()) ** 2).sum())
        return pd.DataFrame([["Residual", total, len(frame) - 1, np.nan, np.nan, 1.0]], columns=cols)
    formula = "loss ~ " + " + ".join(f"C({n})" for n in names.values())
    model = ols(formula, data=frame).fit()
    table = sm.stats.anova_lm(model, typ=2)
    back = {f"C({n})": f for f, n in names.items()}
    table.index = [back.get(i, i) for i in table.index]
    total = float(((frame["loss"] - frame["loss"].mean()) ** 2).sum())
    out = pd.DataFrame(
        {
            "factor": table.index,
            "sum_sq": table["sum_sq"].to_numpy(),
            "df": table["df"].to_numpy(),
            "F": table["F"].to_numpy(),
            "p_value": table["PR(>F)"].to_numpy(),
        }
    )
    out["share"] = out["sum_sq"] / total if total > 0 else np.nan
    res = out[out["factor"] == "Residual"]
    fac = out[out["factor"] != "Residual"].sort_values("F", ascending=False, kind="stable")
    return pd.concat([fac, res], ignore_index=True)[cols]


def level_statistics(results: pd.DataFrame, factors: Sequence[str], order: dict[str, list[str]] | None = None) -> pd.DataFrame:
    """Loss distribution per factor level (boxplot statistics, Tukey whiskers at 1.5 IQR).

    Columns: ``factor, level, n, n_failed, mean, median, q1, q3, iqr, whisker_low,
    whisker_high, min, max``; levels in grid order when ``order`` gives it.
    """
    rows = []
    finite = np.isfinite(results["loss"].to_numpy(dtype=float))
    for f in factors:
        levels = (order or {}).get(f) or sorted(results[f].astype(str).unique())
        col = results[f].astype(str).to_numpy()
        loss = results["loss"].to_numpy(dtype=float)
        for lev in levels:
            sel = col == lev
            y = loss[sel & finite]
            n_failed = int((sel & ~finite).sum())
            if y.size == 0:
                rows.append([f, lev, 0, n_failed] + [np.nan] * 9)
                continue
            q1, med, q3 = np.percentile(y, [25, 50, 75])
            iqr = q3 - q1
            lo = y[y >= q1 - 1.5 * iqr].min()
            hi = y[y <= q3 + 1.5 * iqr].max()
            rows.append([f, lev, int(y.size), n_failed, y.mean(), med, q1, q3, iqr, lo, hi, y.min(), y.max()])
    cols = ["factor", "level", "n", "n_failed", "mean", "median", "q1", "q3", "iqr", "whisker_low", "whisker_high", "min", "max"]
    return pd.DataFrame(rows, columns=cols)


def pair_means(results: pd.DataFrame, pairs: Sequence[tuple[str, str]]) -> pd.DataFrame:
    """Mean (and count) of the loss for every level combination of each factor pair.

    Columns: ``factor_a, level_a, factor_b, level_b, mean_loss, n``.
    """
    ok = _scored(results, sorted({f for p in pairs for f in p}))
    parts = []
    for a, b in pairs:
        g = ok.groupby([ok[a].astype(str), ok[b].astype(str)], observed=True)["loss"].agg(["mean", "size"])
        g = g.reset_index()
        g.columns = ["level_a", "level_b", "mean_loss", "n"]
        g.insert(0, "factor_a", a)
        g.insert(2, "factor_b", b)
        parts.append(g[["factor_a", "level_a", "factor_b", "level_b", "mean_loss", "n"]])
    if not parts:
        return pd.DataFrame(columns=["factor_a", "level_a", "factor_b", "level_b", "mean_loss", "n"])
    return pd.concat(parts, ignore_index=True)


def default_pairs(anova: pd.DataFrame, n_factors: int) -> list[tuple[str, str]]:
    """All pairs among the ``n_factors`` most influential factors (by F)."""
    top = [f for f in anova["factor"] if f != "Residual"][: max(n_factors, 0)]
    return list(itertools.combinations(top, 2))


def sobol_indices(results: pd.DataFrame, factors: Sequence[str]) -> pd.DataFrame:
    """First-order and total Sobol indices of the loss, exact on a full factorial grid.

    With every level equally likely, ``S_i = Var(E[Y | X_i]) / Var(Y)`` and
    ``S_Ti = E[Var(Y | X_~i)] / Var(Y)``, both from group means of the grid (population
    variances). Only configurations with a finite loss enter; ``complete`` tells whether the
    scored configurations still form the full factorial design (otherwise the indices are
    estimates over an unbalanced grid: groups of the other factors are used as they are).

    Columns: ``factor, first_order, total, complete``.
    """
    ok = _scored(results, factors)
    y = ok["loss"].to_numpy(dtype=float)
    var = float(y.var())
    codes = {f: pd.factorize(ok[f].astype(str))[0] for f in factors}
    n_full = int(np.prod([ok[f].nunique() for f in factors], dtype=np.int64)) if factors else 1
    complete = len(ok) == n_full and len(results) == n_full
    rows = []
    for f in factors:
        if var == 0.0:
            rows.append([f, 0.0, 0.0, complete])
            continue
        means = pd.Series(y).groupby(codes[f]).transform("mean").to_numpy()
        first = float(np.mean((means - y.mean()) ** 2)) / var
        others = [g for g in factors if g != f]
        if others:
            key = pd.DataFrame({g: codes[g] for g in others})
            gid = key.groupby(others, sort=False).ngroup().to_numpy()
            m = pd.Series(y).groupby(gid).transform("mean").to_numpy()
            total = float(np.mean((y - m) ** 2)) / var
        else:
            total = first
        rows.append([f, first, total, complete])
    out = pd.DataFrame(rows, columns=["factor", "first_order", "total", "complete"])
    return out.sort_values("total", ascending=False, kind="stable").reset_index(drop=True)
