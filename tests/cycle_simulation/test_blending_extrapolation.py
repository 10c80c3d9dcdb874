"""Brake blending above the hardest braking the drives showed.

Braking rows (:data:`onroad.simulation.blending.BLEND_COLUMNS`) are built directly for a
series-blending controller: the motor regenerates the whole braking demand up to a threshold
deceleration and a constant force above it (the friction brakes take the rest), so the
regenerated share is ``min(1, b_t / b)``. The drives brake up to 2.5 m/s^2; the cycles and the
replayed drives of other folds brake harder.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad.simulation.blending import BLEND_COLUMNS, BlendError, estimate_blend

THRESHOLD_MPS2 = 2.0
OPTIONS = {"min_intervals_per_cell": 20, "min_intervals": 200}


def _true_share(decel_mps2):
    return np.minimum(1.0, THRESHOLD_MPS2 / np.asarray(decel_mps2, dtype=float))


def _braking_rows(rng: np.random.Generator, n: int = 3000, max_decel_mps2: float = 2.5,
                  speed_kmh: tuple[float, float] = (30.0, 120.0)) -> pd.DataFrame:
    """1-s braking intervals at ``speed_kmh`` (30-120 km/h), 0.2 m/s^2 up to ``max_decel_mps2``,
    a demand torque proportional to the deceleration (N m at the motor) and the logged torque
    its regenerated share, with 2 % noise."""
    b = rng.uniform(0.2, max_decel_mps2, n)
    v = rng.uniform(*speed_kmh, n)
    demand = -80.0 * b
    logged = demand * _true_share(b) * (1.0 + rng.normal(0.0, 0.02, n))
    return pd.DataFrame({"decel_mps2": b, "speed_kmh": v, "logged_torque_nm": logged,
                         "demand_torque_nm": demand, "motor_speed_radps": v * 8.0, "dt_s": 1.0}
                        )[list(BLEND_COLUMNS)]


@pytest.mark.parametrize("decel_mps2", [3.25, 3.75, 4.5])
def test_harder_braking_than_observed_keeps_the_observed_regenerated_force(decel_mps2):
    """Above the drives' hardest braking the estimate keeps the regenerated force of the hardest
    cell (the project's default): the controller's share is recovered within 0.06 at 3.25-4.5
    m/s^2. Keeping the share instead (the former fill) claims a regeneration capacity the drives
    never showed: off by more than 0.25."""
    rows = _braking_rows(np.random.default_rng(3))
    blend = estimate_blend([rows], OPTIONS)
    held = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "constant_share"})
    v = np.array([70.0])
    truth = float(_true_share(decel_mps2))
    estimate = float(blend.share_at(np.array([decel_mps2]), v)[0])
    assert abs(estimate - truth) < 0.06
    assert float(held.share_at(np.array([decel_mps2]), v)[0]) - truth > 0.25
    table = blend.to_frame()
    assert not table.loc[table["decel_mps2"] > 2.5, "n_intervals"].any()  # filled, and said so


def test_within_the_observed_braking_both_fills_agree():
    """Where the drives braked, the cells are estimated from them whatever the fill: the share
    at 1.25 and 2.25 m/s^2 is the controller's within 0.03."""
    rows = _braking_rows(np.random.default_rng(4))
    for how in ("campaign_force", "constant_force", "constant_share"):
        blend = estimate_blend([rows], {**OPTIONS, "above_observed_decel": how})
        got = blend.share_at(np.array([1.25, 2.25]), np.array([70.0, 70.0]))
        assert np.allclose(got, _true_share([1.25, 2.25]), atol=0.03)


def test_an_unknown_fill_names_the_parameter():
    rows = _braking_rows(np.random.default_rng(5))
    with pytest.raises(BlendError, match="above_observed_decel"):
        estimate_blend([rows], {**OPTIONS, "above_observed_decel": "linear"})


def _gentle_in_town_rows(rng: np.random.Generator, n: int = 3000) -> pd.DataFrame:
    """The drives of a small fold: hard braking (up to 2.5 m/s^2) only at 70-120 km/h, in town
    (25-50 km/h) never above 1 m/s^2 (a cruise drive's exits); the same controller everywhere."""
    fast = _braking_rows(rng, n // 2, speed_kmh=(70.0, 120.0))
    town = _braking_rows(rng, n // 2, max_decel_mps2=1.0, speed_kmh=(25.0, 50.0))
    return pd.concat([fast, town], ignore_index=True)


@pytest.mark.parametrize("decel_mps2", [1.75, 2.25, 3.25])
def test_town_braking_harder_than_the_fold_keeps_the_campaigns_regenerated_force(decel_mps2):
    """In town the fold's drives braked at most 1 m/s^2, at speed up to 2.5 m/s^2. The default
    (``campaign_force``) keeps the town cells' share up to the largest regenerated deceleration
    seen at any speed (the motor's force does not shrink with the speed): within 0.06 of the
    controller at 1.75-3.25 m/s^2 and 37.5 km/h. ``constant_force`` (each speed on its own)
    takes the town's gentle braking for the motor's limit: more than 0.3 too little at 1.75 and
    2.25 m/s^2 (a mixed drive replayed 9 % high on a 2-drive campaign, docs/cycle_simulation.md)."""
    rows = _gentle_in_town_rows(np.random.default_rng(6))
    v = np.array([37.5])
    truth = float(_true_share(decel_mps2))
    default = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "campaign_force"})
    assert abs(float(default.share_at(np.array([decel_mps2]), v)[0]) - truth) < 0.06
    per_speed = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "constant_force"})
    low = truth - float(per_speed.share_at(np.array([decel_mps2]), v)[0])
    assert low > (0.3 if decel_mps2 < 3.0 else 0.1)


