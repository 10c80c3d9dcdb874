"""Driving-cycle energy simulation (seed study section 3.4) and the replay of recorded drives.

Plain numerics; nothing here knows about Kedro. Modules:

* :mod:`~onroad.simulation.cycles`: unit-checked cycle loading and per-interval kinematics;
* :mod:`~onroad.simulation.shift`: gear selection with hysteresis;
* :mod:`~onroad.simulation.vehicle_setup`: the parameter set a simulation runs with;
* :mod:`~onroad.simulation.powertrain`: traction force -> motor -> efficiency map -> kWh;
* :mod:`~onroad.simulation.electrical_power`: battery power of motor operating points (maps);
* :mod:`~onroad.simulation.map_fallback`: what happens outside a map's covered cells;
* :mod:`~onroad.simulation.parameter_sets`: building parameter sets from pipeline outputs;
* :mod:`~onroad.simulation.replay_intervals`: a recorded drive's valid intervals and signals;
* :mod:`~onroad.simulation.replay`: replaying recorded drives against measured battery energy;
* :mod:`~onroad.simulation.drivetrain_loss`: the in-gear drivetrain loss fitted on the campaign.
"""

from onroad.simulation.cycles import Cycle, CycleFileError, cycle_from_frame, interval_kinematics
from onroad.simulation.powertrain import SimulationResult, simulate
from onroad.simulation.shift import ShiftStrategy, ShiftStrategyError, select_gears
from onroad.simulation.vehicle_setup import RegenSettings, SimulationSetupError, VehicleSetup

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
