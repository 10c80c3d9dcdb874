"""Score a finished run against a generated campaign's truth: the figures of the accuracy matrix.

``score_run(data_dir, truth)`` reads the results a ``kedro run`` left under ``data_dir`` (the
results contract, newest version of each file) and returns one flat dict of figures, units in
the names, NaN where the run has no such result:

* ``coastdown_rmse_n.<case>`` / ``constant_speed_rmse_n.<case>``: RMSE of the estimated force
  against the truth over 15 .. 140 km/h within the model's speed range, N. Level cases against
  the level's truth, ``compound_<mode>`` against the mode's auto-levelling truth (decelerating),
  at the conditions the estimate claims: the ``reference_conditions`` coefficients against the
  truth at reference conditions when the model has them, else the as-driven coefficients
  against the campaign's as-driven truth;
* ``map_mae_pct_points.gear<N>_<direction>``: mean |estimated - true| efficiency over the map's
  cells inside the motor's limits, percentage points;
* ``cycle_energy_mean_abs_diff_pct``: estimated vs reference parameters over every cycle and
  drive mode (Table 5.11 "all");
* ``replay_mean_abs_error_pct``: replayed vs measured battery energy, over the drives the
  replay counts in its headline (``in_headline``; every drive when the column is absent);
* ``upshift_mean_deviation_kmh.<mode>``: mean horizontal deviation of the upshift boundary from
  the true line;
* ``imu_offset_error_ms``: the largest |estimated - true| IMU clock offset, where the true value
  is what the estimate contains by definition (the clock offset minus the CAN speed latency
  that vehicle.yml does not state).

Plain module: reads files, knows nothing of Kedro.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.road_load import RoadLoad
from onroad.sample.reference import compound_quadratic
from onroad.sample.truth import SampleTruth

SPEED_RANGE_KMH = (15.0, 140.0)


def newest(data_dir: Path, relative: str) -> Path | None:
    """The newest version of a (versioned) result file, or None."""
    path = Path(data_dir) / relative
    if path.is_file():
        return path
    if not path.is_dir():
        return None
    versions = sorted(p for p in path.iterdir() if (p / path.name).is_file())
    return versions[-1] / path.name if versions else None


def _json(data_dir: Path, relative: str) -> dict | None:
    path = newest(data_dir, relative)
    return json.loads(path.read_text()) if path else None


def _csv(data_dir: Path, relative: str) -> pd.DataFrame | None:
    path = newest(data_dir, relative)
    if path is None:
        return None
    try:
        return pd.read_csv(path)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()


def _model_force(model: dict, v: np.ndarray, reference: bool) -> tuple[np.ndarray, bool]:
    block = model.get("reference_conditions") if reference else None
    src = block if isinstance(block, dict) and block.get("f0_n") is not None else model
    rl = RoadLoad(float(src["f0_n"]), float(src["f1_n_per_kmh"]), float(src["f2_n_per_kmh2"]))
    return rl.force_n(v), src is not model


def _speeds(model: dict) -> np.ndarray:
    lo = max(SPEED_RANGE_KMH[0], float(model.get("v_min_kmh") or 0.0))
    hi = min(SPEED_RANGE_KMH[1], float(model.get("v_max_kmh") or 1e9))
    return np.arange(lo, hi + 1e-9, 1.0) if hi > lo else np.array([])


def _truth_force(truth: SampleTruth, case: str, v: np.ndarray, at_reference: bool) -> np.ndarray | None:
    if case.startswith("compound_"):
        levels = truth.level_at(v, decelerating=True)
    elif case in truth.road_load:
        levels = np.full(v.shape, case, dtype=object)
    elif case == "fixed_level" and len(truth.road_load) == 1:
        levels = np.full(v.shape, next(iter(truth.road_load)), dtype=object)
    else:
        return None
    table = truth.road_load if at_reference else (truth.road_load_as_driven or truth.road_load)
    out = np.full(v.shape, np.nan)
    for level in set(levels.tolist()):
        sel = levels == level
        out[sel] = table[level].force_n(v[sel])
    return out


def road_load_rmse_n(model: dict, truth: SampleTruth) -> float:
    """RMSE, N, of one estimated road-load model against its truth (see the module doc)."""
    if not model or model.get("status") != "estimated":
        return math.nan
    v = _speeds(model)
    if v.size == 0:
        return math.nan
    est, at_reference = _model_force(model, v, reference=True)
    ref = _truth_force(truth, str(model.get("case")), v, at_reference)
    if ref is None:
        return math.nan
    return float(np.sqrt(np.mean((est - ref) ** 2)))


def map_mae_pct_points(table: pd.DataFrame, truth: SampleTruth, gear: int, direction: str) -> float:
    """Mean |estimated - true| efficiency, percentage points, over the map's cells."""
    if table is None or table.empty:
        return math.nan
    eta = truth.efficiency(gear, table["motor_speed_rpm"].to_numpy(float),
                           table["motor_torque_nm"].to_numpy(float), direction)
    ok = np.isfinite(eta) & np.isfinite(table["efficiency"].to_numpy(float))
    if not ok.any():
        return math.nan
    return float(100.0 * np.mean(np.abs(table["efficiency"].to_numpy(float)[ok] - eta[ok])))


