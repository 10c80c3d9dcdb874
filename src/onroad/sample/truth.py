"""The ground truth of a generated campaign (written outside the campaign folder) and its loader.

``truth_dir/truth.json`` holds the true parameters (road load per suspension level, masses,
loss model, shift strategy, sensor errors, IMU clock offsets) and, per drive, the scenario
segments and shift events; ``truth_dir/traces/<drive>.parquet`` holds the true 10 Hz traces
(time since drive start on the CAN clock). :func:`load_truth` gives a :class:`SampleTruth`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from onroad.physics.road_load import RoadLoad
from onroad.physics.units import RPM_PER_RADPS
from onroad.sample.errors import SampleError
from onroad.sample.powertrain import GearboxModel, MotorModel
from onroad.sample.shift import ShiftStrategy

TRUTH_FILE = "truth.json"


@dataclass
class SampleTruth:
    """Known truth of a sample campaign.

    Attributes:
        preset, seed, scale: how the campaign was generated.
        road_load: per suspension level, the true neutral-gear road load in still air
            (``RoadLoad``, km/h based, N).
        normal_mode_switch_kmh: normal drive mode runs ``normal_mode_below`` below this speed and
            ``normal_mode_above`` above it (auto-levelling); None without auto-levelling.
        test_mass_kg, rotating_mass_kg: true test mass and equivalent rotating mass (neutral),
            kg; ``rotor_inertia_kgm2`` adds ``J*i^2/r^2`` in gear.
        wheel_radius_m, gear_ratios: true dynamic radius and ratios.
        torque_gain: CAN torque / true torque; ``torque_offset_nm``; ``speed_bias``: CAN speed =
            (1 + speed_bias) * true speed.
        clock_offsets_s: per drive with an IMU export, IMU clock minus CAN clock, s.
        imu_mounting_bias_deg: per drive, the IMU's constant pitch mounting bias, deg.
        drives: per drive metadata (file, format, start, duration, segments, shift events, ...).
        downshift: per drive mode ``{"free_deceleration_speed_kmh", "braking_speed_kmh"}``.
    """

    preset: str
    seed: int
    scale: float
    road_load: dict[str, RoadLoad]
    normal_mode_switch_kmh: float | None
    normal_mode_below: str | None
    normal_mode_above: str | None
    test_mass_kg: float
    rotating_mass_kg: float
    rotor_inertia_kgm2: float
    wheel_radius_m: float
    gear_ratios: list[float]
    torque_gain: float
    torque_offset_nm: float
    speed_bias: float
    clock_offsets_s: dict[str, float]
    imu_mounting_bias_deg: dict[str, float]
    drives: dict[str, dict]
    downshift: dict[str, dict[str, float]]
    motor: MotorModel
    gearbox: GearboxModel
    strategy: ShiftStrategy
    hold_gear: dict[str, int] = field(default_factory=dict)
    tyre_warmup_f0_excess: float = 0.0
    tyre_warmup_tau_s: float = 600.0
    truth_dir: Path | None = None

    def road_load_force_n(self, level: str, speed_kmh, time_s=None, headwind_kmh=0.0,
                          air_density_factor: float = 1.0) -> np.ndarray:
        """The force the simulation applied (N): the level's road load with cold-tyre excess at
        ``time_s`` since the drive start (None = warm), the air density of the day and the
        headwind (km/h) on the aerodynamic part. ``road_load[level]`` is this at reference
        conditions (warm, 20 degC, still air)."""
        rl = self.road_load[level]
        v = np.asarray(speed_kmh, dtype=float)
        warm = 1.0 if time_s is None else 1.0 + self.tyre_warmup_f0_excess * np.exp(
            -np.asarray(time_s, dtype=float) / self.tyre_warmup_tau_s)
        va = v + np.asarray(headwind_kmh, dtype=float)
        return (rl.f0_n * warm + rl.f1_n_per_kmh * v
                + rl.f2_n_per_kmh2 * air_density_factor * va * np.abs(va))

    # ------------------------------------------------------------------ road load
    def normal_mode_force_n(self, speed_kmh) -> np.ndarray:
        """True road load in N of the normal drive mode (auto-levelling) at ``speed_kmh``."""
        v = np.asarray(speed_kmh, dtype=float)
        if self.normal_mode_switch_kmh is None:
            return next(iter(self.road_load.values())).force_n(v)
        lo = self.road_load[self.normal_mode_below].force_n(v)
        hi = self.road_load[self.normal_mode_above].force_n(v)
        return np.where(v < self.normal_mode_switch_kmh, lo, hi)

    def rotating_mass_in_gear_kg(self, gear: int) -> float:
        """Equivalent rotating mass in ``gear`` (wheels/driveline + motor rotor), kg."""
        i = self.gear_ratios[gear - 1]
        return self.rotating_mass_kg + self.rotor_inertia_kgm2 * i * i / self.wheel_radius_m**2

    def gearbox_loss_force_n(self, gear: int, speed_kmh, motor_torque_nm) -> np.ndarray:
        """Force in N that ``T*i/r`` exceeds the wheel force by (gearbox drag and mesh loss):
        the bias a constant-speed estimate built on motor torque carries."""
        return self.gearbox.loss_force_n(motor_torque_nm, speed_kmh, self.gear_ratios[gear - 1],
                                         self.wheel_radius_m)

    # ------------------------------------------------------------------ efficiency
    def efficiency(self, gear: int, motor_speed_rpm, motor_torque_nm,
                   direction: str = "motoring") -> np.ndarray:
        """True drivetrain efficiency (equation 2.13: battery terminals minus auxiliary power vs
        motor shaft power) at motor speed (1/min) and torque (N m); the same motor in every gear
        (the gear only moves the operating point). NaN outside the motor's limits."""
        if not 1 <= int(gear) <= len(self.gear_ratios):
            raise SampleError(f"gear {gear} does not exist: the vehicle has "
                              f"{len(self.gear_ratios)} gear(s)")
        rpm = np.asarray(motor_speed_rpm, dtype=float)
        t = np.asarray(motor_torque_nm, dtype=float)
        eta = self.motor.efficiency(rpm, t, direction)
        w = np.abs(rpm) / RPM_PER_RADPS
        lim = self.motor.max_torque_at(w) if direction == "motoring" else self.motor.regen_torque_at(w)
        return np.where(np.abs(t) <= lim + 1e-9, eta, np.nan)

    @property
    def motor_limits(self) -> pd.DataFrame:
        """Motor torque limits vs speed: ``motor_speed_rpm``, ``max_torque_nm``,
        ``regen_max_torque_nm`` (magnitude)."""
        rpm = np.arange(0.0, self.motor.max_speed_rpm + 1, 250.0)
        w = rpm / RPM_PER_RADPS
        return pd.DataFrame({"motor_speed_rpm": rpm, "max_torque_nm": self.motor.max_torque_at(w),
                             "regen_max_torque_nm": self.motor.regen_torque_at(w)})

    # ------------------------------------------------------------------ shifts, scenarios
    @property
    def shift_lines(self) -> pd.DataFrame:
        """Truth polylines: ``drive_mode, direction, vehicle_speed_kmh, motor_torque_nm``."""
        return self.strategy.lines(self.motor.max_torque_nm)

    def upshift_speed_kmh(self, drive_mode: str, motor_torque_nm: float) -> float:
        """True upshift speed in km/h of a mode for a gear-1 torque request (N m)."""
        return self.strategy.modes[drive_mode].upshift_speed_kmh(motor_torque_nm)

    @property
    def scenarios(self) -> pd.DataFrame:
        """Every scenario segment: ``drive``, ``kind`` (coastdown, cruise, shift_accel,
        shift_decel, mixed, accelerate, brake, standstill), ``t_start_s``, ``t_end_s`` (since
        drive start, CAN clock), speeds, ``direction`` and kind-specific fields (``suspension``,
        ``spoiled``, ``set_speed_kmh``, ``braking``, ``pedal_pct``)."""
        rows = [dict(drive=d, **s) for d, m in self.drives.items() for s in m["segments"]]
        return pd.DataFrame(rows)

    @property
    def shift_events(self) -> pd.DataFrame:
        """Every gear change: ``drive``, ``t_s`` (trigger, since drive start; the gear signal
        changes half an interruption later), ``kind`` (up | down | engage = gear chosen when
        leaving neutral), ``from_gear``, ``to_gear``, ``vehicle_speed_kmh`` (true),
        ``motor_torque_nm`` (true request in the old gear), ``brake``, ``drive_mode``."""
        rows = [dict(drive=d, **e) for d, m in self.drives.items() for e in m["shift_events"]]
        cols = ["drive", "t_s", "kind", "from_gear", "to_gear", "vehicle_speed_kmh",
                "motor_torque_nm", "accelerator_pedal_pct", "brake", "drive_mode"]
        return pd.DataFrame(rows, columns=cols) if rows else pd.DataFrame(columns=cols)

    def traces(self, drive: str) -> pd.DataFrame:
        """True 10 Hz traces of ``drive`` (see :class:`onroad.sample.drive.DriveTruth`)."""
        if self.truth_dir is None:
            raise SampleError("this SampleTruth was not loaded from a folder: no traces")
        path = self.truth_dir / "traces" / f"{drive}.parquet"
        if not path.is_file():
            raise SampleError(f"no true traces for drive {drive!r} at {path}; drives: "
                              f"{sorted(self.drives)}")
        return pd.read_parquet(path)


