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


def test_the_bands_follow_the_level_held_while_decelerating():
    """Auto-levelling with a hysteresis: lowered above 80 km/h when speeding up, raised below
    70 km/h when slowing down. A coastdown measures the level held while decelerating, so the
    compound's boundary is 70 km/h; over every sample it would land between the two."""
    from onroad.campaign_facts import levelling_samples

    up = np.linspace(0.0, 130.0, 2000)  # speeding up more gently than slowing down
    down = np.linspace(130.0, 0.0, 1300)
    v = np.concatenate([up, np.full(300, 130.0), down] * 3)
    lv = np.concatenate([np.where(up < 80, "medium", "low"), np.full(300, "low"),
                         np.where(down < 70, "medium", "low")] * 3)
    part = pd.DataFrame({"drive": "d1", "time_s": np.arange(v.size) / 10.0,
                         "vehicle_speed_kmh": v, "suspension_level": lv})
    dec = levelling_samples(part, "decelerating", 20)
    bands = levels_by_speed(dec["vehicle_speed_kmh"].to_numpy(), dec["suspension_level"],
                            1.0, 20, 5.0)
    assert [b["level"] for b in bands] == ["medium", "low"] and bands[1]["from_kmh"] == 70.0
    every = levelling_samples(part, "all", 20)
    both = levels_by_speed(every["vehicle_speed_kmh"].to_numpy(), every["suspension_level"],
                           1.0, 20, 5.0)
    assert both[1]["from_kmh"] == 80.0  # the accelerating samples outnumber the others
    import pytest
    with pytest.raises(ValueError, match="decelerating or all"):
        levelling_samples(part, "braking", 20)
