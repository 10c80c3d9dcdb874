"""The parameter set of the backward energy simulation (:func:`onroad.simulation.powertrain.simulate`).

:class:`VehicleSetup` holds one complete set: road load (N, v in km/h), masses (kg), wheel
radius (m), gear ratios, the motoring and regen efficiency maps per gear with their loss models
for the region outside the maps' coverage, motor limits (N m, 1/min), gearbox mesh efficiency and
drag torque (N m), rotor inertia (kg m²), auxiliary and standby power (W), the efficiency floor
and the regenerative-braking switch and limits (:class:`RegenSettings`). Building a set checks
that it can be simulated (:class:`SimulationSetupError` otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.physics.road_load import RoadLoad
from onroad.simulation.blending import RegenBlend
from onroad.simulation.loss_model import LossModel
from onroad.simulation.map_fallback import FALLBACKS
from onroad.simulation.shift import ShiftStrategy


class SimulationSetupError(ValueError):
    """A vehicle parameter set that cannot be simulated (missing map for a gear, bad value)."""


@dataclass(frozen=True)
class RegenSettings:
    """Regenerative braking switch and limits.

    Attributes:
        enabled: False reproduces the seed (positive torque only, braking costs nothing).
        max_torque_nm: largest regenerative motor torque (magnitude), N m; None = the motor's
            maximum torque.
        max_power_w: largest regenerative mechanical power at the motor (magnitude), W.
        min_speed_kmh: below this vehicle speed only the friction brakes act, km/h (only
            without a ``blend``, which holds the low-speed fade itself).
        blend: the regenerated share of the braking demand vs deceleration and speed
            (:class:`onroad.simulation.blending.RegenBlend`, estimated from the campaign);
            None = every braking torque is regenerated within the limits.
    """

    enabled: bool = False
    max_torque_nm: float | None = None
    max_power_w: float = float("inf")
    min_speed_kmh: float = 0.0
    blend: RegenBlend | None = None


@dataclass(frozen=True)
class VehicleSetup:
    """One complete parameter set for the simulation.

    Attributes:
        name: parameter-set name (``reference``, ``estimated``, ...).
        road_load: F_drag(v) model (km/h based).
        mass_kg: test mass, kg. rotating_mass_kg: equivalent rotating mass, kg.
        wheel_radius_m: dynamic rolling radius, m.
        gear_ratios: overall motor-to-wheel ratio per gear (index 0 = gear 1).
        motoring_maps: efficiency lookup per gear for positive torque.
        regen_maps: efficiency lookup per gear for negative torque (None where absent).
        shift_strategy: None for a single-speed drivetrain.
        max_motor_torque_nm, max_motor_speed_rpm: motor limits (counted, and speed forces
            an upshift).
        gearbox_efficiency: mesh efficiency of gearbox + final drive on the transmitted torque
            (1.0: the seed; the maps of eq. 2.13 hold the motor and inverter, not the gearbox).
        gearbox_drag_nm, gearbox_drag_nm_per_krpm, gearbox_drag_nm_per_krpm2: gearbox drag
            torque at the motor side, ``drag_nm + drag_nm_per_krpm * n + drag_nm_per_krpm2 *
            n^2`` N m with ``n = rpm / 1000``, in gear only (0: the seed).
        torque_gain: logged motor torque per true motor torque (a torque-signal gain the
            replay's drivetrain-loss fit finds; the maps relate the battery to the *logged*
            torque), applied on top of the mesh efficiency; 1.0 = the seed.
        rotor_inertia_kgm2: motor rotor inertia, adds ``J * j_g * a / r`` motor torque in gear
            (0: the seed, where the rotating-mass allowance covers it).
        aux_power_w: constant auxiliary power, W (a replay passes the measured one instead).
        idle_power_w: drivetrain standby power (inverter, motor control) drawn while the motor
            delivers no torque (standstill, neutral, friction-only braking), W. The maps of
            equation 2.13 already hold it wherever the torque is not zero; 0 = the seed.
        min_efficiency: efficiency floor, 0..1.
        outside_map_fallback: ``loss_model`` (default), ``constant_loss`` or ``nearest``: see
            :mod:`onroad.simulation.map_fallback`.
        motoring_loss_models, regen_loss_models: per gear the loss model fitted to the map's
            covered nodes (:mod:`onroad.simulation.loss_model`), used outside the map with
            ``loss_model``; empty or None for a gear: ``constant_loss`` there.
        loss_model_residual: ``nearest`` (the model's residual at the nearest covered node is
            added, continuous at the coverage's edge) or ``none``.
        regen: regenerative braking switch and limits.
        notes: assumptions taken while building the set (reported with the results).
    """

    name: str
    road_load: RoadLoad
    mass_kg: float
    rotating_mass_kg: float
    wheel_radius_m: float
    gear_ratios: tuple[float, ...]
    motoring_maps: tuple[EfficiencyLookup, ...]
    regen_maps: tuple[EfficiencyLookup | None, ...]
    shift_strategy: ShiftStrategy | None
    max_motor_torque_nm: float = float("inf")
    max_motor_speed_rpm: float = float("inf")
    gearbox_efficiency: float = 1.0
    gearbox_drag_nm: float = 0.0
    gearbox_drag_nm_per_krpm: float = 0.0
    gearbox_drag_nm_per_krpm2: float = 0.0
    torque_gain: float = 1.0
    rotor_inertia_kgm2: float = 0.0
    aux_power_w: float = 0.0
    idle_power_w: float = 0.0
    min_efficiency: float = 0.05
    outside_map_fallback: str = "loss_model"
    motoring_loss_models: tuple[LossModel | None, ...] = ()
    regen_loss_models: tuple[LossModel | None, ...] = ()
    loss_model_residual: str = "nearest"
    regen: RegenSettings = field(default_factory=RegenSettings)
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.gear_ratios)
        if n < 1:
            raise SimulationSetupError(f"parameter set {self.name!r}: no gear ratios given")
        if len(self.motoring_maps) != n:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: {n} gears but {len(self.motoring_maps)} motoring "
                "efficiency maps; one map per gear is needed"
            )
        if self.regen.enabled and any(m is None for m in self.regen_maps[:n]):
            raise SimulationSetupError(
                f"parameter set {self.name!r}: regeneration is on but a gear has no regen map"
            )
        if not 0.0 < self.gearbox_efficiency <= 1.0 or not 0.0 < self.min_efficiency <= 1.0:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: gearbox_efficiency and min_efficiency must be "
                f"in (0, 1], got {self.gearbox_efficiency}, {self.min_efficiency}"
            )
        if not 0.5 <= self.torque_gain <= 1.5:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: torque_gain must be within 0.5..1.5, got "
                f"{self.torque_gain}")
        if self.wheel_radius_m <= 0 or self.mass_kg <= 0:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: wheel_radius_m and mass_kg must be positive"
            )
        if self.outside_map_fallback not in FALLBACKS:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: outside_map_fallback must be one of {FALLBACKS}, "
                f"got {self.outside_map_fallback!r}"
            )
        if n > 1 and self.shift_strategy is None:
            raise SimulationSetupError(
                f"parameter set {self.name!r}: {n} gears need a shift strategy"
            )

    @property
    def n_gears(self) -> int:
        return len(self.gear_ratios)
