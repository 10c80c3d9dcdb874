"""ANOVA, Sobol indices and robust selection on grids with a known answer."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest

from onroad.stages import Chain, Stage
from onroad.sweeps.analysis import anova_table, default_pairs, level_statistics, pair_means, sobol_indices
from onroad.sweeps.grid import parse_spec
from onroad.sweeps.selection import select_robust


def _identity(data, params):
    return data


CHAIN = Chain("synthetic", (Stage("a", _identity, "a_out", "selection"), Stage("b", _identity, "b_out", "mining")))


def _grid(levels: dict[str, list], fn, noise=0.0, seed=0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = list(itertools.product(*levels.values()))
    frame = pd.DataFrame(rows, columns=list(levels))
    y = np.array([fn(*r) for r in rows], dtype=float) + noise * rng.standard_normal(len(rows))
    out = frame.astype(str)
    out["loss"] = y
    return out


def test_anova_ranks_the_one_influential_factor_first():
    levels = {"a.x": [0, 1, 2, 3], "a.y": [0, 1, 2], "b.z": [0, 1, 2, 3, 4]}
    results = _grid(levels, lambda x, y, z: 3.0 * x + 0.0 * y + 0.05 * z, noise=0.5, seed=1)
    table = anova_table(results, list(levels))
    assert list(table.columns) == ["factor", "sum_sq", "df", "F", "p_value", "share"]
    assert table["factor"].iloc[0] == "a.x"
    assert table["factor"].iloc[-1] == "Residual"
    assert table.loc[0, "p_value"] < 1e-10 and table.loc[0, "share"] > 0.9
    assert table.set_index("factor").loc["a.y", "p_value"] > 0.01  # no effect: not significant
    assert table.set_index("factor").loc["a.x", "df"] == 3
    assert np.isclose(table["share"].sum(), 1.0)  # balanced grid: SS add up


def test_sobol_indices_of_additive_and_interacting_functions():
    levels = {"a.x": [-1, 1], "a.y": [-1, 1], "b.z": [-1, 0, 1]}
    # additive: y = 2x + y ; Var = 4 + 1 -> S_x = 0.8, S_y = 0.2, totals equal (no interaction)
    s = sobol_indices(_grid(levels, lambda x, y, z: 2 * x + y), list(levels)).set_index("factor")
    assert np.isclose(s.loc["a.x", "first_order"], 0.8) and np.isclose(s.loc["a.x", "total"], 0.8)
    assert np.isclose(s.loc["a.y", "first_order"], 0.2) and np.isclose(s.loc["b.z", "total"], 0.0)
    assert bool(s["complete"].all())
    # pure interaction: y = x * y -> first order 0, total 1 for both
    s = sobol_indices(_grid(levels, lambda x, y, z: x * y), list(levels)).set_index("factor")
    assert np.isclose(s.loc["a.x", "first_order"], 0.0) and np.isclose(s.loc["a.x", "total"], 1.0)


def test_level_statistics_and_pair_means():
    levels = {"a.x": [0, 1], "b.z": [0, 1, 2]}
    results = _grid(levels, lambda x, z: 10 * x + z)
    stats = level_statistics(results, list(levels), {"a.x": ["0", "1"], "b.z": ["0", "1", "2"]})
    row = stats[(stats["factor"] == "a.x") & (stats["level"] == "1")].iloc[0]
    assert row["n"] == 3 and row["median"] == 11 and row["iqr"] == 1.0
    pm = pair_means(results, [("a.x", "b.z")])
    assert len(pm) == 6 and pm.set_index(["level_a", "level_b"]).loc[("1", "2"), "mean_loss"] == 12


def _spec(levels):
    return parse_spec("synthetic", {"algorithm": "synthetic", "base_case": "c", "factors": levels}, CHAIN)


def test_robust_selection_picks_the_lowest_iqr_level_not_the_lowest_loss():
    """Level 'narrow' of a.x has a worse minimum and median than 'sharp' but a far smaller IQR;
    b.z has no influence and keeps the base value."""
    rng = np.random.default_rng(3)
    levels = {"a.x": ["sharp", "narrow", "wide"], "b.z": [1, 2]}
    rows = []
    for rep in range(40):
        for x, z in itertools.product(levels["a.x"], levels["b.z"]):
            base = {"sharp": 1.0 + 3.0 * rng.random(), "narrow": 2.6 + 0.1 * rng.random(), "wide": 5.0 + 5.0 * rng.random()}[x]
            rows.append({"a.x": x, "b.z": str(z), "loss": base, "rep": rep})
    results = pd.DataFrame(rows)
    results["config_key"] = [f"k{i}" for i in range(len(results))]
    spec = _spec(levels)
    anova = anova_table(results, spec.factor_paths)
    stats = level_statistics(results, spec.factor_paths, {f.path: list(f.labels) for f in spec.factors})
    selected, table = select_robust(results, anova, stats, spec, {"a": {"x": "wide", "other": 7}, "b": {"z": 2}}, CHAIN)
    assert selected == {"synthetic": {"c": {"a": {"x": "narrow", "other": 7}, "b": {"z": 2}}}}
    t = table.set_index("factor")
    assert t.loc["a.x", "significant"] and t.loc["a.x", "best_level"] == "sharp"
    assert not t.loc["b.z", "significant"] and t.loc["b.z", "rule"].startswith("base case")
    assert t.loc["a.x", "best_loss"] < t.loc["a.x", "selected_loss"]


def test_robust_selection_breaks_iqr_ties_by_median():
    levels = {"a.x": ["high", "low"], "b.z": [1, 2]}
    rows = [{"a.x": x, "b.z": str(z), "loss": (10.0 if x == "high" else 1.0) + d}
            for x in levels["a.x"] for z in levels["b.z"] for d in (0.0, 1.0, 2.0, 3.0)]
    results = pd.DataFrame(rows)
    spec = _spec(levels)
    anova = anova_table(results, spec.factor_paths)
    stats = level_statistics(results, spec.factor_paths)
    selected, _ = select_robust(results, anova, stats, spec, {"a": {"x": "high"}, "b": {"z": 1}}, CHAIN)
    assert selected["synthetic"]["c"]["a"]["x"] == "low"


def test_default_pairs_use_the_most_influential_factors():
    anova = pd.DataFrame({"factor": ["f1", "f2", "f3", "Residual"], "F": [9, 5, 1, np.nan]})
    assert default_pairs(anova, 2) == [("f1", "f2")]


def test_analysis_of_a_sweep_without_any_scored_configuration_is_a_clear_error():
    from onroad.sweeps.analysis import SweepAnalysisError

    results = pd.DataFrame({"a.x": ["1", "2"], "loss": [np.nan, np.inf]})
    with pytest.raises(SweepAnalysisError, match="no configuration"):
        anova_table(results, ["a.x"])


def test_median_guard_keeps_a_consistently_bad_level_out_of_the_iqr_comparison():
    """'bad' has the smallest IQR only because it always fails to fit well (median 40 vs 1)."""
    rng = np.random.default_rng(5)
    levels = {"a.x": ["good", "bad"], "b.z": [1, 2]}
    rows = [{"a.x": x, "b.z": str(z), "loss": (1.0 + 2.0 * rng.random()) if x == "good" else 40.0 + 0.1 * rng.random()}
            for _ in range(30) for x in levels["a.x"] for z in levels["b.z"]]
    results = pd.DataFrame(rows)
    for ratio, expected in ((None, "bad"), (1.5, "good")):
        spec = parse_spec("s", {"algorithm": "synthetic", "base_case": "c", "factors": levels, "max_median_ratio": ratio}, CHAIN)
        anova = anova_table(results, spec.factor_paths)
        stats = level_statistics(results, spec.factor_paths)
        selected, _ = select_robust(results, anova, stats, spec, {"a": {"x": "good"}, "b": {"z": 1}}, CHAIN)
        assert selected["synthetic"]["c"]["a"]["x"] == expected


def test_sequential_selection_conditions_on_the_dominant_factor():
    """a.x dominates; within its robust level a1, b.z = b1 is the stable choice, although over
    the whole grid b2 looks more stable (a2's noise swamps b1's marginal IQR)."""
    rng = np.random.default_rng(11)
    levels = {"a.x": ["a1", "a2"], "b.z": ["b1", "b2"]}
    spread = {("a1", "b1"): (1.0, 0.1), ("a1", "b2"): (1.0, 1.0), ("a2", "b1"): (10.0, 20.0), ("a2", "b2"): (10.0, 2.0)}
    rows = [{"a.x": a, "b.z": b, "loss": lo + w * rng.random()} for _ in range(50) for (a, b), (lo, w) in spread.items()]
    results = pd.DataFrame(rows)
    picks = {}
    for mode in ("marginal", "sequential"):
        spec = parse_spec("s", {"algorithm": "synthetic", "base_case": "c", "factors": levels, "selection_mode": mode,
                                "max_median_ratio": None}, CHAIN)
        anova = anova_table(results, spec.factor_paths)
        stats = level_statistics(results, spec.factor_paths)
        selected, table = select_robust(results, anova, stats, spec, {"a": {"x": "a2"}, "b": {"z": "b2"}}, CHAIN)
        picks[mode] = (selected["synthetic"]["c"]["a"]["x"], selected["synthetic"]["c"]["b"]["z"])
        if mode == "sequential":
            t = table.set_index("factor")
            assert t.loc["a.x", "selection_order"] == 1 and t.loc["b.z", "n_configs"] == 100
    assert picks == {"marginal": ("a1", "b2"), "sequential": ("a1", "b1")}
