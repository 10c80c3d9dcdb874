"""Event extraction: the state before the torque interruption, robust to when the gear signal
changes."""

import copy

import numpy as np
import pytest

from onroad.pipelines.gear_strategy import outputs
from onroad.pipelines.gear_strategy.events import GearStrategyInputError, interruption_start
from onroad.pipelines.gear_strategy.nodes import CHAIN


def test_interruption_start_finds_the_last_sample_before_the_ramp():
    torque = np.array([140.0, 139.5, 138.8, 138.0, 120.0, 37.0, 14.0, 113.0, 256.0])
    assert interruption_start(torque, 0, 8, 0.5, 2.0) == 3  # 138 N m, then the ramp
    # no dip (a shift at constant torque): no interruption
    flat = np.full(9, 100.0) + np.random.default_rng(0).normal(0, 0.5, 9)
    assert interruption_start(flat, 0, 9, 0.5, 2.0) is None
    # NaN in the window (a dropout): no state
    torque_nan = torque.copy()
    torque_nan[2] = np.nan
    assert interruption_start(torque_nan, 0, 8, 0.5, 2.0) is None
    # a ramp that runs past the window start: no clean state
    assert interruption_start(torque, 4, 8, 0.5, 2.0) is None


def _delay_gear(primary, n):
    out = primary.copy()
    out["gear"] = out.groupby("drive")["gear"].shift(n)
    return out


@pytest.mark.parametrize("delay", [1, 2])
def test_a_late_gear_signal_does_not_move_the_boundary(synthetic, params, vehicle, reference, delay):
    """Logger latency / resampling: the gear signal arrives 0.1-0.2 s later than the shift."""
    primary = _delay_gear(synthetic[0], delay)
    m = CHAIN.run(primary, params["normal"], {"vehicle": vehicle})
    row = outputs.boundary_metrics(m, reference, params["normal"]["metrics"])
    assert row["mean_horizontal_deviation_kmh"] <= 2.0
    used = m["events"][m["events"]["excluded_reason"] == ""]
    assert (used.loc[used["direction"] == "up", "state_from"] == "interruption").mean() > 0.9


def test_fixed_offset_method_and_unknown_method(synthetic, params, vehicle, reference):
    p = copy.deepcopy(params["normal"])
    p["extract_shift_events"]["state_method"] = "fixed_offset"
    m = CHAIN.run(synthetic[0], p, {"vehicle": vehicle})
    assert set(m["events"]["state_from"]) == {"fixed_offset"}
    assert outputs.boundary_metrics(m, reference, p["metrics"])["mean_horizontal_deviation_kmh"] <= 2.0
    p["extract_shift_events"]["state_method"] = "magic"
    with pytest.raises(GearStrategyInputError, match="state_method"):
        CHAIN.run(synthetic[0], p, {"vehicle": vehicle})
