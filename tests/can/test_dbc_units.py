"""Unit labels (onroad.physics.unit_labels) and the DBC's unit of a mapped signal: a real BLF
whose DBC logs the speed in mph decodes to km/h when the map sets no scale, keeps the user's
explicit scale, and says so; a kW signal read with scale -1 and an unknown label are named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from onroad.can.io import write_recording
from onroad.datasets.can_recording import CanRecordingDataset
from onroad.physics.unit_labels import header_unit, label_conversion
from onroad.physics.units import KMH_PER_MPH


@pytest.mark.parametrize("unit,label,scale,offset", [
    ("km/h", "mph", KMH_PER_MPH, 0.0),
    ("km/h", "m/s", 3.6, 0.0),
    ("km/h", "Unit_KiloMeterPerHour", 1.0, 0.0),
    ("km/h", " kph ", 1.0, 0.0),
    ("1/min", "rad/s", 60.0 / (2.0 * math.pi), 0.0),
    ("1/min", "U/min", 1.0, 0.0),
    ("N m", "N·m", 1.0, 0.0),
    ("N m", "Unit_CentiNewtoMeter", 0.01, 0.0),
    ("W", "kW", 1000.0, 0.0),
    ("degC", "°C", 1.0, 0.0),
    ("degC", "K", 1.0, -273.15),
    ("degC", "°F", 5.0 / 9.0, -160.0 / 9.0),
    ("kPa", "hPa", 0.1, 0.0),
    ("kPa", "mbar", 0.1, 0.0),
    ("kPa", "bar", 100.0, 0.0),
    ("deg", "rad", 180.0 / math.pi, 0.0),
])
def test_known_labels_convert_to_the_canonical_unit(unit, label, scale, offset):
    conv = label_conversion(unit, label)
    assert conv is not None and conv.known
    assert conv.scale == pytest.approx(scale) and conv.offset == pytest.approx(offset)
    assert conv.is_identity == (scale == 1.0 and offset == 0.0)


def test_unknown_and_empty_labels():
    unknown = label_conversion("km/h", "furlong/fortnight")
    assert unknown is not None and not unknown.known and unknown.is_identity
    assert not label_conversion("km/h", "kW").known  # a unit, but of another quantity
    assert label_conversion("km/h", "") is None and label_conversion("km/h", None) is None
    assert label_conversion("", "mph") is None  # enumerations have no unit


def test_header_units():
    assert header_unit("Speed [mph]") == "mph"
    assert header_unit("Speed (km/h)") == "km/h"
    assert header_unit("Battery Current (HV) [ A ]") == "A"
    assert header_unit("vehicle_speed") is None


def _recording(tmp_path, frames_dbc_text: str, map_text: str):
    """A BLF encoded with the fixture DBC and decoded with ``frames_dbc_text`` (the same layout
    with other unit labels) and ``map_text``."""
    (tmp_path / "vehicle.dbc").write_text(frames_dbc_text)
    (tmp_path / "signal_map.yml").write_text(map_text)
    return CanRecordingDataset(filepath=str(tmp_path / "drive.blf"),
                               dbc={"filepath": str(tmp_path / "vehicle.dbc")},
                               signal_map={"filepath": str(tmp_path / "signal_map.yml")}).load()


@pytest.fixture()
def blf(tmp_path, frames):
    write_recording(tmp_path / "drive.blf", frames)
    return tmp_path


@pytest.fixture()
def texts(dbc_path, map_path):
    """The fixture DBC (speed in km/h) and signal map, as text."""
    return dbc_path.read_text(), map_path.read_text()


def test_a_dbc_speed_in_mph_decodes_to_kmh(blf, truth, texts):
    dbc_text, map_text = texts
    logged = truth["ESP_21"]["ESP_v_Signal"]  # the physical values on the bus, here mph
    mph_dbc = dbc_text.replace('[0|655.32] "km/h"', '[0|655.32] "mph"')
    rec = _recording(blf, mph_dbc, map_text)
    speed = rec.signals["vehicle_speed"]
    assert speed.unit == "km/h"
    np.testing.assert_allclose(speed.values, logged * KMH_PER_MPH, atol=0.01 * KMH_PER_MPH)
    note = rec.signal_notes["vehicle_speed"]
    assert "'mph'" in note and "converted to km/h (scale 1.60934" in note and "scale: 1.0" in note
    assert set(rec.signal_notes) == {"vehicle_speed"}  # the other labels are canonical
    # the same DBC under the fixture's own labels: nothing converted, nothing said
    plain = _recording(blf, dbc_text, map_text)
    np.testing.assert_allclose(plain.signals["vehicle_speed"].values, logged, atol=0.01)
    assert plain.signal_notes == {}
    # an explicit scale is the user's word: kept, and silent
    kept = _recording(blf, mph_dbc, map_text.replace(
        "vehicle_speed: ESP_21.ESP_v_Signal",
        "vehicle_speed: {message: ESP_21, signal: ESP_v_Signal, scale: 1.0}"))
    np.testing.assert_allclose(kept.signals["vehicle_speed"].values, logged, atol=0.01)
    assert "vehicle_speed" not in kept.signal_notes


def test_an_explicit_scale_against_the_dbc_unit_and_an_unknown_label_are_named(blf, truth, texts):
    dbc_text, map_text = texts
    dbc = (dbc_text.replace('[0|131070] "W"', '[0|131070] "kW"')
           .replace('[0|655.32] "km/h"', '[0|655.32] "furlong/h"'))
    rec = _recording(blf, dbc, map_text.replace(
        "dcdc_power_hv: DCDC_01.DCDC_Leistung",
        "dcdc_power_hv: {message: DCDC_01, signal: DCDC_Leistung, scale: -1.0}"))
    np.testing.assert_allclose(rec.signals["dcdc_power_hv"].values,
                               -truth["DCDC_01"]["DCDC_Leistung"], atol=2.0)  # as the map says
    assert "'kW'" in rec.signal_notes["dcdc_power_hv"]
    assert "scale 1000" in rec.signal_notes["dcdc_power_hv"]
    assert "sets scale -1" in rec.signal_notes["dcdc_power_hv"]
    assert "no unit onroad knows for km/h" in rec.signal_notes["vehicle_speed"]
    np.testing.assert_allclose(rec.signals["vehicle_speed"].values,
                               truth["ESP_21"]["ESP_v_Signal"], atol=0.01)
    # a sign with the right size agrees with the label: no sentence
    signed = _recording(blf, dbc, map_text.replace(
        "dcdc_power_hv: DCDC_01.DCDC_Leistung",
        "dcdc_power_hv: {message: DCDC_01, signal: DCDC_Leistung, scale: -1000.0}"))
    assert "dcdc_power_hv" not in signed.signal_notes


def test_table_headers_convert_or_name_a_scale_that_does_not_fit():
    from onroad.config.columns import ColumnRef
    from onroad.pipelines.ingestion.tables import header_conversion

    scale, offset, note = header_conversion("vehicle_speed", ColumnRef(column="Speed [mph]"))
    assert (scale, offset) == (KMH_PER_MPH, 0.0) and "converted to km/h" in note
    scale, offset, note = header_conversion("ambient_temperature", ColumnRef(column="T (K)"))
    assert (scale, offset) == (1.0, -273.15) and "'K'" in note
    # a km/h header scaled to mph: kept as configured, and named
    scale, _, note = header_conversion("vehicle_speed", ColumnRef(column="Velocity [km/h]",
                                                                  scale=0.621371))
    assert scale == 0.621371 and "the canonical unit, but decoded/columns.yml scales it" in note
    # fitting scales say nothing: a sign, a unit factor, a few per cent of speedometer error
    for column, s in (("I [A]", -1.0), ("P [kW]", 1000.0), ("v [km/h]", 1.02)):
        name = {"I [A]": "hv_battery_current", "P [kW]": "dcdc_power_hv"}.get(column, "vehicle_speed")
        assert header_conversion(name, ColumnRef(column=column, scale=s)) == (s, 0.0, None)
    # summed columns of different units, and brackets that are no unit, are left alone
    mixed = ColumnRef(columns=["P1 [kW]", "P2 [W]"], scale=1.0)
    assert header_conversion("dcdc_power_hv", mixed) == (1.0, 0.0, None)
    assert header_conversion("hv_battery_current", ColumnRef(column="Current (HV)")) == (1.0, 0.0, None)


@pytest.mark.parametrize("encoding", ["utf-8", "cp1252"])
def test_a_degree_label_reads_the_same_in_either_encoding(tmp_path, encoding):
    """``°C`` is two bytes in a UTF-8 DBC and one in a cp1252 (Vector) DBC: both are read as
    written, so the label is known and nothing is converted or said."""
    from onroad.can.dbc import load_dbc
    from onroad.can.signal_map import SignalRef, with_dbc_units

    text = ('VERSION ""\n\nBS_:\n\nBU_: ECU\n\nBO_ 768 KL_01: 8 ECU\n'
            ' SG_ KL_Aussentemp : 0|8@1+ (0.5,-40) [-40|87.5] "°C" ECU\n')
    path = tmp_path / f"{encoding}.dbc"
    path.write_bytes(text.encode(encoding))
    db = load_dbc(path)
    assert db.messages[0].signals[0].unit == "°C"
    refs = {"ambient_temperature": SignalRef(message="KL_01", signal="KL_Aussentemp")}
    assert with_dbc_units(refs, [db]) == (refs, {})
