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


def campaign_power_scale(calibrations: Mapping[Any, Mapping[str, Any]]) -> tuple[float, str]:
    """``(k, note)`` from the map cases' calibration records, keyed ``(gear, direction)``
    (:func:`onroad.pipelines.efficiency_map.calibration.calibration_record`).

    The cases estimate one calibration of the campaign's torque signal (the same unless a case
    overrides ``power_calibration``); the motoring case of the lowest gear is taken, else the
    first applied one. ``k`` = 1 with a note saying so when no case applied a calibration."""
    applied = {key: rec for key, rec in calibrations.items()
               if isinstance(rec, Mapping) and rec.get("applied")
               and float(rec.get("power_scale") or 0.0) > 0.0}
    if not applied:
        return 1.0, ("logged motor torque used as it is: no efficiency-map case applied a power "
                     "calibration")
    motoring = sorted(k for k in applied if str(k[1]) == "motoring")
    key = motoring[0] if motoring else sorted(applied)[0]
    k = float(applied[key]["power_scale"])
    scales = sorted({round(float(r["power_scale"]), 4) for r in applied.values()})
    spread = "" if len(scales) == 1 else (
        f" (the map cases differ: {', '.join(f'{s:.4f}' for s in scales)})")
    return k, (f"logged motor torque divided by the power calibration k = {k:.4f} of map case "
               f"gear{key[0]}_{key[1]}{spread}: on the maps' shaft-torque axis")


def on_shaft_torque_axis(primary: pd.DataFrame, power_scale: float) -> pd.DataFrame:
    """``primary`` with ``motor_torque_nm`` divided by ``power_scale`` (a copy; the table itself
    when ``power_scale`` is 1)."""
    if power_scale == 1.0 or "motor_torque_nm" not in primary.columns:
        return primary
    if not power_scale > 0.0:
        raise ValueError(f"power_scale must be > 0, got {power_scale!r}")
    return primary.assign(motor_torque_nm=primary["motor_torque_nm"] / float(power_scale))
