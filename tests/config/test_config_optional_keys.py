"""vehicle.yml's optional keys (validated, defaulted, the defaults listed), drives.yml's
weather keys (checked for their unit), the CAN speed latency moved out of the ingestion
parameters, and the one input-error family."""

from __future__ import annotations

import pytest

from onroad.can.errors import CanError, SignalMapError
from onroad.config import ConfigError, InputError, parse_drives, parse_vehicle
from onroad.config.ingestion import ClockParams, params_block
from onroad.datasets.errors import CampaignError, NoUsableDriveError, SpeedSignalMissingError

VEHICLE = {
    "name": "BEV", "mass_kg": 2282, "test_mass_kg": 2432, "wheel_radius_m": 0.358,
    "gear_ratios": [15.56, 8.16], "frontal_area_m2": 2.33, "drag_coefficient": 0.22,
    "max_motor_torque_nm": 357, "max_motor_speed_rpm": 16000,
}
OPTIONAL = {
    "test_mass_before_kg": 2440.0, "test_mass_after_kg": 2425.0, "can_speed_latency_s": 0.045,
    "max_regen_power_kw": 265.0, "levelling_switch_speed_kmh": 150.0,
    "gearbox_efficiency": 0.975, "gearbox_drag_nm": 1.2, "yaw_drag_per_rad2": 3.5,
    "unlogged_auxiliary_power_w": 350.0,
}


def test_optional_keys_are_carried_and_no_default_is_listed():
    v = parse_vehicle({**VEHICLE, **OPTIONAL, "driven_axles": 1, "rotating_mass_kg": 80.0},
                      "camp/vehicle.yml").to_dict()
    for key, value in OPTIONAL.items():
        assert v[key] == value
    assert v["defaults_used"] == {}


def test_defaults_are_listed_with_what_they_mean():
    v = parse_vehicle(dict(VEHICLE), "camp/vehicle.yml").to_dict()
    assert v["can_speed_latency_s"] == 0.0
    for key in ("max_regen_power_kw", "levelling_switch_speed_kmh", "gearbox_efficiency",
                "gearbox_drag_nm", "test_mass_before_kg", "test_mass_after_kg"):
        assert v[key] is None
    used = v["defaults_used"]
    assert used["can_speed_latency_s"] == ("0 s: not in vehicle.yml; the IMU clock offsets then "
                                           "include the CAN speed latency")
    assert "estimated from the data" in used["max_regen_power_kw"]
    assert "logged suspension level" in used["levelling_switch_speed_kmh"]
    assert "estimated from the campaign" in used["gearbox_efficiency"]
    assert v["yaw_drag_per_rad2"] is None and "ASSUMED" in used["yaw_drag_per_rad2"]
    assert "estimated from the campaign" in used["gearbox_drag_nm"]
    assert v["unlogged_auxiliary_power_w"] is None
    assert used["unlogged_auxiliary_power_w"].startswith("0 W: not in vehicle.yml")
    assert "12 V" in used["unlogged_auxiliary_power_w"]
    assert "2432 kg" in used["test_mass_before_kg"] and "GTR 15" in used["test_mass_after_kg"]
    assert "WLTP allowance" in used["rotating_mass_kg"] and "driven_axles" in used
    # an explicit null is a default too, and says so
    v = parse_vehicle({**VEHICLE, "gearbox_efficiency": None}).to_dict()
    assert v["defaults_used"]["gearbox_efficiency"].startswith("null: null in vehicle.yml")
    # the vehicle dict parses again (the derived keys are ignored)
    first = parse_vehicle({**VEHICLE, **OPTIONAL}).to_dict()
    again = parse_vehicle(first).to_dict()
    assert {k: again[k] for k in OPTIONAL} == {k: first[k] for k in OPTIONAL}


@pytest.mark.parametrize(("key", "value", "says"), [
    ("can_speed_latency_s", -0.02, "greater than or equal to 0"),
    ("gearbox_efficiency", 1.05, "less than or equal to 1"),
    ("gearbox_efficiency", 97.5, "less than or equal to 1"),
    ("gearbox_efficiency", 0.0, "greater than 0"),
    ("gearbox_drag_nm", -1.0, "greater than or equal to 0"),
    ("max_regen_power_kw", -50.0, "greater than 0"),
    ("test_mass_before_kg", 0.0, "greater than 0"),
    ("levelling_switch_speed_kmh", "fast", "valid number"),
    ("unlogged_auxiliary_power_w", -350.0, "greater than or equal to 0"),
    ("unlogged_auxiliary_power_w", 350e3, "less than or equal to 20000"),
])
def test_bad_optional_values_are_refused_naming_the_key(key, value, says):
    with pytest.raises(ConfigError) as info:
        parse_vehicle({**VEHICLE, key: value}, "camp/vehicle.yml")
    text = str(info.value)
    assert text.startswith("camp/vehicle.yml is not valid") and f"`{key}`" in text
    assert says in text and repr(value) in text and "\n" not in text


def test_drives_yml_weather_keys_and_their_units():
    d = parse_drives({"d1": {"ambient_temperature_c": -3.5, "ambient_pressure_kpa": 96.2,
                             "wind_speed_mps": 4.0, "wind_from_deg": 225}}).to_dict()
    assert d["d1"] == {"ambient_temperature_c": -3.5, "ambient_pressure_kpa": 96.2,
                       "wind_speed_mps": 4.0, "wind_from_deg": 225.0}
    for entry, field, hint in [
        ({"ambient_temperature_c": 291.2}, "d1.ambient_temperature_c", "kelvin"),
        ({"ambient_pressure_kpa": 1013.0}, "d1.ambient_pressure_kpa", "hPa"),
        ({"ambient_pressure_kpa": 101325.0}, "d1.ambient_pressure_kpa", "looks like Pa"),
        ({"ambient_pressure_kpa": 1.01}, "d1.ambient_pressure_kpa", "bar"),
        ({"wind_from_deg": 400}, "d1.wind_from_deg", "360"),
        ({"wind_speed_mps": -1}, "d1.wind_speed_mps", "greater than or equal to 0"),
    ]:
        with pytest.raises(ConfigError) as info:
            parse_drives({"d1": entry}, "camp/drives.yml")
        text = str(info.value)
        assert "camp/drives.yml" in text and f"`{field}`" in text and hint in text, text


def test_can_speed_latency_is_no_longer_an_ingestion_parameter():
    with pytest.raises(ConfigError) as info:
        params_block(ClockParams, {"can_speed_latency_s": 0.03}, "clock")
    text = str(info.value)
    assert "ingestion.clock" in text and "vehicle.yml" in text and "can_speed_latency_s" in text
    assert "can_speed_latency_s" not in ClockParams.model_fields


@pytest.mark.parametrize("cls", [ConfigError, CampaignError, NoUsableDriveError,
                                 SpeedSignalMissingError, CanError, SignalMapError])
def test_one_error_family_whose_str_is_one_paragraph(cls):
    assert issubclass(cls, InputError) and issubclass(cls, ValueError)
    exc = (cls("camp/x.yml", ["field `a` is wrong", "field `b`\n  too"]) if cls is ConfigError
           else cls("camp/x.yml is wrong:\n  line one\n\tline two. Fix it."))
    text = str(exc)
    assert "\n" not in text and "\t" not in text and "  " not in text
    assert text.startswith("camp/x.yml")