def truth_from_dict(d: dict, truth_dir: Path | None = None) -> SampleTruth:
    """Build a :class:`SampleTruth` from the ``truth.json`` content."""
    p = d["parameters"]
    strategy = ShiftStrategy.from_params(p.get("shift") or {})
    nm = p.get("normal_mode") or {}
    return SampleTruth(
        preset=d["preset"], seed=int(d["seed"]), scale=float(d["scale"]),
        road_load={k: RoadLoad(float(v["f0"]), float(v["f1"]), float(v["f2"]))
                   for k, v in p["road_load"].items()},
        normal_mode_switch_kmh=float(nm["switch_kmh"]) if nm else None,
        normal_mode_below=nm.get("below"), normal_mode_above=nm.get("above"),
        test_mass_kg=float(p["test_mass_kg"]),
        rotating_mass_kg=float(p["vehicle"]["rotating_mass_kg"]),
        rotor_inertia_kgm2=float(p["vehicle"]["rotor_inertia_kgm2"]),
        wheel_radius_m=float(p["vehicle"]["wheel_radius_m"]),
        gear_ratios=[float(x) for x in p["vehicle"]["gear_ratios"]],
        torque_gain=float(p["sensors"]["torque_gain"]),
        torque_offset_nm=float(p["sensors"]["torque_offset_nm"]),
        speed_bias=float(p["sensors"]["speed_bias"]),
        clock_offsets_s={k: float(v) for k, v in d["clock_offsets_s"].items()},
        imu_mounting_bias_deg={k: float(v) for k, v in d["imu_mounting_bias_deg"].items()},
        drives=d["drives"],
        downshift={k: {"free_deceleration_speed_kmh": m.free_deceleration_speed_kmh,
                       "braking_speed_kmh": m.braking_speed_kmh}
                   for k, m in strategy.modes.items() if m.hold_gear is None},
        hold_gear={k: m.hold_gear for k, m in strategy.modes.items() if m.hold_gear is not None},
        motor=MotorModel.from_params(p["motor"]),
        gearbox=GearboxModel.from_params(p["gearbox"]),
        strategy=strategy,
        tyre_warmup_f0_excess=float((p.get("ambient") or {}).get("tyre_warmup_f0_excess", 0.0)),
        tyre_warmup_tau_s=float((p.get("ambient") or {}).get("tyre_warmup_tau_s", 600.0)),
        truth_dir=truth_dir,
    )


def load_truth(truth_dir: Path | str) -> SampleTruth:
    """Load the ground truth written next to a sample campaign.

    Raises:
        SampleError: the folder or its ``truth.json`` is missing or unreadable.
    """
    truth_dir = Path(truth_dir)
    path = truth_dir / TRUTH_FILE
    if not path.is_file():
        raise SampleError(
            f"No sample truth at {path}. Generate the sample campaign first "
            "(`kedro run --pipeline=sample_data` or onroad.sample.generate_campaign)."
        )
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise SampleError(f"Sample truth {path} is unreadable ({exc}); regenerate it.") from exc
    return truth_from_dict(d, truth_dir)