def score_run(data_dir: Path, truth: SampleTruth) -> dict[str, Any]:
    """Every figure of the accuracy matrix for one run (see the module doc)."""
    data_dir = Path(data_dir)
    out: dict[str, Any] = {}
    root = data_dir / "06_models" / "road_load"
    for path in sorted(root.glob("*.json")) if root.is_dir() else []:
        name = path.name[:-len(".json")]
        method, case = ("coastdown", name[len("coastdown_"):]) if name.startswith("coastdown_") \
            else ("constant_speed", name[len("constant_speed_"):])
        model = _json(data_dir, f"06_models/road_load/{path.name}")
        rmse = road_load_rmse_n(model or {}, truth)
        if np.isfinite(rmse):
            out[f"{method}_rmse_n.{case}"] = rmse
    maps = data_dir / "06_models" / "efficiency_map"
    for path in sorted(maps.glob("gear*_*.csv")) if maps.is_dir() else []:
        case = path.name[:-len(".csv")]
        gear, direction = int(case[4:case.index("_")]), case.split("_", 1)[1]
        mae = map_mae_pct_points(_csv(data_dir, f"06_models/efficiency_map/{path.name}"),
                                 truth, gear, direction)
        if np.isfinite(mae):
            out[f"map_mae_pct_points.{case}"] = mae
    var = _csv(data_dir, "08_reporting/cycle_simulation/parameter_variation.csv")
    if var is not None and len(var) and "all" in set(var["varied_parameter"]):
        out["cycle_energy_mean_abs_diff_pct"] = float(
            var.set_index("varied_parameter").loc["all", "mean_abs_diff_pct"])
    replay = _csv(data_dir, "07_model_output/drive_replay.csv")
    if replay is not None and len(replay):
        rows = replay[replay["in_headline"].astype(bool)] if "in_headline" in replay else replay
        if len(rows):
            out["replay_mean_abs_error_pct"] = float(rows["error_pct"].abs().mean())
    gs = _csv(data_dir, "08_reporting/gear_strategy_comparison.csv")
    if gs is not None and len(gs) and "mean_horizontal_deviation_kmh" in gs:
        for r in gs.dropna(subset=["mean_horizontal_deviation_kmh"]).itertuples():
            out[f"upshift_mean_deviation_kmh.{r.drive_mode}"] = float(r.mean_horizontal_deviation_kmh)
    report = _csv(data_dir, "03_primary/ingestion_report.csv")
    if report is not None and truth.clock_offsets_s and "imu_offset_s" in report:
        est = report.set_index("drive")["imu_offset_s"].dropna()
        contains = {d: o - truth.speed_latency_s for d, o in truth.clock_offsets_s.items()}
        errs = [abs(float(est[d]) - contains[d]) for d in est.index if d in contains]
        if errs:
            out["imu_offset_error_ms"] = 1000.0 * max(errs)
    return out


def true_reference_road_load(truth: SampleTruth, lab: dict[str, dict]) -> dict[str, dict]:
    """The campaign's ``reference/road_load.yml`` entries with the laboratory deviation taken
    out: per level the true coefficients at reference conditions, ``normal`` the true
    auto-levelling compound refitted as one quadratic (what the laboratory reports before its
    deviation), each over the laboratory entry's speed range; other entries (certificate, EPA)
    as the laboratory file has them. With it, a cycle simulation measures the estimators'
    error alone; against the laboratory file it measures that error plus the lab's own."""
    rl = {k: {"f0": c.f0_n, "f1": c.f1_n_per_kmh, "f2": c.f2_n_per_kmh2}
          for k, c in truth.road_load.items()}
    out = {k: dict(v) for k, v in lab.items()}
    for name, entry in lab.items():
        rng = (entry.get("v_min_kmh", 15.0), entry.get("v_max_kmh", 160.0))
        if name in rl:
            out[name] = {**rl[name], "v_min_kmh": rng[0], "v_max_kmh": rng[1]}
        elif name == "normal" and truth.levelling_rule is not None:
            f0, f1, f2 = compound_quadratic(rl, truth.levelling_rule.to_dict(), rng)
            out[name] = {"f0": f0, "f1": f1, "f2": f2, "v_min_kmh": rng[0], "v_max_kmh": rng[1]}
    return out
