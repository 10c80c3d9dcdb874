"""The logged motor torque on the efficiency maps' torque axis.

The estimated maps are built on the motor-shaft torque the logged torque stands for: the power
calibration of the efficiency-map pipeline (:mod:`onroad.pipelines.efficiency_map.calibration`)
finds ``k`` = logged ``T*w`` / true shaft power (a torque-signal gain of a few per cent is
normal) and divides the logged torque by it before any efficiency is computed. Whatever puts
*logged* torque through those maps, or fits a drivetrain model to it (the replay), has to divide
by the same ``k``; else the gain error of the torque signal reappears one to one in the
electrical power (a 2 % gain: ~1.5 % of a drive's battery energy). The laboratory maps are on
the true shaft torque too, so ``k`` applies whichever maps are used: it is a property of the
logger's torque signal. The lags of the calibration (tens of ms) are not applied here: they do
not change a drive's energy integrals.

Plain numerics: no Kedro, no I/O.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd


def power_scale_of(record: Mapping[str, Any] | None, torque_only: bool = False,
                   speed_scale: float | None = None) -> tuple[float, str]:
    """``(k, note)`` from the campaign's power-calibration record (dataset ``power_calibration``,
    :func:`onroad.pipelines.efficiency_map.campaign_calibration.calibration_record`); ``k`` = 1
    with a note saying why when none was applied.

    ``torque_only``: for a consumer that needs the torque signal's gain alone (the wheel force
    of the constant-speed road load). With a motor speed derived from the vehicle speed, ``k``
    is the torque gain times the wheel-speed bias (and the rolling radius's error): ``k / s``
    with ``speed_scale`` ``s`` (the CAN speed over the GNSS speed,
    :func:`onroad.simulation.speed_scale.estimate_can_speed_scale`) is the torque gain; without
    ``s`` they cannot be split and ``k`` is not used. ``(k / s) * r_true / r`` drops out of
    the wheel force ``T i / r``: it is then the true one whatever the radius in vehicle.yml."""
    rec = dict(record or {})
    k = float(rec.get("power_scale") or 0.0)
    if not rec.get("applied") or not k > 0.0:
        return 1.0, ("logged motor torque used as it is: no power calibration was applied ("
                     + str(rec.get("note") or "no calibration record") + ")")
    if torque_only and str(rec.get("speed_source", "logged")) != "logged":
        if speed_scale is not None and speed_scale > 0.0:
            return k / speed_scale, (
                f"logged motor torque divided by {k / speed_scale:.4f}: the power calibration "
                f"k = {k:.4f} rests on a motor speed derived from the vehicle speed, so it is "
                f"split by the CAN speed's scale {speed_scale:.4f} against the GNSS speed (the "
                "wheel-speed bias) into the torque signal's gain")
        return 1.0, (f"logged motor torque used as it is: the power calibration k = {k:.4f} "
                     "rests on a motor speed derived from the vehicle speed, so it holds the "
                     "wheel-speed bias as well as the torque gain (no GNSS speed splits them)")
    return k, (f"logged motor torque divided by the campaign's power calibration k = {k:.4f} "
               "(logged T*w / shaft power): on the maps' shaft-torque axis")


def on_shaft_torque_axis(primary: pd.DataFrame, power_scale: float) -> pd.DataFrame:
    """``primary`` with ``motor_torque_nm`` divided by ``power_scale`` (a copy; the table itself
    when ``power_scale`` is 1)."""
    if power_scale == 1.0 or "motor_torque_nm" not in primary.columns:
        return primary
    if not power_scale > 0.0:
        raise ValueError(f"power_scale must be > 0, got {power_scale!r}")
    return primary.assign(motor_torque_nm=primary["motor_torque_nm"] / float(power_scale))
