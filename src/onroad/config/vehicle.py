"""``vehicle.yml``: the vehicle specification of a campaign (raw-data contract).

Validated into :class:`VehicleSpec`; the ``vehicle`` dataset that every pipeline reads is
:meth:`VehicleSpec.to_dict`: the contract keys (optional ones present with their default),
``rotating_mass_effective_kg``, ``n_gears`` and ``defaults_used`` - one sentence per key whose
default was used, so results that rest on an assumption can say so.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, field_validator

from onroad.config.errors import ConfigError, as_mapping, unknown_keys_message, validate_model
from onroad.physics.road_load import wltp_rotating_mass_kg

log = logging.getLogger(__name__)


class VehicleSpec(BaseModel):
    """The vehicle under test.

    Attributes:
        name: free text.
        mass_kg: curb mass (mass in running order), kg; selects the WLTP rotating-mass allowance.
        test_mass_kg: mass during the tests (driver, equipment), kg; used by the physics.
        wheel_radius_m: dynamic rolling radius, m.
        gear_ratios: overall motor-to-wheel ratio per gear (index 0 = gear 1), dimensionless.
        driven_axles: 1 or 2.
        rotating_mass_kg: equivalent mass of the rotating parts, kg; ``None`` = WLTP allowance.
        frontal_area_m2: frontal area, m^2.
        drag_coefficient: c_w, dimensionless.
        max_motor_torque_nm: motor torque limit, N m.
        max_motor_speed_rpm: motor speed limit, 1/min.
        test_mass_before_kg / test_mass_after_kg: vehicle mass weighed before / after the test
            (GTR 15), kg; ``None`` = not weighed (``test_mass_kg`` stands for both).
        can_speed_latency_s: how much the CAN ``vehicle_speed`` lags the true motion (wheel-speed
            filtering, message scheduling), s, >= 0; ``None``/absent = 0 (the IMU clock offsets
            then include this latency).
        max_regen_power_kw: largest regenerative (recuperation) power, kW; ``None`` = estimated
            from the data.
        levelling_switch_speed_kmh: speed above which the suspension lowers itself, km/h;
            ``None`` = read from the logged suspension level.
        gearbox_efficiency: gearbox efficiency, 0 < eta <= 1; ``None`` = estimated from the
            campaign (replay), the conf's ASSUMED value for the constant-speed road load.
        gearbox_drag_nm: gearbox drag torque at the motor, N m, >= 0; ``None`` = as
            ``gearbox_efficiency``.
        yaw_drag_per_rad2: drag rise with the yaw angle β of the relative air,
            ``c_d(β) = c_d0·(1 + k·β²)``, 1/rad², >= 0 (a wind-tunnel yaw sweep); ``None`` = the
            road-load conf's ASSUMED value (``reference_conditions.yaw_drag_per_rad2``).
        unlogged_auxiliary_power_w: mean auxiliary load on the HV bus that the logged
            ``dcdc_power_hv`` leaves out, W, >= 0 - typically the 12 V DC/DC converter's load
            when a logger export sums only heating and air conditioning into it. Added to the
            logged auxiliary power wherever that is logged; ``None``/absent = 0 W (ASSUMED: the
            logged signal holds every auxiliary load; a load it leaves out is counted as
            drive-unit loss by the efficiency map).
    """

    model_config = ConfigDict(extra="allow", frozen=True)

    name: str = "vehicle"
    mass_kg: PositiveFloat
    test_mass_kg: PositiveFloat
    wheel_radius_m: PositiveFloat = Field(le=1.5)
    gear_ratios: list[PositiveFloat] = Field(min_length=1)
    driven_axles: Literal[1, 2] = 1
    rotating_mass_kg: float | None = Field(default=None, ge=0.0)
    frontal_area_m2: PositiveFloat
    drag_coefficient: PositiveFloat = Field(le=2.0)
    max_motor_torque_nm: PositiveFloat
    max_motor_speed_rpm: PositiveFloat
    test_mass_before_kg: PositiveFloat | None = None
    test_mass_after_kg: PositiveFloat | None = None
    can_speed_latency_s: float | None = Field(default=None, ge=0.0, le=1.0)
    max_regen_power_kw: PositiveFloat | None = None
    levelling_switch_speed_kmh: PositiveFloat | None = Field(default=None, le=400.0)
    gearbox_efficiency: float | None = Field(default=None, gt=0.0, le=1.0)
    gearbox_drag_nm: float | None = Field(default=None, ge=0.0)
    yaw_drag_per_rad2: float | None = Field(default=None, ge=0.0, le=50.0)
    unlogged_auxiliary_power_w: float | None = Field(default=None, ge=0.0, le=20000.0)

    @field_validator("gear_ratios", mode="before")
    @classmethod
    def _ratios_list(cls, v: Any) -> Any:
        if isinstance(v, (int, float)):
            return [v]
        return v

    @property
    def rotating_mass_effective_kg(self) -> float:
        """The given equivalent rotating mass, else the WLTP allowance for ``mass_kg``, kg."""
        if self.rotating_mass_kg is not None:
            return float(self.rotating_mass_kg)
        return float(wltp_rotating_mass_kg(self.mass_kg))

    @property
    def n_gears(self) -> int:
        return len(self.gear_ratios)

    @property
    def single_speed(self) -> bool:
        return self.n_gears == 1

    def gear_ratio(self, gear: int) -> float:
        """Overall ratio of ``gear`` (1-based)."""
        if not 1 <= gear <= self.n_gears:
            raise ValueError(f"gear {gear} does not exist: the vehicle has {self.n_gears} gear(s)")
        return float(self.gear_ratios[gear - 1])

    @property
    def can_speed_latency_effective_s(self) -> float:
        """``can_speed_latency_s``, 0 s when not given."""
        return float(self.can_speed_latency_s or 0.0)

    def defaults_used(self) -> dict[str, str]:
        """Optional key -> the default used and what it means, for every optional key that
        ``vehicle.yml`` leaves out or sets to null."""
        given = {k for k in self.model_fields_set if getattr(self, k) is not None}

        def why(key: str) -> str:
            return "null in vehicle.yml" if key in self.model_fields_set else "not in vehicle.yml"

        out: dict[str, str] = {}
        if "driven_axles" not in self.model_fields_set:
            out["driven_axles"] = "1: not in vehicle.yml (one driven axle assumed)"
        if "rotating_mass_kg" not in given:
            out["rotating_mass_kg"] = (
                f"WLTP allowance {self.rotating_mass_effective_kg:.1f} kg (3 % of mass_kg + "
                f"25 kg): {why('rotating_mass_kg')}")
        for key in ("test_mass_before_kg", "test_mass_after_kg"):
            if key not in given:
                out[key] = (f"test_mass_kg ({self.test_mass_kg:g} kg): {why(key)}; the mass "
                            "before and after the test is taken as test_mass_kg (no GTR 15 "
                            "mass-change check)")
        if "can_speed_latency_s" not in given:
            out["can_speed_latency_s"] = (f"0 s: {why('can_speed_latency_s')}; the IMU clock "
                                          "offsets then include the CAN speed latency")
        if "max_regen_power_kw" not in given:
            out["max_regen_power_kw"] = f"null: {why('max_regen_power_kw')}; estimated from the data"
        if "levelling_switch_speed_kmh" not in given:
            out["levelling_switch_speed_kmh"] = (f"null: {why('levelling_switch_speed_kmh')}; read "
                                                 "from the logged suspension level")
        for key in ("gearbox_efficiency", "gearbox_drag_nm"):
            if key not in given:
                out[key] = f"null: {why(key)}; estimated from the campaign"
        if "yaw_drag_per_rad2" not in given:
            out["yaw_drag_per_rad2"] = (f"null: {why('yaw_drag_per_rad2')}; the crosswind drag "
                                        "rise uses the road-load conf's ASSUMED yaw sensitivity")
        if "unlogged_auxiliary_power_w" not in given:
            out["unlogged_auxiliary_power_w"] = (
                f"0 W: {why('unlogged_auxiliary_power_w')}; the logged dcdc_power_hv is taken to "
                "hold every auxiliary load (a load it leaves out, such as the 12 V DC/DC load of "
                "an export with only heating and air conditioning, counts as drive-unit loss in "
                "the efficiency map)")
        return out

    def to_dict(self) -> dict[str, Any]:
        """The ``vehicle`` dataset: contract keys (optional ones with their default; keys
        "estimated from the data" stay None), ``rotating_mass_effective_kg``, ``n_gears`` and
        ``defaults_used`` (:meth:`defaults_used`)."""
        out = self.model_dump()
        out["gear_ratios"] = [float(g) for g in self.gear_ratios]
        out["can_speed_latency_s"] = self.can_speed_latency_effective_s
        out["rotating_mass_effective_kg"] = self.rotating_mass_effective_kg
        out["n_gears"] = self.n_gears
        out["defaults_used"] = self.defaults_used()
        return out


KNOWN_VEHICLE_KEYS = tuple(VehicleSpec.model_fields)
DERIVED_VEHICLE_KEYS = ("rotating_mass_effective_kg", "n_gears", "defaults_used")
"""Keys that :meth:`VehicleSpec.to_dict` adds (ignored when a ``vehicle`` dict is parsed again)."""


def parse_vehicle(data: Any, source: str | Path = "vehicle.yml") -> VehicleSpec:
    """Validate a loaded ``vehicle.yml``; raises :class:`ConfigError` naming file and field.

    Keys that are not part of the contract are kept but logged (with close matches, to catch
    typos such as ``mass_kgs``).
    """
    if data is None:
        raise ConfigError(source, ["the file is missing or empty"], "Every campaign needs "
                          "vehicle.yml (see the raw-data contract); write it, or point raw_dir at "
                          "the campaign folder (kedro run --params raw_dir=/path/to/campaign).")
    data = {k: v for k, v in as_mapping(data, source).items() if k not in DERIVED_VEHICLE_KEYS}
    unknown = [k for k in data if k not in KNOWN_VEHICLE_KEYS]
    if unknown:
        log.warning("%s: keys not in the contract are kept but unused: %s", source,
                    unknown_keys_message(unknown, KNOWN_VEHICLE_KEYS))
    spec = validate_model(VehicleSpec, dict(data), source)
    if spec.test_mass_kg < spec.mass_kg:
        log.warning("%s: test_mass_kg (%.1f kg) is below the curb mass mass_kg (%.1f kg); "
                    "check the file", source, spec.test_mass_kg, spec.mass_kg)
    for key in ("test_mass_before_kg", "test_mass_after_kg"):
        value = getattr(spec, key)
        if value is not None and abs(value - spec.test_mass_kg) > 0.1 * spec.test_mass_kg:
            log.warning("%s: %s (%.1f kg) differs from test_mass_kg (%.1f kg) by more than 10 %%; "
                        "check the file", source, key, value, spec.test_mass_kg)
    return spec
