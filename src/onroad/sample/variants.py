"""Named campaign variants and generic overrides, so that tests elsewhere can build campaigns
that differ from the default one in a single, documented way::

    generate_campaign("taycan_2gear", camp, truth, seed=1, scale=0.3, variant="no_coastdowns")
    generate_campaign(..., variant="one_level_one_mode+no_steering")
    generate_campaign(..., overrides={"difficulty": {"sensors": {"steering_offset_deg": 1.5}}})

or through Kedro: ``--params sample_data.variant=few_shifts``. A variant is a pure function of
the preset (a deep copy is changed); ``overrides`` are deep-merged after the variants (mappings
merge key by key, anything else replaces). See :data:`VARIANTS` and docs/sample_campaign.md.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping

from onroad.sample.difficulty import neutral_section
from onroad.sample.errors import SampleError


def deep_merge(base: dict, overrides: Mapping) -> dict:
    """``base`` with ``overrides`` merged in (a new dict; nested mappings merged key by key)."""
    out = copy.deepcopy(base)
    for k, v in overrides.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(dict(out[k]), v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _drives(p: dict) -> list[dict]:
    return p["campaign"]["drives"]


def one_level_one_mode(p: dict) -> dict:
    """One suspension level (the first level of the preset's auto-levelling ``above``, else
    its first level) and one drive mode (``normal``) only; no auto-levelling."""
    lev = p.get("levelling") or {}
    level = lev.get("above") or next(iter(p["road_load"]))
    p["road_load"] = {level: p["road_load"][level]}
    p["levelling"] = None
    ref = p["reference"]
    ref["v_range_kmh"] = {level: ref["v_range_kmh"].get(level, [15, 160])}
    modes = (p.get("shift") or {}).get("modes") or {}
    if modes:
        p["shift"]["modes"] = {"normal": modes["normal"]}
    for d in _drives(p):
        d["suspension"] = level
        d["mode"] = "normal"
    return p


def no_coastdowns(p: dict) -> dict:
    """No coastdown drives at all."""
    p["campaign"]["drives"] = [d for d in _drives(p) if d["kind"] != "coastdown"]
    return p


def no_steering(p: dict) -> dict:
    """``steering_wheel_angle`` not logged (neither on CAN nor in decoded tables)."""
    p["logged"] = [s for s in p["logged"] if s != "steering_wheel_angle"]
    return p


def few_shifts(p: dict) -> dict:
    """A drive mode (``sport_plus``) with exactly three upshifts: one shift-pass drive of three
    passes at any ``scale``, and no other drive in that mode (two-gear presets only)."""
    modes = (p.get("shift") or {}).get("modes") or {}
    if "sport_plus" not in modes or len(p["vehicle"]["gear_ratios"]) < 2:
        raise SampleError("variant few_shifts needs a two-gear preset with a sport_plus mode")
    drives = [d for d in _drives(p) if d.get("mode") != "sport_plus"]
    drives.append({"kind": "shift_passes", "suspension": "auto", "mode": "sport_plus",
                   "passes": 3, "exact": True, "once": True, "road": "country",
                   "format": "blf"})
    p["campaign"]["drives"] = drives
    return p


def decoded_only(p: dict) -> dict:
    """Every drive as a decoded CSV table (no can/ folder)."""
    for d in _drives(p):
        d["format"] = "decoded"
        d.pop("dropout", None)
        d.pop("duplicates", None)
    return p


def gnss_export(p: dict) -> dict:
    """Every drive with an IMU/GNSS export beside its recording (a logger with a built-in
    GNSS/IMU, as many OBD loggers have), also on a preset whose vehicle has no IMU (the compact
    family: then its constant-speed drives have a grade source and its replays a headline)."""
    for d in _drives(p):
        d["imu"] = True
    return p


CHARGING_STOP = {"duration_s": 300.0, "power_w": 11000.0}
"""The ``charging_stop`` variant's stop: 5 min at an 11 kW (three-phase AC) charger."""


def charging_stop(p: dict) -> dict:
    """The first everyday (``mixed``) drive stops half-way at a charger
    (:data:`CHARGING_STOP`) and the logger keeps recording: the battery takes ~0.9 kWh at
    standstill, which the drive's measured battery energy must not be credited with."""
    mixed = [d for d in _drives(p) if d["kind"] == "mixed"]
    if not mixed:
        raise SampleError("variant charging_stop needs a preset with an everyday (mixed) drive")
    mixed[0]["charging_stop"] = dict(CHARGING_STOP)
    return p


