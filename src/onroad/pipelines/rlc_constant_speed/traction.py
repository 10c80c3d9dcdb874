"""Constant speed, step 5 ``compute_traction_force`` (transformation): the wheel force from the
logged motor torque (eq. 3.9) with the torque zero, the torque signal's gain, the drivetrain loss
between motor and wheel, the climbing force and the segment's residual inertia removed.

Plain functions over :class:`onroad.rlc.RlcData`; the chain is in :mod:`.nodes`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from onroad.physics.units import KMH_PER_MPS
from onroad.rlc import (
    RlcData,
    RoadLoadParameterError,
    check_survivors,
    funnel_row,
    mass_during_test_kg,
)
from onroad.simulation.shaft_torque import power_scale_of
from onroad.simulation.speed_scale import estimate_can_speed_scale

METHOD = "constant_speed"
"""The method name in results, funnels and errors."""


def _gear_ratio(samples: pd.DataFrame, vehicle: dict) -> np.ndarray:
    ratio = samples["gear_ratio"].to_numpy(float)
    if np.isfinite(ratio).all():
        return ratio
    ratios = np.asarray(vehicle["gear_ratios"], dtype=float)
    gear = samples["gear"].astype("Float64").fillna(1.0 if ratios.size == 1 else np.nan).to_numpy(float)
    idx = np.where(np.isfinite(gear), gear, 0).astype(int) - 1
    from_gear = np.where((idx >= 0) & (idx < ratios.size), ratios[np.clip(idx, 0, ratios.size - 1)], np.nan)
    return np.where(np.isfinite(ratio), ratio, from_gear)


def compute_traction_force(data: RlcData, params: dict, vehicle: dict,
                           power_calibration: dict | None = None) -> RlcData:
    """Resistive force per sample ``road_force_n = F_wheel - F_climb - (m + m_rot) dv/dt``.

    ``F_wheel`` is eq. 3.9, ``M j / r``, with two corrections the seed's method lacks (it names
    them as its main error source, section 5.1.2), both set in conf:

    * ``torque_zero: neutral_median`` subtracts the torque signal's zero offset, the median CAN
      torque of the drive's neutral samples (``none``: no correction);
    * ``gearbox_efficiency`` (0..1, 1 = the seed's lossless transmission): the wheel gets
      ``eta * M j / r`` when driving and ``M j / (r eta)`` when recuperating;
    * ``gearbox_drag_torque_nm`` (>= 0, 0 = seed): the transmission's spin loss (bearings, oil
      churning) as a torque at the motor shaft, lost in either direction: ``- M_drag j / r``.
    * vehicle.yml's ``gearbox_efficiency`` / ``gearbox_drag_nm`` (a lab or supplier value), where
      given, replace the two conf assumptions (:func:`drivetrain_loss_of`).

    * ``torque_gain: calibration`` divides the (zero-corrected) torque by the campaign's power
      calibration ``k`` (dataset ``power_calibration``, the torque signal's gain found from the
      battery power; :func:`onroad.simulation.shaft_torque.power_scale_of`, torque only): a
      gain error of 2 % is 2 % of the force, 13 N at 140 km/h. ``none`` = seed.

    The inertia term only with ``inertia_correction: true`` (dv/dt = the segment's least-squares
    slope of the CAN speed). Samples without a gear ratio are dropped."""
    s = data.samples
    notes = list(data.notes)
    r = float(vehicle["wheel_radius_m"])
    eta, drag, loss_note = drivetrain_loss_of(params, vehicle)
    if not 0.5 < eta <= 1.0:
        raise RoadLoadParameterError(f"compute_traction_force.gearbox_efficiency must be in (0.5, 1], got {eta}")
    zero = str(params.get("torque_zero", "none"))
    if zero not in ("none", "neutral_median"):
        raise RoadLoadParameterError(f"compute_traction_force.torque_zero must be none or neutral_median, got {zero!r}")
    torque = s["motor_torque_nm"].to_numpy(float)
    if zero == "neutral_median":
        offsets = dict(data.extra.get("neutral_torque_nm", {}))
        drives = s["drive"].astype(str)
        missing = sorted(set(drives) - set(offsets))
        if missing and offsets:
            fleet = float(np.median(list(offsets.values())))
            notes.append(f"drives {missing} have no neutral samples: the campaign's median torque "
                         f"zero offset {fleet:+.2f} N m is used for them")
            offsets.update({d: fleet for d in missing})
        elif missing:
            notes.append(f"WARNING no drive has neutral samples: torque zero offset of {missing} "
                         "not corrected")
        torque = torque - drives.map(offsets).fillna(0.0).to_numpy(float)
        used = sorted(set(drives) & set(offsets))
        if used:
            notes.append("torque zero offset (median CAN torque in neutral, N m): "
                         + ", ".join(f"{d} {offsets[d]:+.2f}" for d in used))
    torque, gain_note = torque_on_shaft_axis(torque, params, power_calibration,
                                             _wheel_speed_scale(s, params.get("wheel_speed_scale")))
    notes.append(gain_note)
    if drag < 0:
        raise RoadLoadParameterError(f"compute_traction_force.gearbox_drag_torque_nm must be >= 0, got {drag}")
    if loss_note:
        notes.append(loss_note)
    ratio = _gear_ratio(s, vehicle)
    shaft = torque * ratio / r
    trac = np.where(shaft >= 0, shaft * eta, shaft / eta) - drag * ratio / r
    force = trac - s["climb_force_n"].to_numpy(float)
    if bool(params.get("inertia_correction", True)):
        mass = mass_during_test_kg(vehicle) + float(vehicle["rotating_mass_effective_kg"])
        t = s["time_s"] - s.groupby("segment")["time_s"].transform("mean")
        v = s["speed_can_kmh"] / KMH_PER_MPS
        vc = v - v.groupby(s["segment"]).transform("mean")
        slope = (t * vc).groupby(s["segment"]).transform("sum") / (t * t).groupby(s["segment"]).transform("sum")
        force = force - mass * slope.fillna(0.0).to_numpy(float)
    out = s.assign(traction_force_n=trac, road_force_n=force)
    out = out.loc[np.isfinite(force)].reset_index(drop=True)
    row = funnel_row(out, "compute_traction_force", "transformation", data.sample_rate_hz,
                     f"samples with a known gear ratio; gearbox efficiency {eta:g}, drag "
                     f"{drag:g} N m, torque zero {zero}")
    funnel = (*data.funnel, row)
    check_survivors(data.case, METHOD, funnel)
    return replace(data, samples=out, funnel=funnel, notes=tuple(dict.fromkeys(notes)))


def drivetrain_loss_of(params: dict, vehicle: dict) -> tuple[float, float, str]:
    """The mesh efficiency (-), the drag torque at the motor (N m) and the note saying where they
    come from: each from vehicle.yml (``gearbox_efficiency``, ``gearbox_drag_nm``) where given,
    else the conf's ASSUMED ``gearbox_efficiency`` / ``gearbox_drag_torque_nm``. The note is ""
    for the seed's lossless transmission (1 and 0 from conf)."""
    given = {k: vehicle.get(k) for k in ("gearbox_efficiency", "gearbox_drag_nm")}
    eta = float(params.get("gearbox_efficiency", 1.0) if given["gearbox_efficiency"] is None
                else given["gearbox_efficiency"])
    drag = float(params.get("gearbox_drag_torque_nm", 0.0) if given["gearbox_drag_nm"] is None
                 else given["gearbox_drag_nm"])
    values = f"gearbox_efficiency {eta:g}, gearbox drag {drag:g} N m at the motor"
    from_vehicle = [k for k, v in given.items() if v is not None]
    if len(from_vehicle) == len(given):
        return eta, drag, f"drivetrain loss from vehicle.yml: {values}"
    if eta == 1.0 and drag == 0.0 and not from_vehicle:
        return eta, drag, ""
    which = f"; {', '.join(from_vehicle)} from vehicle.yml" if from_vehicle else ""
    return eta, drag, ("rests on an ASSUMED drivetrain loss (conf, not estimated from the "
                       f"campaign{which}): {values}")


