"""Charging stops in a log (a logger that keeps recording at a charger): found from the
battery power at standstill, left out of the replayed energy and reported per drive."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from .cs_synthetic import estimated_parameters, make_vehicle, runs, synthetic_primary
from onroad.pipelines.cycle_simulation.replay_nodes import replay_drives
from onroad.simulation.charging import find_charging_stops

CHARGER_W = 11_000.0
STOP_S = 300.0


def with_charging_stop(primary: pd.DataFrame, drive: str, duration_s: float = STOP_S,
                       power_w: float = CHARGER_W) -> pd.DataFrame:
    """``primary`` with ``duration_s`` of standstill at a charger inserted into ``drive`` at
    its first standstill after 100 s: the stopped row repeated every 0.1 s, the battery
    power its auxiliaries' minus ``power_w`` (current at the logged voltage), the rest of the
    drive shifted by the stop."""
    d = primary[primary["drive"] == drive].reset_index(drop=True)
    at = int(np.flatnonzero((d["time_s"] > 100.0) & (d["vehicle_speed_kmh"] == 0.0)
                            & ~d["gap"])[0])
    n = int(round(duration_s / 0.1))
    stop = pd.DataFrame([d.iloc[at]] * n).reset_index(drop=True)
    stop["time_s"] = d["time_s"].iloc[at] + 0.1 * np.arange(1, n + 1)
    stop["battery_power_w"] = stop["aux_power_w"] - power_w
    stop["battery_current_a"] = stop["battery_power_w"] / stop["battery_voltage_v"]
    after = d.iloc[at + 1:].assign(time_s=d["time_s"].iloc[at + 1:] + duration_s)
    new = pd.concat([d.iloc[:at + 1], stop, after], ignore_index=True).astype(d.dtypes.to_dict())
    return pd.concat([primary[primary["drive"] != drive], new], ignore_index=True)


def _replay(primary, sim, replay):
    est = estimated_parameters()
    return replay_drives(primary, make_vehicle(2), est, runs(est), sim, replay)[1].set_index("drive")


def test_a_charging_standstill_is_found_and_nothing_else():
    """The 300 s at 11 kW are found with their energy; the drive's other stops (auxiliaries
    only), regeneration while moving and a 3 s dip below the threshold are not."""
    primary = synthetic_primary(2)
    charged = with_charging_stop(primary, "drive_001")
    glitch = charged.index[(charged["drive"] == "drive_000") & (charged["vehicle_speed_kmh"] == 0)
                           & (charged["time_s"] > 100.0)][:30]
    charged.loc[glitch, "battery_power_w"] = -2_000.0
    mask, summary = find_charging_stops(charged, {})
    moving_regen = (charged["vehicle_speed_kmh"] > 5.0) & (charged["battery_power_w"] < -1000.0)
    assert moving_regen.any() and not mask[moving_regen.to_numpy()].any()
    assert list(summary.index) == ["drive_001"]
    row = summary.loc["drive_001"]
    # the whole standstill is left out: the stop at the charger and the drive's own stop
    assert STOP_S <= row["charging_s"] <= STOP_S + 30.0
    aux_kwh = charged.loc[mask, "aux_power_w"].mean() * row["charging_s"] / 3.6e6
    assert row["charging_kwh"] == pytest.approx(CHARGER_W * STOP_S / 3.6e6 - aux_kwh, rel=0.02)
    assert row["charging_max_kw"] == pytest.approx(CHARGER_W / 1000.0 - 0.3, abs=0.4)
    off_mask, off_summary = find_charging_stops(charged, {"enabled": False})
    assert not off_mask.any() and off_summary.empty


def test_a_charging_stop_is_left_out_of_the_replayed_energy(simulation_params, replay_params):
    """Replayed over the whole log, the drive is credited with 0.9 kWh of charge and reads
    tens of percent off; with the stop left out it replays as the same drive without the
    stop, and the other drives are untouched."""
    primary = synthetic_primary(3)
    charged = with_charging_stop(primary, "drive_001")
    plain = _replay(primary, simulation_params, replay_params)
    whole = _replay(charged, simulation_params, {**replay_params, "charging": {"enabled": False}})
    found = _replay(charged, simulation_params, replay_params)
    assert whole.loc["drive_001", "error_pct"] - plain.loc["drive_001", "error_pct"] > 20.0
    assert found.loc["drive_001", "error_pct"] == pytest.approx(
        plain.loc["drive_001", "error_pct"], abs=0.3)
    assert found.loc["drive_001", "charging_kwh"] == pytest.approx(0.88, abs=0.03)
    assert (found.loc[["drive_000", "drive_002"], "charging_kwh"] == 0.0).all()
    np.testing.assert_allclose(found.loc[["drive_000", "drive_002"], "error_pct"],
                               plain.loc[["drive_000", "drive_002"], "error_pct"], atol=0.3)


@pytest.mark.parametrize("bad", [{"min_power_w": 0.0}, {"max_speed_kmh": -1.0},
                                 {"min_power_kw": 1.0}])
def test_a_bad_charging_rule_names_the_parameter(bad):
    with pytest.raises(ValueError, match="replay.charging"):
        find_charging_stops(synthetic_primary(1), bad)
