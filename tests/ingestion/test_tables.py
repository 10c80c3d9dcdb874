"""columns.yml applied to a table; long <-> signal conversions keep enumerations exact."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad.config import parse_columns
from onroad.datasets.errors import DecodedTableError
from onroad.pipelines.ingestion.tables import (
    apply_columns_spec,
    concat_long,
    long_to_signals,
    signals_to_long,
)

START = 1_561_468_874.0  # 2019-06-25T13:21:14Z


def test_units_origins_sums_and_enumerations():
    table = pd.DataFrame({
        "t [ms]": [0, 100, 200],
        "p1 [kW]": [1.0, 1.0, 1.0], "p2 [kW]": [0.5, 0.5, 0.5],
        "mode": [1, 1, 2],
        "level": ["low", "low", "medium"],
    })
    spec = parse_columns({
        "time": {"column": "t [ms]", "unit": "ms", "origin": "drive_start"},
        "signals": {
            "vehicle_speed": {"column": "p1 [kW]", "scale": 10.0},
            "dcdc_power_hv": {"columns": ["p1 [kW]", "p2 [kW]"], "scale": 1000.0},
            "drive_mode": {"column": "mode", "values": {1: "normal", 2: "sport"}},
            "suspension_level": {"column": "level"},
        },
    })
    sigs, absolute = apply_columns_spec(table, spec, "d.csv", START)
    assert absolute
    t, v, source = sigs["dcdc_power_hv"]
    assert t.tolist() == pytest.approx([START, START + 0.1, START + 0.2])
    assert v.tolist() == [1500.0] * 3 and source == "decoded:p1 [kW]+p2 [kW]"
    assert list(sigs["drive_mode"][1]) == ["normal", "normal", "sport"]
    assert list(sigs["suspension_level"][1]) == ["low", "low", "medium"]
    _, absolute = apply_columns_spec(table, spec, "d.csv", None)
    assert not absolute  # drive_start without drives.yml start


def test_datetime_time_column():
    table = pd.DataFrame({"ts": ["2019-06-25 13:21:14.0", "2019-06-25 13:21:14.5"], "vehicle_speed": [1.0, 2.0]})
    spec = parse_columns({"time": {"column": "ts", "unit": "datetime", "origin": "unix"}})
    sigs, absolute = apply_columns_spec(table, spec, "d.csv", None)
    assert absolute and sigs["vehicle_speed"][0].tolist() == pytest.approx([START, START + 0.5])


def test_errors_name_the_file():
    table = pd.DataFrame({"time": [0.0, 1.0], "level": ["tief", "hoch"], "v": ["a", "b"]})
    with pytest.raises(DecodedTableError, match=r"d\.csv.*'tief'.*values:"):
        apply_columns_spec(table, parse_columns({"signals": {"suspension_level": "level"}}), "d.csv", None)
    with pytest.raises(DecodedTableError, match=r"d\.csv: column 'v' is not numeric"):
        apply_columns_spec(table, parse_columns({"signals": {"vehicle_speed": "v"}}), "d.csv", None)
    with pytest.raises(DecodedTableError, match=r"no time column 'Time'"):
        apply_columns_spec(table, parse_columns({"time": {"column": "Time"}}), "d.csv", None)


def test_long_round_trip_keeps_values_and_order():
    t = np.array([0.0, 0.2, 0.1, 0.3])
    modes = np.array(["normal", None, "sport", "sport"], dtype=object)
    a = signals_to_long("x", {"vehicle_speed": (t + 100, np.arange(4.0), "ESP.v"),
                              "drive_mode": (t + 100, modes, "FP.mode")}, 100.0)
    b = signals_to_long("y", {"vehicle_speed": (t, np.ones(4), "ESP.v")}, 0.0)
    long = concat_long([a, b])
    assert isinstance(long["signal"].dtype, pd.CategoricalDtype)
    back = long_to_signals(long[long["drive"] == "x"])
    assert back["vehicle_speed"][0].tolist() == pytest.approx(t.tolist())  # logged order kept
    assert list(back["drive_mode"][1]) == ["normal", None, "sport", "sport"]
    assert long_to_signals(long[long["drive"] == "y"])["vehicle_speed"][1].tolist() == [1.0] * 4


def test_numeric_signals_from_text_columns_are_numbers():
    """A boolean written as True/False text, and a gear lever mapped with `values:` to a
    boolean and to gears, come out as numbers (the 10 Hz table cannot hold names there)."""
    table = pd.DataFrame({"time": [0.0, 0.1, 0.2, 0.3], "v": [10.0, 11.0, 12.0, 13.0],
                          "brake": ["True", "False", "false", "TRUE"],
                          "lever": ["P", "N", "D", "SNA"]})
    spec = parse_columns({"time": {"column": "time", "unit": "s", "origin": "unix"}, "signals": {
        "vehicle_speed": {"column": "v"}, "brake_pedal_activated": {"column": "brake"},
        "gear_selected_neutral": {"column": "lever", "values": {"N": True, "P": False,
                                                                "D": "false"}},
        "gear_selected": {"column": "lever", "values": {"D": 1}}}})
    sigs, _ = apply_columns_spec(table, spec, "d.csv", None)
    assert sigs["brake_pedal_activated"][1].tolist() == [1.0, 0.0, 0.0, 1.0]
    np.testing.assert_array_equal(sigs["gear_selected_neutral"][1], [0.0, 1.0, 0.0, np.nan])
    np.testing.assert_array_equal(sigs["gear_selected"][1], [np.nan, np.nan, 1.0, np.nan])
