"""Electrical power at the battery terminals for motor operating points: step 5 of the backward
simulation (:mod:`onroad.simulation.powertrain`), also used by the replay on the logged motor
torque and speed.

Positive torque goes through the gear's motoring efficiency map (``P_elec = P_mech / eta``,
equation 3.19), negative torque through its regen map (``P_elec = P_mech * eta``, regeneration
on only); outside a map's covered cells the parameter set's fallback applies
(:mod:`onroad.simulation.map_fallback`). Efficiencies are floored at ``min_efficiency``; the
drivetrain standby power (W) is drawn where no map is used and floors the motoring power.
Powers in W, motor speed in 1/min, torque in N m.
"""

from __future__ import annotations

import numpy as np

from onroad.physics.units import rpm_to_radps
from onroad.simulation.map_fallback import constant_loss_power_w, loss_model_power_w
from onroad.simulation.vehicle_setup import VehicleSetup


def electrical_power_w(
    setup: VehicleSetup, gear_index: np.ndarray, motor_speed_rpm: np.ndarray, torque_nm: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Electrical power at the battery terminals for motor operating points, W (without aux).

    Positive torque goes through the motoring map of the gear (``P_mech / eta``, equation
    3.19), negative torque through its regen map (``P_mech * eta``; only when regeneration is
    on, else it costs and returns nothing); outside a map's covered cells the fallback
    ``setup.outside_map_fallback`` applies (:mod:`onroad.simulation.map_fallback`). Where no map
    is used (zero torque, or braking without regeneration) the drivetrain draws
    ``setup.idle_power_w``, which is also the floor of the motoring power. Returns
    ``(power_w, eta, outside_map, floored)``; ``eta`` (the effective efficiency) is NaN where
    no map was used.
    """
    n = torque_nm.size
    omega = rpm_to_radps(motor_speed_rpm)
    p_mech = torque_nm * omega
    eta = np.full(n, np.nan)
    loss = np.full(n, np.nan)  # constant-loss fallback where it applies
    outside = np.zeros(n, dtype=bool)
    pos = p_mech > 0.0
    neg = (p_mech < 0.0) & setup.regen.enabled
    for g in range(setup.n_gears):
        in_g = gear_index == g
        for sel, maps, models, regen in (
                (pos & in_g, setup.motoring_maps, setup.motoring_loss_models, False),
                (neg & in_g, setup.regen_maps, setup.regen_loss_models, True)):
            if not sel.any():
                continue
            e, o = maps[g].efficiency(motor_speed_rpm[sel], torque_nm[sel])
            eta[sel], outside[sel] = e, o
            model = models[g] if g < len(models) else None
            if setup.outside_map_fallback == "loss_model" and model is not None and o.any():
                idx = np.flatnonzero(sel)[o]
                loss[idx] = loss_model_power_w(maps[g], model, motor_speed_rpm[idx],
                                               torque_nm[idx], regen, setup.loss_model_residual)
            elif setup.outside_map_fallback != "nearest" and o.any():
                idx = np.flatnonzero(sel)[o]
                p_loss, below = constant_loss_power_w(
                    maps[g], motor_speed_rpm[idx], torque_nm[idx], regen
                )
                loss[idx[below]] = p_loss[below]
    floored = np.isfinite(eta) & (eta < setup.min_efficiency)
    eta = np.where(floored, setup.min_efficiency, eta)
    with np.errstate(divide="ignore", invalid="ignore"):
        const = np.isfinite(loss)
        p_elec = np.where(pos, p_mech / eta, 0.0)
        p_elec = np.where(neg, p_mech * eta, p_elec)
        p_elec = np.where(const, p_mech + np.nan_to_num(loss), p_elec)
        eta = np.where(const & pos, p_mech / p_elec, eta)
        eta = np.where(const & neg, p_elec / p_mech, eta)
    # the standby power is a floor when motoring: a map measured as eq. 2.13 holds it, but its
    # P/eta tends to 0 with the torque while the inverter keeps drawing it
    p_elec = np.where(pos, np.maximum(p_elec, float(setup.idle_power_w)), p_elec)
    p_elec = np.where(pos | neg, p_elec, float(setup.idle_power_w))
    return np.nan_to_num(p_elec), eta, outside, floored