EVERYDAY_TRIPS = ((900.0, "country"), (900.0, "autobahn"), (900.0, "country"),
                  (900.0, "autobahn"), (600.0, "country"), (600.0, "autobahn"))
"""The ``everyday_trips`` variant's drives: (duration, s, at scale 1; road)."""
EVERYDAY_SIGNALS = ("vehicle_speed", "rear_motor_torque", "accelerator_pedal",
                    "hv_battery_current", "hv_battery_voltage", "hv_battery_soc")
"""What such an export logs besides heating, air-conditioning power and elevation."""


def everyday_trips(p: dict) -> dict:
    """Everyday trips only (no coastdown, no cruise-control holds, no shift passes), exported
    as a public logger dataset is (decoded CSV, the raw-data contract's ``columns.yml``
    example): speed, motor torque, accelerator pedal, battery current, voltage and state of
    charge, heating and air-conditioning power (not the DCDC load), elevation; no gear,
    neutral, brake, steering, motor speed or position. Single-speed presets only (without a
    gear signal two gears cannot be told apart)."""
    if len(p["vehicle"]["gear_ratios"]) != 1:
        raise SampleError("variant everyday_trips needs a single-speed preset")
    level = next(iter(p["road_load"]))
    p["campaign"]["drives"] = [
        {"kind": "mixed", "suspension": level, "mode": "normal", "duration_s": duration,
         "road": road, "format": "decoded"} for duration, road in EVERYDAY_TRIPS]
    p["logged"] = [s for s in p["logged"] if s in EVERYDAY_SIGNALS]
    return p


def coupled_neutral(p: dict) -> dict:
    """The motor stays coupled in neutral, as behind a single-speed reduction without a
    disconnect clutch: coasting turns it, its zero-torque spin loss (cold oil: more) brakes the
    car and is part of the true road load, as it is of published coastdown targets."""
    p["vehicle"]["motor_coupled_in_neutral"] = True
    return p


def neutral(p: dict) -> dict:
    """Every difficulty parameter at its neutral value (no sensor offsets, 20 degC / 100 kPa,
    no drafting or gusts, ...): the easy generator, to isolate one effect with ``overrides``."""
    p["difficulty"] = deep_merge(p["difficulty"], neutral_section())
    return p


def _day(temperature_c: float, pressure_kpa: float) -> Callable[[dict], dict]:
    def apply(p: dict) -> dict:
        amb = p["difficulty"]["ambient"]
        amb["temperature_c"] = [temperature_c - 1.0, temperature_c + 1.0]
        amb["pressure_kpa"] = [pressure_kpa - 0.3, pressure_kpa + 0.3]
        return p
    apply.__doc__ = (f"Every drive on a day of {temperature_c:g} +- 1 degC and {pressure_kpa:g} "
                     "+- 0.3 kPa (the same seed gives the same vehicle: campaigns differ only by "
                     "the day).")
    return apply


VARIANTS: dict[str, Callable[[dict], dict]] = {
    "one_level_one_mode": one_level_one_mode,
    "no_coastdowns": no_coastdowns,
    "no_steering": no_steering,
    "few_shifts": few_shifts,
    "decoded_only": decoded_only,
    "gnss_export": gnss_export,
    "charging_stop": charging_stop,
    "coupled_neutral": coupled_neutral,
    "everyday_trips": everyday_trips,
    "neutral": neutral,
    "winter_day": _day(5.0, 96.0),
    "summer_day": _day(30.0, 101.0),
}
"""name -> function(preset) -> preset."""


def apply_variants(preset: dict, variant) -> dict:
    """Apply ``variant`` (None, a name, ``"a+b"`` or a list of names) to a copy of ``preset``."""
    names = [] if not variant else (
        [v.strip() for v in variant.split("+") if v.strip()] if isinstance(variant, str)
        else [str(v) for v in variant])
    out = copy.deepcopy(preset)
    for name in names:
        if name not in VARIANTS:
            raise SampleError(f"Unknown sample variant {name!r}; use one of {sorted(VARIANTS)} "
                              "(sample_data.variant, or variant= of generate_campaign)")
        out = VARIANTS[name](out)
    return out


def apply_overrides(preset: dict, overrides: Mapping) -> dict:
    """``overrides`` deep-merged into a copy of ``preset`` (``sample_data.overrides``)."""
    if not isinstance(overrides, Mapping):
        raise SampleError(f"sample_data.overrides must be a mapping into the preset, got "
                          f"{type(overrides).__name__}")
    return deep_merge(preset, overrides)
