"""What the simulation loop works on: driving instructions (:class:`Phase`) and the loop's view of
the vehicle and the day (:class:`VehicleDyn`), in SI units unless the name says otherwise."""

from __future__ import annotations

from dataclasses import dataclass, field

from onroad.sample.levelling import LevellingRule
from onroad.sample.powertrain import BrakeBlend, DrivetrainModel

SUSPENSION_CODES = {"very_low": 0, "low": 1, "medium": 2, "high": 3}


@dataclass
class Phase:
    """One driving instruction. ``kind``: ``standstill`` (duration_s), ``speed`` (reach
    target_kmh with accel_mps2 / decel_mps2, ends there), ``cruise`` (cruise control at
    target_kmh for duration_s), ``coast`` (neutral until end_kmh; optional ``steer_at_s`` /
    ``brake_at_s`` events: a 5 s steering manoeuvre of peak lateral acceleration
    ``steer_ay_mps2``, a 1.2 s brake tap), ``pedal`` (fixed pedal_pct until an upshift +
    after_shift_s, or end_kmh), ``decel`` (decelerate at decel_mps2, braking if ``brake``,
    until a downshift + after_shift_s or end_kmh), ``turn`` (reverse the road direction at
    standstill). ``label`` names the scenario segment in the truth."""

    kind: str
    label: str = ""
    target_kmh: float = 0.0
    accel_mps2: float = 1.5
    decel_mps2: float = 1.5
    duration_s: float = 0.0
    end_kmh: float = 0.0
    pedal_pct: float = 0.0
    brake: bool = False
    after_shift_s: float = 2.0
    steer_at_s: float | None = None
    steer_ay_mps2: float = 2.5
    brake_at_s: float | None = None
    meta: dict = field(default_factory=dict)


@dataclass
class VehicleDyn:
    """What the loop needs of the vehicle and the day.

    ``road_load`` is the reference road load per level (f0 N, f1 N/(km/h), f2 N/(km/h)^2; the
    driver's feed-forward), ``road_load_day`` the one applied on this drive (rolling part at the
    day's temperature and the actual mass, aerodynamic part at the day's air density);
    ``test_mass_kg`` is the actual mass; ``levelling`` the auto-levelling rule (None: fixed
    levels); ``liftoff_regen_force_n`` the lift-off recuperation of this drive's setting."""

    test_mass_kg: float
    rotating_mass_kg: float
    rotor_inertia_kgm2: float
    wheel_radius_m: float
    gear_ratios: tuple[float, ...]
    road_load: dict[str, tuple[float, float, float]]
    road_load_day: dict[str, tuple[float, float, float]]
    levelling: LevellingRule | None
    wheelbase_m: float
    steering_ratio: float
    cornering_stiffness_n_per_rad: float
    yaw_drag_per_rad2: float
    liftoff_regen_force_n: float
    blend: BrakeBlend
    drivetrain: DrivetrainModel
    ambient_c: float
    shift_min_interval_s: float
    tyre_warmup_f0_excess: float = 0.0
    tyre_warmup_tau_s: float = 600.0
    motor_coupled_in_neutral: bool = False