def _wheel_speed_scale(samples, settings: dict | None) -> float | None:
    """The CAN speed over the GNSS speed on the case's samples (the wheel-speed bias), or None
    without enough GNSS speed (:func:`onroad.simulation.speed_scale.estimate_can_speed_scale`
    with ``compute_traction_force.wheel_speed_scale``: min_speed_kmh, min_samples,
    max_deviation)."""
    if "speed_gnss_kmh" not in samples or "speed_can_kmh" not in samples:
        return None
    frame = samples[["speed_can_kmh", "speed_gnss_kmh"]].rename(
        columns={"speed_can_kmh": "vehicle_speed_kmh"})
    return estimate_can_speed_scale(frame, {**dict(settings or {}), "method": "gnss"})[0]


def torque_on_shaft_axis(torque: np.ndarray, params: dict, power_calibration: dict | None,
                         speed_scale: float | None = None) -> tuple[np.ndarray, str]:
    """The torque (N m) divided by the torque signal's gain where ``torque_gain: calibration``
    and the campaign's calibration gives one (split from the wheel-speed bias by
    ``speed_scale`` where the calibration's motor speed is derived from the vehicle speed); the
    note saying what was done."""
    how = str(params.get("torque_gain", "none"))
    if how not in ("none", "calibration"):
        raise RoadLoadParameterError(
            f"compute_traction_force.torque_gain must be none or calibration, got {how!r}")
    if how == "none":
        return torque, "torque signal gain not corrected (torque_gain: none)"
    k, note = power_scale_of(power_calibration, torque_only=True, speed_scale=speed_scale)
    return torque / k, note
