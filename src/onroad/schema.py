"""The primary table: one row per 10 Hz sample of every drive, the input of every algorithm.

Written by the ingestion pipeline as ``drives_primary`` (``data/03_primary``). All algorithms
read only this table (and ``vehicle``), never raw files. Units are in the column names; signs
follow the raw-data contract (battery current positive when discharging, torque positive when
driving). IMU/GNSS columns are NaN for drives without an IMU export.

``CANONICAL_TO_PRIMARY`` maps the canonical CAN signal names of the raw-data contract to the
primary columns. The ambient signals (:data:`AMBIENT_SIGNALS`) are optional: NaN when a drive
neither logs them nor has a drives.yml value (``ambient_temperature_c``,
``ambient_pressure_kpa``).
"""

from __future__ import annotations

SAMPLE_RATE_HZ = 10.0
"""The common time base of the primary table."""

CANONICAL_TO_PRIMARY: dict[str, str] = {
    "vehicle_speed": "vehicle_speed_kmh",
    "engine_rpm": "motor_speed_rpm",
    "rear_motor_torque": "motor_torque_nm",
    "gear_selected": "gear",
    "gear_selected_neutral": "neutral",
    "accelerator_pedal": "accelerator_pedal_pct",
    "brake_pedal_activated": "brake",
    "steering_wheel_angle": "steering_wheel_angle_deg",
    "hv_battery_current": "battery_current_a",
    "hv_battery_voltage": "battery_voltage_v",
    "hv_battery_soc": "soc_pct",
    "dcdc_power_hv": "aux_power_w",
    "suspension_level": "suspension_level",
    "drive_mode": "drive_mode",
    "spoiler_level": "spoiler_level",
    "air_intake_level_1": "air_intake_level_1_pct",
    "air_intake_level_2": "air_intake_level_2_pct",
    # optional ambient / on-board anemometer signals (CAN or decoded tables), 1 Hz typical
    "ambient_temperature": "ambient_temperature_c",     # deg C
    "ambient_pressure": "ambient_pressure_kpa",         # kPa
    "relative_air_speed": "relative_air_speed_kmh",     # km/h, air speed seen by the vehicle
    "relative_air_angle": "relative_air_angle_deg",     # deg, yaw angle of the relative air flow
    # IMU / GNSS (imu/<drive>.csv or decoded tables)
    "speed_gnss": "speed_gnss_kmh",
    "pitch": "pitch_deg",
    "altitude": "altitude_m",
    "latitude": "latitude_deg",
    "longitude": "longitude_deg",
    "accel_x": "accel_x_mps2",
}

CAN_SIGNALS: tuple[str, ...] = (
    "vehicle_speed",
    "engine_rpm",
    "rear_motor_torque",
    "gear_selected",
    "gear_selected_neutral",
    "accelerator_pedal",
    "brake_pedal_activated",
    "steering_wheel_angle",
    "hv_battery_current",
    "hv_battery_voltage",
    "hv_battery_soc",
    "dcdc_power_hv",
    "suspension_level",
    "drive_mode",
    "spoiler_level",
    "air_intake_level_1",
    "air_intake_level_2",
    "ambient_temperature",
    "ambient_pressure",
    "relative_air_speed",
    "relative_air_angle",
)
AMBIENT_SIGNALS: tuple[str, ...] = (
    "ambient_temperature",
    "ambient_pressure",
    "relative_air_speed",
    "relative_air_angle",
)
"""Optional CAN/decoded signals (part of :data:`CAN_SIGNALS`): ambient temperature (deg C),
ambient pressure (kPa), and an on-board anemometer's relative air speed (km/h) and angle (deg).
Numeric, interpolated like every other number; NaN when absent."""
AMBIENT_FROM_DRIVES_YML: dict[str, str] = {
    "ambient_temperature": "ambient_temperature_c",
    "ambient_pressure": "ambient_pressure_kpa",
}
"""Ambient signals that drives.yml may fill (canonical name -> drives.yml key, which is also
the primary column) when the drive does not log them; a logged signal wins."""
IMU_SIGNALS: tuple[str, ...] = ("speed_gnss", "pitch", "altitude", "latitude", "longitude", "accel_x")
IMU_UNITS: dict[str, str] = {"speed_gnss": "km/h", "pitch": "deg", "altitude": "m",
                             "latitude": "deg", "longitude": "deg", "accel_x": "m/s^2"}
"""Units of the IMU/GNSS signals (raw-data contract)."""

ENUM_SIGNALS: dict[str, tuple[str, ...]] = {
    "suspension_level": ("very_low", "low", "medium", "high"),
    "drive_mode": ("range", "normal", "sport", "sport_plus"),
}
"""Enumerations and their canonical names (carried as strings in the primary table)."""

TEXT_SIGNALS: tuple[str, ...] = (*ENUM_SIGNALS, "spoiler_level")
"""Signals carried as text (the enumerations and ``spoiler_level``, whose names are the
vehicle's); every other canonical signal is a number."""

BOOLEAN_SIGNALS: tuple[str, ...] = ("gear_selected_neutral", "brake_pedal_activated")
HELD_SIGNALS: tuple[str, ...] = (
    "gear_selected",
    "gear_selected_neutral",
    "brake_pedal_activated",
    "suspension_level",
    "drive_mode",
    "spoiler_level",
)
"""Signals that are held (previous value) when resampled, never interpolated."""

DERIVED_COLUMNS: dict[str, str] = {
    "acceleration_mps2": "d(vehicle_speed)/dt, m/s^2 (derivative method is a parameter)",
    "motor_speed_radps": "motor angular speed, rad/s",
    "mechanical_power_w": "motor_torque_nm * motor_speed_radps, W (positive when driving)",
    "battery_power_w": "battery_voltage_v * battery_current_a, W (positive when discharging)",
    "gear_ratio": "overall motor-to-wheel ratio of the gear in use (NaN in neutral)",
    "steering_angle_centred_deg": "steering_wheel_angle_deg minus the drive's zero offset "
                                  "(steering_offset_deg of the ingestion report, estimated while "
                                  "driving straight), lightly smoothed, deg; NaN when the angle "
                                  "is not logged",
}

PRIMARY_COLUMNS: tuple[str, ...] = (
    "drive",
    "time_s",
    *(CANONICAL_TO_PRIMARY[s] for s in CAN_SIGNALS),
    *(CANONICAL_TO_PRIMARY[s] for s in IMU_SIGNALS),
    *DERIVED_COLUMNS,
    "gap",
)
"""Every column of ``drives_primary``, in order. ``time_s`` is seconds since the drive's first
CAN sample on the CAN logger's clock; ``gap`` is True on samples inside a signal dropout longer
than the configured limit (values there are NaN, never interpolated)."""
