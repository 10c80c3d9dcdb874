"""A small physics simulation of shift passes with a known shift strategy (test fixture).

A two-gear BEV (ratios 15.56 / 8.16, wheel radius 0.358 m) drives passes at 10 Hz: from a low
speed it accelerates at a constant pedal position (torque = pedal x the motor's torque limit,
which falls as ``P_max / w`` above base speed) until the operating point crosses the true
upshift boundary ``v_up(T)``; the shift interrupts the torque for 0.4 s and the gear signal
changes at mid-shift. After a few seconds in gear 2 the driver lifts off (regeneration, free
deceleration) or brakes, and the car downshifts at the free-deceleration or the (lower) braking
speed. Measurement noise on speed, torque and pedal; a few spoiled events (a standstill
change, a kick-down, a shift inside a dropout, two stray upshifts far from the boundary) are
added. The table has exactly ``onroad.schema.PRIMARY_COLUMNS``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from onroad.schema import PRIMARY_COLUMNS

VEHICLE = {
    "name": "synthetic two-gear BEV", "mass_kg": 2282, "test_mass_kg": 2432,
    "wheel_radius_m": 0.358, "gear_ratios": [15.56, 8.16], "driven_axles": 1,
    "rotating_mass_kg": 80.0, "rotating_mass_effective_kg": 80.0, "frontal_area_m2": 2.33,
    "drag_coefficient": 0.22, "max_motor_torque_nm": 357.0, "max_motor_speed_rpm": 16000.0,
    "n_gears": 2,
}
MAX_POWER_W = 240_000.0
DT_S = 0.1

UPSHIFT = {  # (speed_kmh, torque_nm) in order of increasing torque
    "normal": ((72.0, 0.0), (75.0, 170.0), (100.0, 230.0), (112.0, 357.0)),
    "sport": ((80.0, 0.0), (82.0, 130.0), (108.0, 200.0), (118.0, 357.0)),
}
DOWNSHIFT = {"normal": (54.0, 44.0), "sport": (58.0, 47.0)}  # (free deceleration, braking) km/h


@dataclass
class Truth:
    upshift: dict = field(default_factory=lambda: dict(UPSHIFT))
    downshift: dict = field(default_factory=lambda: dict(DOWNSHIFT))

    def upshift_speed_kmh(self, mode: str, torque_nm: float) -> float:
        pts = np.asarray(self.upshift[mode])
        return float(np.interp(max(0.0, torque_nm), pts[:, 1], pts[:, 0]))

    def lines(self) -> pd.DataFrame:
        rows = []
        for mode, pts in self.upshift.items():
            rows += [(mode, "up", v, t) for v, t in pts]
            rows += [(mode, "down", self.downshift[mode][0], t) for t in (0.0, 357.0)]
        return pd.DataFrame(rows, columns=["drive_mode", "direction", "vehicle_speed_kmh",
                                           "motor_torque_nm"])


def _torque_limit_nm(motor_radps: float) -> float:
    return min(VEHICLE["max_motor_torque_nm"], MAX_POWER_W / max(motor_radps, 1e-6))


def _motor_radps(speed_kmh: float, gear: int) -> float:
    return speed_kmh / 3.6 / VEHICLE["wheel_radius_m"] * VEHICLE["gear_ratios"][gear - 1]


class _Drive:
    """Integrates one drive sample by sample and records the true signals."""

    def __init__(self, name: str, mode: str, truth: Truth, rng: np.random.Generator):
        self.name, self.mode, self.truth, self.rng = name, mode, truth, rng
        self.v, self.gear, self.t = 0.0, 1, 0.0
        self.rows: list[dict] = []
        self.shift_left_s = 0.0  # remaining torque interruption
        self.pending_gear: int | None = None

    def step(self, pedal_pct: float, brake: bool, regen_nm: float = -25.0, hold: bool = False):
        w = _motor_radps(self.v, self.gear)
        if pedal_pct > 0:
            torque = pedal_pct / 100.0 * _torque_limit_nm(w)
        else:
            torque = regen_nm if self.v > 10 else 0.0
        request = torque
        if self.shift_left_s > 0:  # ramp down then up, gear signal changes at mid-shift
            self.shift_left_s -= DT_S
            torque = 0.0
            if self.pending_gear is not None and self.shift_left_s <= 0.2 + 1e-9:
                self.gear, self.pending_gear = self.pending_gear, None
        elif not hold:
            if self.gear == 1 and pedal_pct > 0 and self.v >= self.truth.upshift_speed_kmh(self.mode, request):
                self._start_shift(2)
                torque = 0.0
            elif self.gear == 2:
                v_free, v_brake = self.truth.downshift[self.mode]
                if self.v <= (v_brake if brake else v_free):
                    self._start_shift(1)
        ratio = VEHICLE["gear_ratios"][self.gear - 1]
        f_road = 180.0 + 0.5 * self.v + 0.028 * self.v**2 if self.v > 0.1 else 0.0
        f_brake = 4500.0 if brake else 0.0
        acc = (torque * ratio / VEHICLE["wheel_radius_m"] - f_road - f_brake) / (
            VEHICLE["test_mass_kg"] + VEHICLE["rotating_mass_kg"])
        self.rows.append({"time_s": self.t, "v": self.v, "torque": torque, "pedal": pedal_pct,
                          "brake": brake, "gear": self.gear, "acc": acc})
        self.v = max(0.0, self.v + acc * DT_S * 3.6)
        self.t += DT_S

    def _start_shift(self, to_gear: int) -> None:
        self.shift_left_s, self.pending_gear = 0.4, to_gear

    def shift_pass(self, pedal_pct: float, brake: bool) -> None:
        while self.gear == 1 or self.pending_gear is not None:
            self.step(pedal_pct, False)
            if self.t > 1e5 or len(self.rows) > 10**6:
                raise RuntimeError("pass did not upshift")
        for _ in range(30):
            self.step(pedal_pct, False)
        while self.gear == 2 or self.pending_gear is not None:
            self.step(0.0, brake)
        for _ in range(20):
            self.step(0.0, brake)
        while self.v > 25.0:
            self.step(0.0, True)

    def frame(self) -> pd.DataFrame:
        f = pd.DataFrame(self.rows)
        n = len(f)
        out = pd.DataFrame({c: np.full(n, np.nan) for c in PRIMARY_COLUMNS})
        out["drive"] = self.name
        out["time_s"] = f["time_s"].to_numpy()
        out["vehicle_speed_kmh"] = f["v"].to_numpy() + self.rng.normal(0, 0.2, n)
        out["motor_torque_nm"] = f["torque"].to_numpy() + self.rng.normal(0, 1.5, n)
        out["accelerator_pedal_pct"] = np.round(f["pedal"].to_numpy(), 1)
        out["brake"] = f["brake"].to_numpy(dtype=bool)
        out["gear"] = pd.array(f["gear"].to_numpy(), dtype="Int64")
        out["neutral"] = False
        ratio = np.asarray(VEHICLE["gear_ratios"])[f["gear"].to_numpy() - 1]
        w = f["v"].to_numpy() / 3.6 / VEHICLE["wheel_radius_m"] * ratio
        out["motor_speed_radps"] = w
        out["motor_speed_rpm"] = w * 60 / (2 * math.pi)
        out["mechanical_power_w"] = out["motor_torque_nm"] * w
        out["gear_ratio"] = ratio
        out["acceleration_mps2"] = f["acc"].to_numpy()
        out["drive_mode"] = self.mode
        out["suspension_level"] = "medium"
        out["spoiler_level"] = "auto"
        out["gap"] = False
        return out


def make_primary(seed: int = 0, n_passes: int = 24, modes=("normal", "sport"),
                 spoil: bool = True, with_range: bool = True) -> tuple[pd.DataFrame, Truth]:
    """The synthetic ``drives_primary`` table and its truth."""
    rng = np.random.default_rng(seed)
    truth = Truth()
    frames = []
    for mode in modes:
        d = _Drive(f"{mode}_passes", mode, truth, rng)
        for _ in range(50):  # from standstill
            d.step(30.0, False)
        pedals = rng.permutation(np.linspace(12.0, 100.0, n_passes))
        for k, p in enumerate(pedals):
            d.shift_pass(float(p), brake=bool(k % 3 == 2))
        frames.append(d.frame())
    if spoil:
        frames.append(_spoiled_drive(truth, rng, modes[0]))
    if with_range:
        d = _Drive("range_drive", "range", truth, rng)
        d.gear = 2
        for p in (40.0, 80.0, 0.0, 60.0, 0.0):
            for _ in range(200):
                d.step(p, False, hold=True)
        frames.append(d.frame())
    prim = pd.concat(frames, ignore_index=True)
    for c in ("drive", "drive_mode", "suspension_level", "spoiler_level"):
        prim[c] = prim[c].astype("string")
    prim["neutral"] = prim["neutral"].astype(bool)
    prim["gap"] = prim["gap"].astype(bool)
    return prim[list(PRIMARY_COLUMNS)], truth


def _spoiled_drive(truth: Truth, rng: np.random.Generator, mode: str) -> pd.DataFrame:
    """A drive with a standstill gear change, a kick-down, two stray upshifts and a shift
    inside a dropout."""
    d = _Drive(f"{mode}_spoiled", mode, truth, rng)
    for _ in range(30):
        d.step(0.0, True)
    d.gear = 2  # standstill change 2 -> 1
    for _ in range(5):
        d.step(0.0, True)
    d.gear = 1
    d.shift_pass(55.0, brake=False)
    # kick-down: accelerate in gear 2 at 62 km/h with full pedal, forced 2 -> 1
    while d.v < 62:
        d.step(60.0, False, hold=True)
    d.gear = 2
    for _ in range(10):
        d.step(30.0, False, hold=True)
    for _ in range(3):
        d.step(100.0, False, hold=True)
    d.gear = 1
    for _ in range(20):
        d.step(100.0, False, hold=True)
    while d.v > 30:
        d.step(0.0, True, hold=True)
    # two stray upshifts far from the boundary (e.g. a manual paddle), at ~40 km/h
    for _ in range(2):
        while d.v < 40:
            d.step(70.0, False, hold=True)
        d.gear = 2
        for _ in range(20):
            d.step(20.0, False, hold=True)
        d.gear = 1
        while d.v > 30:
            d.step(0.0, True, hold=True)
    f = d.frame()
    # a dropout over the last stray upshift's change
    up = np.flatnonzero(np.diff(f["gear"].to_numpy(dtype=float)) > 0)
    k = up[-1]
    sl = slice(k - 5, k + 6)
    cols = [c for c in f.columns if c not in ("drive", "time_s", "drive_mode", "suspension_level",
                                                "spoiler_level", "gap", "neutral", "brake")]
    for c in cols:
        f.loc[f.index[sl], c] = np.nan
    f.loc[f.index[sl], "gap"] = True
    return f
