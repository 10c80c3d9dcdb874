"""The level an auto-levelling drive mode uses at each speed (campaign_cases.levels_by_speed)."""

import numpy as np
import pandas as pd

from onroad.campaign_facts import levels_by_speed


def _samples(rng, lo_kmh, hi_kmh, n, level):
    return rng.uniform(lo_kmh, hi_kmh, n), [level] * n


def test_a_sparse_speed_range_is_decided_by_all_its_samples():
    """Medium below 66 km/h (dense), low above (one short drive: ~5 samples per 1 km/h bin) and
    22 medium samples at 85 km/h (the lowering delay while accelerating). Bins that reach 20
    samples alone would leave only that cluster above 66 km/h and call the top medium; pooled,
    the top is low, as the drive was."""
    rng = np.random.default_rng(0)
    parts = [_samples(rng, 0, 66, 6600, "medium"), _samples(rng, 66, 130, 320, "low"),
             (np.full(22, 85.3), ["medium"] * 22)]
    v = np.concatenate([p[0] for p in parts])
    lv = pd.Series(sum((p[1] for p in parts), []))
    bands = levels_by_speed(v, lv, bin_kmh=1.0, min_samples=20, min_band_kmh=5.0)
    assert bands[0]["level"] == "medium" and bands[0]["from_kmh"] == 0.0
    assert bands[-1]["level"] == "low" and bands[-1]["to_kmh"] is None
    assert 60.0 <= [b for b in bands if b["level"] == "low"][0]["from_kmh"] <= 72.0


def test_dense_data_keeps_one_boundary_and_a_known_switch_speed_replaces_it():
    rng = np.random.default_rng(1)
    v = np.concatenate([rng.uniform(0, 60, 5000), rng.uniform(60, 160, 5000)])
    lv = pd.Series(["medium"] * 5000 + ["low"] * 5000)
    bands = levels_by_speed(v, lv, 1.0, 20, 5.0)
    assert [b["level"] for b in bands] == ["medium", "low"] and bands[1]["from_kmh"] == 60.0
    bands = levels_by_speed(v, lv, 1.0, 20, 5.0, switch_speed_kmh=65.0)
    assert bands[0]["to_kmh"] == bands[1]["from_kmh"] == 65.0


def test_too_few_samples_give_no_bands():
    assert levels_by_speed(np.array([50.0] * 5), pd.Series(["low"] * 5), 1.0, 20, 5.0) == []
