"""Checks of a generator preset, so that a bad ``parameters_sample_data.yml`` fails with a
sentence naming the key instead of a ``KeyError`` deep inside the simulation."""

from __future__ import annotations

from onroad.sample.errors import SampleError

REQUIRED = {
    "vehicle": ("name", "mass_kg", "test_load_kg", "wheel_radius_m", "gear_ratios",
                "driven_axles", "frontal_area_m2", "drag_coefficient", "rotating_mass_kg",
                "rotor_inertia_kgm2", "gear_shift_min_interval_s"),
    "road_load": (),
    "ambient": ("temperature_c", "reference_c", "tyre_warmup_f0_excess", "tyre_warmup_tau_s"),
    "motor": ("max_torque_nm", "max_power_kw", "max_speed_rpm", "regen_max_torque_nm",
              "regen_max_power_kw", "regen_fade_kmh", "liftoff_regen_force_n", "losses"),
    "gearbox": ("mesh_efficiency", "drag_nm", "drag_nm_per_krpm"),
    "battery": ("ocv_soc_pct", "ocv_v", "r_int_ohm", "capacity_ah", "soc_start_pct"),
    "aux": ("base_w", "hvac_w", "variation_w"),
    "sensors": ("speed_bias", "speed_noise_kmh", "speed_zero_below_kmh", "torque_gain",
                "torque_offset_nm", "torque_noise_nm", "rpm_noise", "current_noise_a",
                "current_offset_a", "voltage_noise_v", "steering_noise_deg", "latency_s",
                "jitter_s", "imu", "dropout", "duplicates"),
    "campaign": ("start", "dbc_name", "drives"),
    "roads": (),
    "origin": ("latitude_deg", "longitude_deg", "altitude_m"),
    "reference": ("lab_sigma_rel", "v_range_kmh", "efficiency_noise_pct_points",
                  "efficiency_grid"),
}
KINDS = ("coastdown", "cruise", "mixed", "shift_passes")
FORMATS = ("blf", "asc", "log", "trc", "mf4", "decoded")
LEVELS = ("very_low", "low", "medium", "high")


def validate_preset(name: str, p: dict) -> None:
    """Raise :class:`SampleError` naming ``sample_data.presets.<name>.<key>`` for a missing or
    inconsistent entry."""
    where = f"sample_data.presets.{name}"
    for section, keys in REQUIRED.items():
        if not isinstance(p.get(section), dict):
            raise SampleError(f"{where}.{section} is missing (or not a mapping)")
        missing = [k for k in keys if k not in p[section]]
        if missing:
            raise SampleError(f"{where}.{section} lacks {missing}")
    for key in ("logged", "steering_drag_n_per_deg2"):
        if key not in p:
            raise SampleError(f"{where}.{key} is missing")
    bad = [lvl for lvl in p["road_load"] if lvl not in LEVELS]
    if bad or not p["road_load"]:
        raise SampleError(f"{where}.road_load: levels must be among {LEVELS}, got "
                          f"{sorted(p['road_load'])}")
    for lvl, c in p["road_load"].items():
        if not all(k in c for k in ("f0", "f1", "f2")):
            raise SampleError(f"{where}.road_load.{lvl} needs f0 (N), f1 (N/(km/h)), f2 (N/(km/h)^2)")
    nm = p.get("normal_mode")
    if nm and (nm.get("below") not in p["road_load"] or nm.get("above") not in p["road_load"]):
        raise SampleError(f"{where}.normal_mode below/above must be levels of road_load")
    n_gears = len(p["vehicle"]["gear_ratios"])
    for i, d in enumerate(p["campaign"]["drives"]):
        w = f"{where}.campaign.drives[{i}]"
        if d.get("kind") not in KINDS:
            raise SampleError(f"{w}.kind must be one of {KINDS}, got {d.get('kind')!r}")
        if d.get("format", "blf") not in FORMATS:
            raise SampleError(f"{w}.format must be one of {FORMATS}, got {d.get('format')!r}")
        if d.get("road", "country") not in p["roads"]:
            raise SampleError(f"{w}.road {d.get('road')!r} is not in {where}.roads")
        susp = d.get("suspension", "auto")
        if susp != "auto" and susp not in p["road_load"]:
            raise SampleError(f"{w}.suspension {susp!r} has no road_load entry")
        for e in d.get("spoil", []):
            if e not in ("steering", "brake"):
                raise SampleError(f"{w}.spoil: {e!r} is not steering or brake")
        mode = d.get("mode", "normal")
        if n_gears > 1 and mode not in (p.get("shift") or {}).get("modes", {}):
            raise SampleError(f"{w}.mode {mode!r} has no shift strategy in {where}.shift.modes")
