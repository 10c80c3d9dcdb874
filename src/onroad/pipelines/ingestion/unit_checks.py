"""Unit checks of one drive: its logged signals against each other (no Kedro, no I/O).

A signal map or a columns.yml that misses a scale is this field's classic bug: a CAN speed in
mph read as km/h, a GNSS speed in knots or m/s, a motor speed in rad/s read as 1/min, a battery
current of the wrong sign. Nothing downstream can tell: every estimator runs and returns numbers
1.6 or 3.6 times off (a half-scale taycan campaign, seed 114, with its CAN speed in mph: replay
28 %, upshift line 31 km/h off, no warning). Three signals measure the vehicle's speed, the
acceleration fixes the signs of torque and battery power, and the air has a range, so each drive
is checked:

- ``speed_vs_motor``: the CAN speed over the speed from the logged motor speed, the gear ratio in
  use and vehicle.yml's wheel radius (a drive whose motor speed is derived from its speed is not
  checked);
- ``speed_vs_gnss``: the CAN speed over the GNSS speed (drives with an IMU/GNSS export);
- ``torque_sign`` / ``battery_power``: while the car speeds up hard the motor torque and the
  battery power are positive (the raw-data contract's signs: torque positive when driving,
  current positive when discharging); and the battery power net of the logged auxiliaries over
  the mechanical power while the motor drives hard is ~1.05-1.3 (the drive unit's losses).
- ``aux_power``: the logged auxiliary power's drive median within an EV's range (a kW signal
  read as W is 1000 times too small);
- ``ambient_temperature`` / ``ambient_pressure``: a logged value's drive median within the
  air's range (-60..60 deg C, 50..120 kPa; kelvin, hPa, Pa and bar are named).

Each ratio is the median over the qualifying samples. Its verdict: ``ok``; ``inconsistent``
(farther from 1 than ``consistent_within`` but no unit factor: a wheel radius or ratio in
vehicle.yml, a scale; reported, the drive is kept as it is); or the mix-up by name, which removes
what it invalidates: a CAN speed in another unit leaves the drive out (every step rests on it); a
GNSS speed, motor speed, torque, battery current or ambient signal in another unit or sign
becomes "not logged" for the drive (it and the columns derived from it are NaN), and the drive is
partial.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from onroad.config.drives import (
    AIR_PRESSURE_RANGE_KPA,
    AIR_TEMPERATURE_RANGE_C,
    air_pressure_hint,
    air_temperature_hint,
)
from onroad.config.ingestion import UnitCheckParams
from onroad.physics.units import KMH_PER_KNOT, KMH_PER_MPH, KMH_PER_MPS, RPM_PER_RADPS

CAN_SPEED_UNITS: dict[str, float] = {"mph": KMH_PER_MPH, "m/s": KMH_PER_MPS}
"""Speed units a DBC or a logger export gives instead of km/h: km/h per unit."""
GNSS_SPEED_UNITS: dict[str, float] = {**CAN_SPEED_UNITS, "knots": KMH_PER_KNOT}
"""... and a GNSS receiver (NMEA's speed over ground is in knots)."""
MAPS = "can/signal_map.yml (decoded/columns.yml for a decoded table)"
NOT_LOGGED = "not_logged"
"""Verdict of a check whose signal the drive does not log (never takes a carried-over finding,
unlike ``not_checked``: logged, but too few qualifying samples)."""
IDLE = ("not_checked", NOT_LOGGED)
"""Verdicts of a check that did not run."""
WHOLE_DRIVE = "*"
"""``CheckResult.remove`` entry: the finding leaves the whole drive out."""
REFERENCES = {"speed_vs_motor": "the speed from engine_rpm, the gear ratio and wheel_radius_m",
              "speed_vs_gnss": "the GNSS speed"}
"""What each speed check divides the CAN speed by."""
MOTOR_COLUMNS = ("motor_speed_rpm", "motor_speed_radps", "mechanical_power_w")
BATTERY_COLUMNS = ("battery_current_a", "battery_power_w")
TORQUE_COLUMNS = ("motor_torque_nm", "mechanical_power_w")
AMBIENT_CHECKS = {
    "ambient_temperature": ("ambient_temperature_c", "deg C", AIR_TEMPERATURE_RANGE_C,
                            air_temperature_hint),
    "ambient_pressure": ("ambient_pressure_kpa", "kPa", AIR_PRESSURE_RANGE_KPA, air_pressure_hint),
}
"""Logged ambient signal -> (primary column, unit, the air's range, the hint of its unit)."""


@dataclass(frozen=True)
class CheckResult:
    """One check of one drive.

    Attributes:
        check: ``speed_vs_motor`` | ``speed_vs_gnss`` | ``torque_sign`` | ``battery_power`` |
            ``aux_power`` | ``ambient_temperature`` | ``ambient_pressure``.
        value: the median ratio, - (``torque_sign``: the median torque, N m; ``aux_power`` and
            the ambient checks: the drive's median, W, deg C or kPa; NaN when not checked).
        n_samples: qualifying 10 Hz samples.
        verdict: ``not_logged`` | ``not_checked`` | ``ok`` | ``inconsistent`` | the mix-up found
            (``vehicle_speed in mph``, ``speed_gnss in knots``, ``engine_rpm in rad/s``,
            ``rear_motor_torque sign inverted``, ``hv_battery_current sign inverted``,
            ``ambient_pressure out of range``).
        remove: primary columns the finding invalidates (:data:`WHOLE_DRIVE`: the drive).
        problem: the sentence for the ingestion report and the log ('' when nothing to say).
    """

    check: str
    value: float
    n_samples: int
    verdict: str
    remove: tuple[str, ...] = ()
    problem: str = ""


def median_ratio(numerator: np.ndarray, denominator: np.ndarray, qualifies: np.ndarray,
                 min_samples: int) -> tuple[float, int]:
    """(median of numerator / denominator over the qualifying finite samples with a positive
    denominator or NaN when fewer than ``min_samples``, the number of those samples)."""
    num, den = np.asarray(numerator, dtype=float), np.asarray(denominator, dtype=float)
    with np.errstate(invalid="ignore"):
        sel = np.asarray(qualifies, dtype=bool) & np.isfinite(num) & np.isfinite(den) & (den > 0)
    n = int(sel.sum())
    return (float(np.median(num[sel] / den[sel])) if n >= min_samples else np.nan), n


def matching_unit(ratio: float, factors: Mapping[str, float], within: float) -> str | None:
    """The unit whose factor ``ratio`` is within ``within`` (relative) of, or None."""
    if not np.isfinite(ratio) or ratio <= 0:
        return None
    for unit, factor in factors.items():
        if abs(np.log(ratio / factor)) <= np.log1p(within):
            return unit
    return None


def _consistent(ratio: float, p: UnitCheckParams) -> bool:
    return abs(ratio - 1.0) <= p.consistent_within


def _can_speed_mixup(drive: str, check: str, ratio: float, n: int, unit: str,
                     reference: str, also: str = "") -> CheckResult:
    """The CAN speed in ``unit``: the drive is left out (``also``: the other check's ratio)."""
    factor = CAN_SPEED_UNITS[unit]
    return CheckResult(check, ratio, n, f"vehicle_speed in {unit}", (WHOLE_DRIVE,), (
        f"drive {drive}: vehicle_speed reads {ratio:.3f} x {reference} (median of {n} "
        f"samples{also}), as a speed in {unit} read as km/h does (x {1.0 / factor:.3f}); the "
        f"drive is left out. Set `scale: {factor}` for vehicle_speed in {MAPS}, or correct "
        "the DBC signal's factor, and run again."))


def _speed_ratio(drive: str, check: str, frame: pd.DataFrame, v_ref_kmh: np.ndarray,
                 p: UnitCheckParams) -> tuple[CheckResult | None, float, int]:
    """What both speed checks share: the median of the CAN speed over ``v_ref_kmh`` (samples
    where either is above ``min_speed_kmh``), and the result when that is not checked,
    consistent or a CAN speed in mph or m/s (ratio 1/factor); else None (the caller goes on)."""
    if not np.isfinite(v_ref_kmh).any():
        return CheckResult(check, np.nan, 0, NOT_LOGGED), np.nan, 0
    v_can = frame["vehicle_speed_kmh"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        qualifies = (np.fmax(v_can, v_ref_kmh) > p.min_speed_kmh) & (v_can > 0)
    ratio, n = median_ratio(v_can, v_ref_kmh, qualifies, p.min_samples)
    if not np.isfinite(ratio):
        return CheckResult(check, ratio, n, "not_checked"), ratio, n
    if _consistent(ratio, p):
        return CheckResult(check, ratio, n, "ok"), ratio, n
    unit = matching_unit(ratio, {u: 1.0 / f for u, f in CAN_SPEED_UNITS.items()}, p.mixup_within)
    if unit:
        return _can_speed_mixup(drive, check, ratio, n, unit, REFERENCES[check]), ratio, n
    return None, ratio, n


def check_speed_vs_motor(drive: str, frame: pd.DataFrame, wheel_radius_m: float,
                         p: UnitCheckParams) -> CheckResult:
    """The CAN speed against the speed from the logged motor speed, the gear ratio in use and
    the wheel radius (km/h). Mix-ups: the CAN speed in mph or m/s (ratio 1/factor), the
    motor speed in rad/s read as 1/min (ratio 9.55)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        v_motor = (frame["motor_speed_radps"].to_numpy(dtype=float)
                   / frame["gear_ratio"].to_numpy(dtype=float) * wheel_radius_m * KMH_PER_MPS)
    done, ratio, n = _speed_ratio(drive, "speed_vs_motor", frame, v_motor, p)
    if done is not None:
        return done
    reference = REFERENCES["speed_vs_motor"]
    if matching_unit(ratio, {"rad/s": RPM_PER_RADPS}, p.mixup_within):
        return CheckResult("speed_vs_motor", ratio, n, "engine_rpm in rad/s", MOTOR_COLUMNS, (
            f"drive {drive}: vehicle_speed reads {ratio:.2f} x {reference}, as a motor speed "
            f"in rad/s read as 1/min does (x {RPM_PER_RADPS:.2f}); the motor speed and the "
            f"mechanical power are left out of the drive. Set `scale: {RPM_PER_RADPS:.4f}` for "
            f"engine_rpm in {MAPS} and run again."))
    return CheckResult("speed_vs_motor", ratio, n, "inconsistent", (), (
        f"drive {drive}: vehicle_speed reads {ratio:.3f} x {reference} (median of {n} "
        "samples, expected within "
        f"{p.consistent_within:.0%} of 1); no unit mix-up explains it. Check wheel_radius_m and "
        f"gear_ratios in vehicle.yml and the scales of vehicle_speed and engine_rpm in {MAPS}; "
        "the drive is used as logged."))


def check_speed_vs_gnss(drive: str, frame: pd.DataFrame, p: UnitCheckParams) -> CheckResult:
    """The CAN speed against the GNSS speed (both km/h). Mix-ups: the CAN speed in another
    unit (ratio 1/factor) or the GNSS speed in another unit (ratio = factor: knots are NMEA's)."""
    done, ratio, n = _speed_ratio(drive, "speed_vs_gnss", frame,
                                  frame["speed_gnss_kmh"].to_numpy(dtype=float), p)
    if done is not None:
        return done
    unit = matching_unit(ratio, GNSS_SPEED_UNITS, p.mixup_within)
    if unit:
        return CheckResult("speed_vs_gnss", ratio, n, f"speed_gnss in {unit}",
                           ("speed_gnss_kmh",), (
            f"drive {drive}: the GNSS speed reads 1/{ratio:.3f} x vehicle_speed, as a GNSS speed "
            f"in {unit} read as km/h does; it is left out of the drive (the clock alignment "
            "used only its shape). Convert the export's speed to km/h "
            f"(x {GNSS_SPEED_UNITS[unit]}) and run again."))
    return CheckResult("speed_vs_gnss", ratio, n, "inconsistent", (), (
        f"drive {drive}: vehicle_speed reads {ratio:.3f} x the GNSS speed (median of {n} "
        f"samples, expected within {p.consistent_within:.0%} of 1); no unit mix-up explains it. "
        f"Check the scale of vehicle_speed in {MAPS} and the GNSS export's unit; the drive is "
        "used as logged."))


def _speeding_up(frame: pd.DataFrame, p: UnitCheckParams) -> np.ndarray:
    """Samples where the car speeds up by more than ``min_acceleration_mps2`` above
    ``min_speed_kmh``: the motor drives and the battery discharges there, whatever the
    auxiliaries draw (heating only adds to the discharge)."""
    a = frame["acceleration_mps2"].to_numpy(dtype=float)
    v = frame["vehicle_speed_kmh"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        return (a > p.min_acceleration_mps2) & (v > p.min_speed_kmh)


def _median_while_speeding_up(frame: pd.DataFrame, col: str, p: UnitCheckParams
                              ) -> tuple[float, int]:
    values = frame[col].to_numpy(dtype=float)
    sel = _speeding_up(frame, p) & np.isfinite(values)
    n = int(sel.sum())
    return (float(np.median(values[sel])) if n >= p.min_samples else np.nan), n


def check_torque_sign(drive: str, frame: pd.DataFrame, p: UnitCheckParams) -> CheckResult:
    """The motor torque while the car speeds up, N m (median): negative = its sign is inverted
    (the raw-data contract's torque is positive when driving)."""
    if not np.isfinite(frame["motor_torque_nm"].to_numpy(dtype=float)).any():
        return CheckResult("torque_sign", np.nan, 0, NOT_LOGGED)
    median, n = _median_while_speeding_up(frame, "motor_torque_nm", p)
    if not np.isfinite(median):
        return CheckResult("torque_sign", median, n, "not_checked")
    if median >= 0.0:
        return CheckResult("torque_sign", median, n, "ok")
    return CheckResult("torque_sign", median, n, "rear_motor_torque sign inverted",
                       TORQUE_COLUMNS, (
        f"drive {drive}: the motor torque is negative while the car speeds up (median "
        f"{median:.0f} N m over {n} samples above {p.min_acceleration_mps2:g} m/s^2): its sign "
        "is inverted (the raw-data contract's torque is positive when driving). The motor torque "
        "and the mechanical power are left out of the drive. Invert the scale of "
        f"rear_motor_torque in {MAPS} (`scale: -1`, or no scale where it is -1) and run again."))


def check_battery_power(drive: str, frame: pd.DataFrame, p: UnitCheckParams,
                        mechanical_power_ok: bool = True,
                        motor_speed_derived: bool = False) -> CheckResult:
    """The battery power's sign while the car speeds up (negative = the battery current's sign
    is inverted: the raw-data contract's current is positive when discharging), then, with a
    trusted ``mechanical_power_ok``, its size: the median of the battery power net of the logged
    auxiliaries over the mechanical power while the motor drives with more than
    ``min_traction_power_w`` (the drive unit's input over its output, ~1.05-1.3), outside
    ``power_ratio_range`` a scale to check (value: that ratio, -). ``motor_speed_derived``: the
    motor speed comes from the vehicle speed, so a speed in mph shows here (x 1.6)."""
    if not np.isfinite(frame["battery_power_w"].to_numpy(dtype=float)).any():
        return CheckResult("battery_power", np.nan, 0, NOT_LOGGED)
    median_w, n_up = _median_while_speeding_up(frame, "battery_power_w", p)
    if np.isfinite(median_w) and median_w < 0.0:
        return CheckResult("battery_power", np.nan, n_up, "hv_battery_current sign inverted",
                           BATTERY_COLUMNS, (
            f"drive {drive}: the battery power is negative while the car speeds up (median "
            f"{median_w / 1000:.1f} kW over {n_up} samples above {p.min_acceleration_mps2:g} "
            "m/s^2): the battery current's sign is inverted (the raw-data contract's current is "
            "positive when discharging). The battery current and power are left out of the "
            f"drive. Invert the scale of hv_battery_current in {MAPS} (`scale: -1`, or no scale "
            "where it is -1) and run again."))
    mech = frame["mechanical_power_w"].to_numpy(dtype=float)
    batt = frame["battery_power_w"].to_numpy(dtype=float)
    aux = frame["aux_power_w"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore"):
        qualifies = mech > p.min_traction_power_w
    ratio, n = median_ratio(np.where(np.isfinite(aux), batt - aux, batt), mech, qualifies,
                            p.min_samples)
    if not mechanical_power_ok or not np.isfinite(ratio):
        return CheckResult("battery_power", np.nan, n_up,
                           "ok" if np.isfinite(median_w) else "not_checked")
    lo, hi = p.power_ratio_range
    if lo <= ratio <= hi:
        return CheckResult("battery_power", ratio, n, "ok")
    mph = (" The motor speed is derived from vehicle_speed on this drive, so a vehicle_speed in "
           f"mph read as km/h would show as this ratio {KMH_PER_MPH:g} times too high."
           if motor_speed_derived else "")
    return CheckResult("battery_power", ratio, n, "inconsistent", (), (
        f"drive {drive}: the battery power less the logged auxiliaries is {ratio:.2f} x the "
        f"mechanical power while the motor drives above {p.min_traction_power_w / 1000:g} kW "
        f"(median of {n} samples; a drive unit gives {lo:g}-{hi:g}).{mph} Check the scales and "
        "signs of vehicle_speed, hv_battery_current, hv_battery_voltage, rear_motor_torque and "
        f"engine_rpm in {MAPS}; the drive is used as logged."))


def check_ambient(drive: str, frame: pd.DataFrame, filled: list[str]) -> list[CheckResult]:
    """The logged ambient temperature and pressure against the air's range (drives.yml's values,
    ``filled``, are checked where they are read): a drive median outside it (kelvin, hPa, Pa,
    bar) removes the signal from the drive, and drives.yml's value fills it where given."""
    out = []
    for name, (col, unit, (lo, hi), hint) in AMBIENT_CHECKS.items():
        if name in filled or col not in frame:
            continue
        values = frame[col].to_numpy(dtype=float)
        n = int(np.isfinite(values).sum())
        if n == 0:
            continue
        median = float(np.nanmedian(values))
        if lo <= median <= hi:
            out.append(CheckResult(name, median, n, "ok"))
            continue
        out.append(CheckResult(name, median, n, f"{name} out of range", (col,), (
            f"drive {drive}: the logged {name} reads {median:g} {unit} (median of {n} "
            f"samples), outside the air's {lo:g} to {hi:g} {unit}{hint(median)}; it is left out "
            f"of the drive (drives.yml's value fills it where given). Set its scale in {MAPS} "
            "and run again.")))
    return out


def check_auxiliary_power(drive: str, frame: pd.DataFrame, p: UnitCheckParams) -> CheckResult:
    """The logged auxiliary (DC/DC, heating, air-conditioning) power against
    ``aux_power_range_w`` (value: the drive median, W). An EV's HV auxiliaries draw a few
    hundred W to several kW, so a signal that is positive but never reaches the range's low end
    (95th percentile) is a kW signal read as W, and a median above its high end a W signal
    scaled as kW. A channel that is mostly 0 (heating and air-conditioning only, on a mild day)
    is fine."""
    values = frame["aux_power_w"].to_numpy(dtype=float)
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return CheckResult("aux_power", np.nan, 0, NOT_LOGGED)
    if finite.size < p.min_samples:
        return CheckResult("aux_power", np.nan, int(finite.size), "not_checked")
    n, median, p95 = int(finite.size), float(np.median(finite)), float(np.quantile(finite, 0.95))
    lo, hi = p.aux_power_range_w
    if median > hi:
        unit, fix = "W scaled as kW", "remove the `scale: 1000` of dcdc_power_hv"
    elif median > 0.0 and p95 < lo:
        unit, fix = "kW read as W", "set `scale: 1000` for dcdc_power_hv"
    else:
        return CheckResult("aux_power", median, n, "ok")
    return CheckResult("aux_power", median, n, f"dcdc_power_hv {unit}", ("aux_power_w",), (
        f"drive {drive}: the logged auxiliary power reads a median {median:g} W (95th "
        f"percentile {p95:g} W) over {n} samples, where an EV's draws {lo:g}-{hi:g} W, as a "
        f"power in {unit} does; it is left out of the drive (the replay then estimates the "
        f"standby power). {fix[0].upper()}{fix[1:]} in {MAPS} and run again."))


def check_drive(drive: str, frame: pd.DataFrame, wheel_radius_m: float, motor_speed_logged: bool,
                p: UnitCheckParams, filled: list[str] | None = None) -> list[CheckResult]:
    """Every check of one drive (primary columns), in order. A CAN-speed mix-up needs every
    speed check that ran to name the same unit; where one calls the CAN speed fine the other's
    finding is only ``inconsistent`` (its own reference is then the odd one, of no known unit).
    The battery's size is checked against the mechanical power only when neither the motor
    speed nor the torque was found wrong; the ambient checks (:func:`check_ambient`) skip what
    drives.yml ``filled``."""
    motor = (check_speed_vs_motor(drive, frame, wheel_radius_m, p) if motor_speed_logged
             else CheckResult("speed_vs_motor", np.nan, 0, NOT_LOGGED))
    gnss = check_speed_vs_gnss(drive, frame, p)
    can = {r.verdict for r in (motor, gnss) if r.verdict.startswith("vehicle_speed")}
    ran = [r for r in (motor, gnss) if r.verdict not in IDLE]
    if can and (len(can) > 1 or any(r.verdict == "ok" for r in ran)):
        motor, gnss = (_demoted(drive, r) if r.verdict.startswith("vehicle_speed") else r
                       for r in (motor, gnss))
    if motor.verdict == gnss.verdict and motor.verdict.startswith("vehicle_speed"):
        motor = _can_speed_mixup(drive, motor.check, motor.value, motor.n_samples,
                                 motor.verdict.removeprefix("vehicle_speed in "),
                                 REFERENCES[motor.check],
                                 f"; {gnss.value:.3f} x the GNSS speed")
        gnss = replace(gnss, problem="")  # one sentence for the drive
    torque = check_torque_sign(drive, frame, p)
    battery = check_battery_power(drive, frame, p,
                                  mechanical_power_ok=not (motor.remove or torque.remove),
                                  motor_speed_derived=not motor_speed_logged)
    return [motor, gnss, torque, battery, check_auxiliary_power(drive, frame, p),
            *check_ambient(drive, frame, filled or [])]


def _demoted(drive: str, r: CheckResult) -> CheckResult:
    """A CAN-speed mix-up the other speed check contradicts: only ``inconsistent``."""
    return replace(r, verdict="inconsistent", remove=(), problem=(
        f"drive {drive}: vehicle_speed reads {r.value:.3f} x {REFERENCES[r.check]} (median of "
        f"{r.n_samples} samples), but the other speed check disagrees, so no unit is assumed. "
        f"Check the scales of vehicle_speed and engine_rpm in {MAPS} and the GNSS export's "
        "unit; the drive is used as logged."))