def _fading_share(decel_mps2):
    """A controller that regenerates everything up to 2 m/s^2 and hands ever more of a harder
    braking to the friction brakes (the regenerated deceleration falls from 2 m/s^2 at 2 m/s^2
    to 0.7 m/s^2 at 3.5 m/s^2 and stays there)."""
    b = np.asarray(decel_mps2, dtype=float)
    regen = np.where(b <= 2.0, b, np.maximum(0.7, 2.0 - (b - 2.0) * 1.3 / 1.5))
    return regen / b


def _fading_rows(rng: np.random.Generator, n: int = 4000) -> pd.DataFrame:
    """Hard braking (up to 3.75 m/s^2) only at 70-120 km/h; in town (25-50 km/h) at most 1 m/s^2."""
    rows = []
    for share_of_n, max_b, speeds in ((0.5, 3.75, (70.0, 120.0)), (0.5, 1.0, (25.0, 50.0))):
        m = int(n * share_of_n)
        b = rng.uniform(0.2, max_b, m)
        v = rng.uniform(*speeds, m)
        demand = -80.0 * b
        rows.append(pd.DataFrame({
            "decel_mps2": b, "speed_kmh": v, "demand_torque_nm": demand,
            "logged_torque_nm": demand * _fading_share(b) * (1.0 + rng.normal(0.0, 0.02, m)),
            "motor_speed_radps": v * 8.0, "dt_s": 1.0}))
    return pd.concat(rows, ignore_index=True)[list(BLEND_COLUMNS)]


@pytest.mark.parametrize("decel_mps2", [2.75, 3.25])
def test_town_braking_harder_than_observed_follows_the_force_seen_at_that_deceleration(decel_mps2):
    """``row_force`` takes a town cell above its column's hardest braking up to the largest force
    the campaign regenerated at that deceleration (at another speed): within 0.06 of a
    controller whose regenerated force falls with harder braking. ``campaign_force`` keeps the
    largest force seen at any deceleration and claims 0.15 or more of the demand that the
    friction brakes took."""
    rows = _fading_rows(np.random.default_rng(8))
    v, b = np.array([37.5]), np.array([decel_mps2])
    truth = float(_fading_share(decel_mps2))
    row = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "row_force"})
    assert abs(float(row.share_at(b, v)[0]) - truth) < 0.06
    cap = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "campaign_force"})
    assert float(cap.share_at(b, v)[0]) - truth > 0.15


@pytest.mark.parametrize("decel_mps2", [1.75, 2.25, 3.25, 4.5])
def test_row_force_holds_a_series_blending_controller(decel_mps2):
    """On the series-blending controller (a constant force above the threshold) ``row_force``
    recovers the share as ``campaign_force`` does: in town above the fold's gentle braking, and
    above the hardest braking of the campaign."""
    rows = _gentle_in_town_rows(np.random.default_rng(6))
    blend = estimate_blend([rows], {**OPTIONS, "above_observed_decel": "row_force"})
    for v in (37.5, 90.0):
        got = float(blend.share_at(np.array([decel_mps2]), np.array([v]))[0])
        assert abs(got - float(_true_share(decel_mps2))) < 0.06
