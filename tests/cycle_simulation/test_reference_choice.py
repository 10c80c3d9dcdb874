"""Which laboratory road load a drive mode is compared with: its own entry, else, for a mode
that changes level with speed, the laboratory's levels composed by speed, else its level."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.physics.road_load import RoadLoad
from onroad.pipelines.cycle_simulation.composition import composed_reference
from onroad.pipelines.cycle_simulation.inputs import choose_road_load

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


def _estimate(f0, f1, f2, lo, hi, ref_shift_n=-10.0):
    """A results-contract estimate with a reference_conditions block (f0 ``ref_shift_n`` off)."""
    return {"f0_n": f0, "f1_n_per_kmh": f1, "f2_n_per_kmh2": f2, "v_min_kmh": lo, "v_max_kmh": hi,
            "status": "estimated",
            "reference_conditions": {"f0_n": f0 + ref_shift_n, "f1_n_per_kmh": f1,
                                     "f2_n_per_kmh2": f2, "standard": "gtr15",
                                     "corrections": ["rolling_resistance_temperature"],
                                     "inputs": {"k0_per_k": 0.0086}}}


def test_an_auto_levelling_mode_without_a_compound_estimate_composes_its_level_estimates():
    """No coastdowns: the normal mode (medium below 61 km/h, low above) has constant-speed
    estimates per level only. Medium alone would carry medium's aero to the motorway; the
    composed estimate follows each level in its band (at reference conditions) within the
    quadratic's misfit, keeps a reference_conditions block for the replay, and says so."""
    medium = _estimate(197.0, 0.25, 0.0256, 20.0, 80.0)
    low = _estimate(176.0, 0.16, 0.0245, 60.0, 160.0)
    estimated = {"road_load": {("constant_speed", "medium"): medium,
                               ("constant_speed", "low"): low}}
    facts = {"dominant_level": "medium",
             "levels_by_speed": [{"from_kmh": 0.0, "to_kmh": 61.0, "level": "medium"},
                                 {"from_kmh": 61.0, "to_kmh": None, "level": "low"}]}
    chosen, rows = choose_road_load("normal", facts, estimated, {"road_load": LAB})
    est = rows[0]
    assert est["case"] == "rlc_constant_speed.composed (medium from 0 km/h, low from 61 km/h)"
    assert "levels composed by speed" in est["note"] and "valid 20-160 km/h" in est["note"]
    model = chosen["estimated"]
    assert model["composed_from"] == {"medium": "rlc_constant_speed.medium",
                                      "low": "rlc_constant_speed.low"}
    curve = RoadLoad.from_mapping(model)
    v = np.arange(20.0, 160.0, 1.0)
    at_ref = np.where(v < 61.0, RoadLoad.from_mapping(medium["reference_conditions"]).force_n(v),
                      RoadLoad.from_mapping(low["reference_conditions"]).force_n(v))
    assert np.sqrt(np.mean((curve.force_n(v) - at_ref) ** 2)) < 7.0
    assert np.abs(curve.force_n(v) - at_ref)[v >= 100].max() < 3.0
    block = model["reference_conditions"]
    assert block["f2_n_per_kmh2"] == pytest.approx(model["f2_n_per_kmh2"])
    assert block["corrections"] == ["rolling_resistance_temperature"]
    # a coastdown compound of the mode wins; a level without an estimate: the single level
    compound = _estimate(190.0, 0.2, 0.025, 18.0, 150.0)
    _, rows = choose_road_load("normal", facts, {"road_load": {
        **estimated["road_load"], ("coastdown", "compound_normal"): compound}}, {"road_load": LAB})
    assert rows[0]["case"] == "rlc_coastdown.compound_normal"
    _, rows = choose_road_load("normal", facts, {"road_load": {
        ("constant_speed", "medium"): medium}}, {"road_load": LAB})
    assert rows[0]["case"] == "rlc_constant_speed.medium"
