"""Which laboratory road load a drive mode is compared with: its own entry, else, for a mode
that changes level with speed, the laboratory's levels composed by speed, else its level."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.physics.road_load import RoadLoad
from onroad.pipelines.cycle_simulation.inputs import choose_road_load, composed_reference

LAB = {"medium": {"f0": 187.0, "f1": 0.25, "f2": 0.0256, "v_min_kmh": 15.0, "v_max_kmh": 160.0},
       "low": {"f0": 166.0, "f1": 0.16, "f2": 0.0245, "v_min_kmh": 15.0, "v_max_kmh": 160.0}}
AUTO = {"dominant_level": "medium",
        "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": 63.0, "level": "medium"},
                            {"from_kmh": 63.0, "to_kmh": None, "level": "low"}]}
ESTIMATE = {"road_load": {("coastdown", "compound_range"): {
    "f0_n": 180.0, "f1_n_per_kmh": 0.1, "f2_n_per_kmh2": 0.025, "status": "estimated",
    "v_min_kmh": 18.0, "v_max_kmh": 150.0}}}


def test_an_auto_levelling_mode_is_compared_with_its_levels_composed_by_speed():
    """Range mode: medium below 63 km/h, low above. Medium alone would be 41-65 N high above
    100 km/h, where a motorway cycle spends its energy; the composed quadratic follows the
    piecewise curve within 2 N there and within 7 N RMSE overall (a quadratic cannot jump: the
    31 N step at 63 km/h is its misfit, at most 11 N beyond 15 km/h from the step)."""
    name, entry = composed_reference(LAB, AUTO["levels_by_speed"])
    assert name == "composed (medium from 0 km/h, low from 63 km/h)"
    curve = RoadLoad.from_mapping(entry)
    v = np.arange(15.0, 160.0, 1.0)
    piecewise = np.where(v < 63.0, RoadLoad.from_mapping(LAB["medium"]).force_n(v),
                         RoadLoad.from_mapping(LAB["low"]).force_n(v))
    misfit = curve.force_n(v) - piecewise
    assert np.sqrt(np.mean(misfit ** 2)) < 7.0
    assert np.abs(misfit[np.abs(v - 63.0) > 15.0]).max() < 12.0
    assert np.abs(misfit[v >= 100]).max() < 2.0
    medium_only = RoadLoad.from_mapping(LAB["medium"]).force_n(v) - piecewise
    assert medium_only[v >= 100].min() > 40.0  # what the single level got wrong
    assert (entry["v_min_kmh"], entry["v_max_kmh"]) == (15.0, 160.0)


def test_the_choice_of_the_reference_and_its_row():
    ref = {"road_load": LAB}
    chosen, rows = choose_road_load("range", AUTO, ESTIMATE, ref)
    assert rows[-1]["case"] == "reference:composed (medium from 0 km/h, low from 63 km/h)"
    assert chosen["reference"]["f2"] == pytest.approx(
        composed_reference(LAB, AUTO["levels_by_speed"])[1]["f2"])
    # the laboratory's own entry for the mode wins
    own = {"road_load": {**LAB, "range": {"f0": 170.0, "f1": 0.2, "f2": 0.025}}}
    chosen, rows = choose_road_load("range", AUTO, ESTIMATE, own)
    assert rows[-1]["case"] == "reference:range" and chosen["reference"]["f0"] == 170.0
    # a level the laboratory did not measure: the dominant level, as before
    only_medium = {"road_load": {"medium": LAB["medium"], "high": LAB["low"]}}
    chosen, rows = choose_road_load("range", AUTO, ESTIMATE, only_medium)
    assert rows[-1]["case"] == "reference:medium"
    # one level at every speed: that level
    fixed = {"dominant_level": "low", "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": None,
                                                           "level": "low"}]}
    assert composed_reference(LAB, fixed["levels_by_speed"]) is None
    _, rows = choose_road_load("sport", fixed, ESTIMATE, ref)
    assert rows[-1]["case"] == "reference:low"
