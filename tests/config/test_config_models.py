"""Config models: valid files parse; bad values give one readable paragraph naming file and field."""

from __future__ import annotations

import pytest
import yaml

from onroad.config import ConfigError, parse_columns, parse_drives, parse_vehicle
from onroad.config.ingestion import IngestionParams, ResampleParams, params_block
from onroad.physics.road_load import wltp_rotating_mass_kg

VEHICLE = {
    "name": "Two-gear rear-wheel-drive BEV",
    "mass_kg": 2282,
    "test_mass_kg": 2432,
    "wheel_radius_m": 0.358,
    "gear_ratios": [15.56, 8.16],
    "driven_axles": 1,
    "rotating_mass_kg": None,
    "frontal_area_m2": 2.33,
    "drag_coefficient": 0.22,
    "max_motor_torque_nm": 357,
    "max_motor_speed_rpm": 16000,
}


def test_vehicle_parses_and_derives_rotating_mass():
    spec = parse_vehicle(dict(VEHICLE), "campaign/vehicle.yml")
    assert spec.n_gears == 2 and not spec.single_speed
    assert spec.rotating_mass_effective_kg == pytest.approx(wltp_rotating_mass_kg(2282))
    assert spec.rotating_mass_effective_kg == pytest.approx(0.03 * (2282 + 25))
    d = spec.to_dict()
    assert d["gear_ratios"] == [15.56, 8.16] and d["n_gears"] == 2
    assert d["rotating_mass_kg"] is None
    assert d["rotating_mass_effective_kg"] == pytest.approx(69.21)
    given = parse_vehicle({**VEHICLE, "rotating_mass_kg": 95.0})
    assert given.rotating_mass_effective_kg == 95.0


def test_single_speed_scalar_ratio():
    spec = parse_vehicle({**VEHICLE, "gear_ratios": 11.5})
    assert spec.single_speed and spec.gear_ratios == [11.5] and spec.gear_ratio(1) == 11.5
    with pytest.raises(ValueError, match="gear 2 does not exist"):
        spec.gear_ratio(2)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mass_kg": -5}, "mass_kg"),
        ({"gear_ratios": []}, "gear_ratios"),
        ({"gear_ratios": [15.56, -1]}, "gear_ratios[1]"),
        ({"driven_axles": 3}, "driven_axles"),
        ({"wheel_radius_m": "big"}, "wheel_radius_m"),
    ],
)
def test_vehicle_bad_values_name_file_and_field(change, field):
    with pytest.raises(ConfigError) as info:
        parse_vehicle({**VEHICLE, **change}, "camp/vehicle.yml")
    text = str(info.value)
    assert text.startswith("camp/vehicle.yml is not valid")
    assert f"`{field}`" in text
    assert "\n" not in text  # one paragraph
    assert "Traceback" not in text


def test_vehicle_missing_field_and_empty_file():
    data = dict(VEHICLE)
    del data["test_mass_kg"]
    with pytest.raises(ConfigError, match=r"`test_mass_kg` is required"):
        parse_vehicle(data, "v.yml")
    with pytest.raises(ConfigError, match="missing or empty"):
        parse_vehicle(None, "v.yml")
    with pytest.raises(ConfigError, match="top level must be a mapping"):
        parse_vehicle([1, 2], "v.yml")


def test_drives_file_enumerations_and_start():
    text = """
    drive_001: {drive_mode: sport, suspension_level: low, purpose: gear_strategy,
                start: 2019-06-25T13:21:14}
    drive_002: {}
    drive_003:
    """
    drives = parse_drives(yaml.safe_load(text), "drives.yml")
    d = drives.to_dict()
    assert d["drive_001"]["drive_mode"] == "sport"
    assert d["drive_001"]["start_unix_s"] == pytest.approx(1561468874.0)
    assert d["drive_002"] == {} and d["drive_003"] == {}
    assert parse_drives(None).to_dict() == {}


def test_drives_unknown_enumeration_is_clear():
    with pytest.raises(ConfigError) as info:
        parse_drives({"drive_017": {"drive_mode": "turbo"}}, "camp/drives.yml")
    text = str(info.value)
    assert "camp/drives.yml" in text and "`drive_017.drive_mode`" in text
    assert "'range'" in text and "'sport_plus'" in text  # the allowed values are listed
    with pytest.raises(ConfigError, match="suspension_level"):
        parse_drives({"d": {"suspension_level": "very-low"}}, "drives.yml")
    with pytest.raises(ConfigError, match="must map to a mapping"):
        parse_drives({"d": "sport"}, "drives.yml")


def test_columns_spec_contract_example():
    text = """
    csv: {sep: ";", decimal: ".", encoding: latin-1}
    time: {column: "Time [s]", unit: s, origin: drive_start}
    signals:
      vehicle_speed: {column: "Velocity [km/h]"}
      hv_battery_current: {column: "Battery Current [A]", scale: -1.0}
      dcdc_power_hv: {columns: ["AirCon Power [kW]", "Heating Power CAN [kW]"], scale: 1000.0}
      altitude: "Elevation [m]"
    """
    spec = parse_columns(yaml.safe_load(text), "decoded/columns.yml")
    assert spec.csv.sep == ";" and spec.csv.encoding == "latin-1"
    assert spec.time.origin == "drive_start"
    assert spec.signals["dcdc_power_hv"].source_columns == ["AirCon Power [kW]", "Heating Power CAN [kW]"]
    assert spec.signals["hv_battery_current"].scale == -1.0
    assert spec.signals["altitude"].column == "Elevation [m]"
    assert parse_columns(None).time.column == "time"


def test_columns_spec_errors():
    with pytest.raises(ConfigError, match=r"did you mean 'vehicle_speed'"):
        parse_columns({"signals": {"vehicle_sped": {"column": "v"}}}, "columns.yml")
    with pytest.raises(ConfigError, match="exactly one of `column` or `columns`"):
        parse_columns({"signals": {"vehicle_speed": {"scale": 2}}}, "columns.yml")
    with pytest.raises(ConfigError, match=r"`time.origin`"):
        parse_columns({"time": {"column": "t", "origin": "gps"}}, "columns.yml")


def test_ingestion_params_validate():
    assert IngestionParams().resample.max_gap_s == 0.5
    with pytest.raises(ConfigError, match=r"ingestion.resample.*`max_gap_s`"):
        params_block(ResampleParams, {"max_gap_s": -1}, "resample")
    with pytest.raises(ConfigError, match="not a known field"):
        params_block(ResampleParams, {"max_gap": 1}, "resample")
    with pytest.raises(ConfigError, match="derivative method"):
        params_block(IngestionParams, {"derive": {"acceleration": {"method": "magic"}}}, "all")
