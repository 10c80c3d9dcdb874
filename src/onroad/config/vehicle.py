"""``vehicle.yml``: the vehicle specification of a campaign (raw-data contract).

Validated into :class:`VehicleSpec`; the ``vehicle`` dataset that every pipeline reads is
:meth:`VehicleSpec.to_dict` (the contract keys plus ``rotating_mass_effective_kg`` and
``n_gears``).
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

    def to_dict(self) -> dict[str, Any]:
        """The ``vehicle`` dataset: contract keys + ``rotating_mass_effective_kg``, ``n_gears``."""
        out = self.model_dump()
        out["gear_ratios"] = [float(g) for g in self.gear_ratios]
        out["rotating_mass_effective_kg"] = self.rotating_mass_effective_kg
        out["n_gears"] = self.n_gears
        return out


KNOWN_VEHICLE_KEYS = tuple(VehicleSpec.model_fields)


def parse_vehicle(data: Any, source: str | Path = "vehicle.yml") -> VehicleSpec:
    """Validate a loaded ``vehicle.yml``; raises :class:`ConfigError` naming file and field.

    Keys that are not part of the contract are kept but logged (with close matches, to catch
    typos such as ``mass_kgs``).
    """
    if data is None:
        raise ConfigError(source, ["the file is missing or empty"], "Every campaign needs "
                          "vehicle.yml (see the raw-data contract); write it, or point raw_dir at "
                          "the campaign folder (kedro run --params raw_dir=/path/to/campaign).")
    data = as_mapping(data, source)
    unknown = [k for k in data if k not in KNOWN_VEHICLE_KEYS and k not in (
        "rotating_mass_effective_kg", "n_gears")]
    if unknown:
        log.warning("%s: keys not in the contract are kept but unused: %s", source,
                    unknown_keys_message(unknown, KNOWN_VEHICLE_KEYS))
    spec = validate_model(VehicleSpec, dict(data), source)
    if spec.test_mass_kg < spec.mass_kg:
        log.warning("%s: test_mass_kg (%.1f kg) is below the curb mass mass_kg (%.1f kg); "
                    "check the file", source, spec.test_mass_kg, spec.mass_kg)
    return spec
