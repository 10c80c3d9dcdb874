"""Benchmark: the efficiency-map chain on a million 10 Hz samples (about 28 h of driving).

Prints the wall time of every stage and of the whole map for one case, with the production
parameters of ``conf/base/parameters_efficiency_map.yml`` (IDW 0.8/20 through a KD-tree) and
the alternative 2-D methods. Run: ``.venv/bin/python benchmarks/efficiency_map.py [n_samples]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd
from scipy.signal import lfilter

from onroad.physics.units import RPM_PER_RADPS
from onroad.pipelines.efficiency_map.nodes import CHAIN
from onroad.project_config import project_parameters
from onroad.schema import PRIMARY_COLUMNS

VEHICLE = {
    "name": "benchmark", "gear_ratios": [15.56, 8.16], "n_gears": 2, "wheel_radius_m": 0.358,
    "max_motor_torque_nm": 357.0, "max_motor_speed_rpm": 16000.0,
}


def _ou(rng, n, mean, sd, tau, lo, hi):
    a = np.exp(-1.0 / tau)
    x = lfilter([1.0], [1.0, -a], rng.normal(0, sd * np.sqrt(1 - a * a), n)) + mean
    return np.clip(x, lo, hi)


def primary_table(n: int, seed: int = 0, drive_len: int = 36_000) -> pd.DataFrame:
    """``n`` samples of a synthetic campaign in drives of ``drive_len`` samples (1 h at 10 Hz)."""
    rng = np.random.default_rng(seed)
    v = _ou(rng, n, 70.0, 40.0, 600.0, 3.0, 180.0)
    gear = np.where(v > 65.0, 2, 1)
    ratio = np.asarray(VEHICLE["gear_ratios"])[gear - 1]
    w = v / 3.6 / VEHICLE["wheel_radius_m"] * ratio
    torque = np.clip(_ou(rng, n, 60.0, 120.0, 25.0, -250.0, 350.0), -250.0,
                     np.minimum(357.0, 190e3 / np.maximum(w, 1.0)))
    loss = 0.02 * torque**2 + 0.5 * w + 8e-4 * w * w + 300.0 + 1.2 * np.abs(torque)
    aux = np.full(n, 500.0)
    u = np.full(n, 780.0) + rng.normal(0, 0.3, n)
    i = (torque * w + loss + aux) / 780.0 + rng.normal(0, 1.0, n)
    frame = pd.DataFrame({c: np.full(n, np.nan) for c in PRIMARY_COLUMNS})
    names = np.array([f"drive_{k:04d}" for k in range(n // drive_len + 1)])
    frame["drive"] = names[np.arange(n) // drive_len]
    frame["time_s"] = (np.arange(n) % drive_len) / 10.0
    frame["motor_speed_rpm"] = w * RPM_PER_RADPS
    frame["motor_torque_nm"] = torque + rng.normal(0, 1.0, n)
    frame["gear"] = pd.array(gear, dtype="Int64")
    frame["neutral"] = False
    frame["gap"] = False
    frame["battery_current_a"] = i
    frame["battery_voltage_v"] = u
    frame["soc_pct"] = np.linspace(90.0, 15.0, n)
    frame["aux_power_w"] = aux
    return frame


def main(n: int = 1_000_000) -> None:
    params = project_parameters()["efficiency_map"]["gear1_motoring"]
    t0 = time.perf_counter()
    primary = primary_table(n)
    print(f"built {len(primary):,} samples ({len(primary) / 36_000:.1f} h at 10 Hz) in "
          f"{time.perf_counter() - t0:.1f} s")
    data, total = primary, 0.0
    for i, stage in enumerate(CHAIN.stages):
        t = time.perf_counter()
        data = CHAIN.run_stage(i, data, params, {"vehicle": VEHICLE})
        dt = time.perf_counter() - t
        total += dt
        print(f"  {stage.name:<28s} {dt:6.2f} s   {len(data.samples):>9,} samples")
    print(f"gear1_motoring map from {n:,} samples: {total:.2f} s "
          f"({len(data.grid):,} covered cells)")
    plane = CHAIN.index("smooth_operating_plane")
    before = CHAIN.run(primary, params, {"vehicle": VEHICLE}, upto="normalise_operating_points")
    for spec in (
        {"method": "none"},
        {"method": "gaussian", "sigma_bins": 1.0, "n_bins": 50},
        {"method": "grid", "interpolation": "linear", "n_bins": 50},
        {"method": "random_forest", "n_estimators": 50, "max_depth": 10},
    ):
        p = {**params, "smooth_operating_plane": {"spec": spec}}
        t = time.perf_counter()
        CHAIN.run_stage(plane, before, p, {})
        print(f"  2-D smoothing {spec['method']:<14s} {time.perf_counter() - t:6.2f} s "
              f"on {len(before.samples):,} samples")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
