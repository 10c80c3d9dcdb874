"""Driving-cycle energy simulation (seed study section 3.4) and the replay of recorded drives.

Plain numerics; nothing here knows about Kedro. Modules:

* :mod:`~onroad.simulation.cycles`: unit-checked cycle loading and per-interval kinematics;
* :mod:`~onroad.simulation.shift`: gear selection with hysteresis;
* :mod:`~onroad.simulation.powertrain`: traction force -> motor -> efficiency map -> kWh;
* :mod:`~onroad.simulation.map_fallback`: what happens outside a map's covered cells;
* :mod:`~onroad.simulation.parameter_sets`: building parameter sets from pipeline outputs;
* :mod:`~onroad.simulation.replay`: replaying recorded drives against measured battery energy;
* :mod:`~onroad.simulation.drivetrain_loss`: the in-gear drivetrain loss fitted on the campaign.
"""

from onroad.simulation.cycles import Cycle, CycleFileError, cycle_from_frame, interval_kinematics
from onroad.simulation.powertrain import (
    RegenSettings,
    SimulationResult,
    SimulationSetupError,
    VehicleSetup,
    simulate,
)
from onroad.simulation.shift import ShiftStrategy, ShiftStrategyError, select_gears

__all__ = [
    "Cycle",
    "CycleFileError",
    "RegenSettings",
    "ShiftStrategy",
    "ShiftStrategyError",
    "SimulationResult",
    "SimulationSetupError",
    "VehicleSetup",
    "cycle_from_frame",
    "interval_kinematics",
    "select_gears",
    "simulate",
]
