"""Error budget of the road-load estimators against the sample generator's truth traces.

For a finished run of :mod:`accuracy` (``<workdir>/<run>/`` with ``campaign/``, ``truth/`` and
``project/``) a road-load chain runs in-process with the project's parameters up to its forces,
every kept sample is joined with the truth trace at the same instant, and the deviation of the
measured resistive force from the *day's* true road load (the reference road load of the
sample's level at that drive's rolling and air-density factors) is split into what the generator
put there, in N:

=================  ============================================================================
``tyre_warmup_n``  rolling force above the day's ``f0 + f1 v`` (cold tyres after the start)
``air_n``          aerodynamic force above the day's ``f2 v²`` (wind along the road, the yaw
                   angle's drag rise, drafting)
``cornering_n``    cornering drag (steering left in the selected samples)
``grade_n``        true climbing force minus the one the chain removed (a grade it missed)
``drivetrain_n``   constant speed only: true drivetrain loss above the conf's assumed loss
``torque_n``       constant speed only: logged minus true motor torque, at the wheel
``rest_n``         the remainder: speed-sensor bias and latency, smoothing, inertia, noise
=================  ============================================================================

Per case it prints the mean of each part by speed band, then the fitted road load's RMSE
against the day's truth (duration-weighted over the case's samples) when the parts are removed
one after the other (cumulative), so the size of each source is its step in that column.

    .venv/bin/python benchmarks/error_budget.py /tmp/onroad-accuracy/taycan_2gear-seed1 \\
        --method coastdown --cases low medium

Run by hand (not a test). Coastdowns need ``bin_by_speed.transform: speed_bins``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from truth_cycles import project_context  # noqa: E402
from onroad.pipelines.rlc_constant_speed.traction import torque_on_shaft_axis  # noqa: E402

G_MPS2 = 9.80665
TRACE_COLUMNS = ("rolling_force_n", "aero_force_n", "cornering_drag_n", "grade_rad", "speed_kmh",
                 "suspension_level", "drivetrain_loss_torque_nm", "motor_torque_nm")
PARTS = {"coastdown": ("tyre_warmup_n", "air_n", "cornering_n", "grade_n"),
         "constant_speed": ("tyre_warmup_n", "air_n", "cornering_n", "grade_n", "drivetrain_n",
                            "torque_n")}
FORCE_STAGE = {"coastdown": "compute_force", "constant_speed": "compute_traction_force"}


def load_project(run: Path) -> tuple[dict, dict]:
    """The run's inputs (``primary``, ``vehicle``, ``drives_meta``, ``power_calibration``: {}
    for a run made before it existed) and parameters."""
    os.environ.setdefault("KEDRO_DISABLE_TELEMETRY", "true")
    with project_context(run / "project", run / "campaign") as ctx:
        inputs = {k: ctx.catalog.load(k) for k in ("drives_primary", "vehicle", "drives_meta")}
        inputs["power_calibration"] = (ctx.catalog.load("power_calibration")
                                       if ctx.catalog.exists("power_calibration") else {})
        return inputs, ctx.params


def truth_at(samples: pd.DataFrame, run: Path, truth: dict) -> pd.DataFrame:
    """Truth-trace columns (``TRACE_COLUMNS``) and the drive's day factors (``truth``: the run's
    truth.json) at every sample (the trace row at or after the sample's time), index aligned
    with ``samples``."""
    parts = []
    for drive, g in samples.groupby(samples["drive"].astype(str), sort=False):
        trace = pd.read_parquet(run / "truth" / "traces" / f"{drive}.parquet")
        idx = np.clip(np.searchsorted(trace["time_s"].to_numpy(), g["time_s"].to_numpy()),
                      0, len(trace) - 1)
        rows = trace.iloc[idx][[c for c in TRACE_COLUMNS if c in trace]].set_index(g.index)
        cond = truth["drives"][drive]["conditions"]
        parts.append(rows.assign(rolling_factor=cond["rolling_factor"],
                                 air_density_factor=cond["air_density_factor"],
                                 actual_mass_kg=cond["actual_mass_kg"]))
    return pd.concat(parts).reindex(samples.index)


def day_road_load(t: pd.DataFrame, reference: dict, case: str) -> pd.DataFrame:
    """Per sample the day's true rolling (f0 + f1 v) and aerodynamic (f2 v²) force, N, for the
    sample's own level (the case's level when the trace's is not a reference level)."""
    level = t["suspension_level"].astype(str).where(
        t["suspension_level"].astype(str).isin(list(reference)),
        case if case in reference else next(iter(reference)))
    coef = pd.DataFrame([reference[lv] for lv in level], index=t.index)
    v = t["speed_kmh"].to_numpy(float)
    return pd.DataFrame({"rolling_n": t["rolling_factor"] * (coef["f0"] + coef["f1"] * v),
                         "aero_n": t["air_density_factor"] * coef["f2"] * v * v}, index=t.index)


def sample_parts(method: str, samples: pd.DataFrame, t: pd.DataFrame, day: pd.DataFrame,
                 params: dict, vehicle: dict, torque_zero_nm: dict | None = None,
                 power_calibration: dict | None = None) -> pd.DataFrame:
    """The parts of the module docstring per sample, N (``torque_zero_nm``: the chain's torque
    zero offset per drive, subtracted from the logged torque as the chain does; the torque then
    divided by the campaign's calibration where the chain does, ``torque_gain: calibration``)."""
    climb_true = t["actual_mass_kg"] * G_MPS2 * np.sin(t["grade_rad"].astype(float))
    if method == "coastdown":
        # the chain removed the grade through the pitch-corrected speed: its climbing force
        climb_chain = t["actual_mass_kg"] * G_MPS2 * np.sin(samples["grade_rad"].astype(float))
    else:
        climb_chain = samples["climb_force_n"]
    parts = pd.DataFrame({
        "tyre_warmup_n": t["rolling_force_n"] - day["rolling_n"],
        "air_n": t["aero_force_n"] - day["aero_n"],
        "cornering_n": t["cornering_drag_n"],
        "grade_n": climb_true - climb_chain,
    }, index=samples.index)
    if method == "constant_speed":
        tp = params["compute_traction_force"]
        eta, drag = float(tp.get("gearbox_efficiency", 1.0)), float(tp.get("gearbox_drag_torque_nm", 0.0))
        ratio = samples["gear_ratio"].to_numpy(float) / float(vehicle["wheel_radius_m"])
        true_t = t["motor_torque_nm"].to_numpy(float)
        assumed = np.abs(true_t) * (1.0 - eta) + drag
        parts["drivetrain_n"] = (t["drivetrain_loss_torque_nm"].to_numpy(float) - assumed) * ratio
        zeros = {} if str(tp.get("torque_zero", "none")) == "none" else (torque_zero_nm or {})
        zero = samples["drive"].astype(str).map(zeros).fillna(0.0).to_numpy(float)
        logged = samples["motor_torque_nm"].to_numpy(float) - zero
        logged, _ = torque_on_shaft_axis(logged, tp, power_calibration)  # as the chain does
        parts["torque_n"] = (logged - true_t) * ratio * eta
    return parts


def contribution_means(samples: pd.DataFrame, values: pd.DataFrame, contributions: pd.DataFrame,
                       width_kmh: float) -> pd.DataFrame:
    """Means of ``values`` over the samples of each coastdown contribution (segment × speed
    bin of ``width_kmh`` by the measured speed), row-aligned with ``contributions``."""
    key = [samples["segment"].to_numpy(),
           np.floor(samples["speed_measured_kmh"].to_numpy(float) / width_kmh).astype(int)]
    means = values.groupby(key).mean()
    want = pd.MultiIndex.from_arrays([contributions["segment"].to_numpy(),
                                      np.floor(contributions["speed_kmh"].to_numpy(float)
                                               / width_kmh).astype(int)])
    return means.reindex(want).reset_index(drop=True).fillna(0.0)


def fit_after(method: str, chain, data, params: dict, extras: dict) -> dict:
    """The chain's stages after the force stage, then its fit, on ``data`` (``extras``: the
    stages' static inputs by name)."""
    names = [s.name for s in chain.stages]
    for stage in chain.stages[names.index(FORCE_STAGE[method]) + 1:-1]:
        data = stage.func(data, params.get(stage.name, {}), *(extras[e] for e in stage.extras))
    fit = chain.stages[-1]
    return fit.func(data, params[fit.name], *(extras[e] for e in fit.extras))


def rmse_vs(model: dict, target: tuple[float, float, float], v: np.ndarray) -> float:
    est = model["f0_n"] + model["f1_n_per_kmh"] * v + model["f2_n_per_kmh2"] * v * v
    ref = target[0] + target[1] * v + target[2] * v * v
    return float(np.sqrt(np.mean((est - ref) ** 2)))


def budget(run: Path, method: str, case: str, inputs: dict, all_params: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    if method == "coastdown":
        from onroad.pipelines.rlc_coastdown.nodes import CHAIN
    else:
        from onroad.pipelines.rlc_constant_speed.nodes import CHAIN
    params = all_params[f"rlc_{method}"][case]
    vehicle = inputs["vehicle"]
    extras = {"vehicle": vehicle, "drives_meta": inputs["drives_meta"],
              "power_calibration": inputs["power_calibration"]}
    data = CHAIN.run(inputs["drives_primary"], params, extras, upto=FORCE_STAGE[method])
    s = data.samples
    truth_json = json.loads((run / "truth" / "truth.json").read_text())
    truth = truth_json["road_load_reference"]
    t = truth_at(s, run, truth_json)
    day = day_road_load(t, truth, case)
    parts = sample_parts(method, s, t, day, params, vehicle,
                         data.extra.get("neutral_torque_nm", {}), inputs["power_calibration"])
    if method == "coastdown":
        if params.get("bin_by_speed", {}).get("transform", "speed_bins") != "speed_bins":
            raise SystemExit("error_budget: coastdown cases need transform: speed_bins")
        c = data.contributions
        width = float(data.bin_width_kmh)
        p_c = contribution_means(s, parts, c, width)
        day_c = contribution_means(s, day.sum(axis=1).to_frame("day_n"), c, width)["day_n"]
        deviation = c["force_n"].to_numpy(float) - day_c.to_numpy(float)
        speed, weight = c["speed_kmh"].to_numpy(float), c["n_samples"].to_numpy(float)
    else:
        p_c = parts.reset_index(drop=True)
        deviation = s["road_force_n"].to_numpy(float) - day.sum(axis=1).to_numpy(float)
        speed, weight = s["speed_can_kmh"].to_numpy(float), np.ones(len(s))
    table = pd.DataFrame(p_c).assign(deviation_n=deviation)
    table["rest_n"] = table["deviation_n"] - table[list(PARTS[method])].sum(axis=1)
    band = (speed // 20 * 20).astype(int)
    by_band = table.assign(w=weight).groupby(band).apply(
        lambda g: pd.Series(np.average(g.drop(columns="w"), axis=0, weights=g["w"]),
                            index=g.columns.drop("w")), include_groups=False)
    # the day's truth the fit should find: coefficients weighted by the samples of each drive/level
    ref = pd.DataFrame([truth.get(str(lv), truth.get(case, next(iter(truth.values()))))
                        for lv in t["suspension_level"].astype(str)])
    w_roll, w_air = t["rolling_factor"].to_numpy(float), t["air_density_factor"].to_numpy(float)
    target = (float(np.mean(w_roll * ref["f0"])), float(np.mean(w_roll * ref["f1"])),
              float(np.mean(w_air * ref["f2"])))
    lo, hi = params["fit_road_load"]["speed_range_kmh"]
    v = np.arange(max(lo, float(np.min(speed))), min(hi, float(np.max(speed))) + 1e-9, 5.0)
    steps = [("as measured", fit_after(method, CHAIN, data, params, extras))]
    removed = []
    for part in PARTS[method]:
        removed.append(part)
        if method == "coastdown":
            shift = table[removed].sum(axis=1).to_numpy(float)
            d2 = replace(data, contributions=data.contributions.assign(
                force_n=data.contributions["force_n"].to_numpy(float) - shift))
        else:
            shift = parts[removed].sum(axis=1).to_numpy(float)
            d2 = replace(data, samples=s.assign(road_force_n=s["road_force_n"].to_numpy(float) - shift))
        steps.append((f"without {' + '.join(p.removesuffix('_n') for p in removed)}",
                      fit_after(method, CHAIN, d2, params, extras)))
    console = Console(width=200)
    tb = Table(title=f"{run.name} {method} {case}: mean deviation from the day's true road load "
                     "by speed band, N")
    tb.add_column("band km/h")
    for col in by_band.columns:
        tb.add_column(col)
    for b, row in by_band.iterrows():
        tb.add_row(f"{b}-{b + 20}", *(f"{x:+.1f}" for x in row))
    console.print(tb)
    tf = Table(title=f"fit RMSE vs the day's truth over {v[0]:.0f}-{v[-1]:.0f} km/h, parts removed "
                     "cumulatively")
    for col in ("step", "f0_n", "f1_n_per_kmh", "f2_n_per_kmh2", "rmse_n"):
        tf.add_column(col)
    tf.add_row("day's truth", f"{target[0]:.1f}", f"{target[1]:.3f}", f"{target[2]:.5f}", "")
    for label, m in steps:
        tf.add_row(label, f"{m['f0_n']:.1f}", f"{m['f1_n_per_kmh']:.3f}", f"{m['f2_n_per_kmh2']:.5f}",
                   f"{rmse_vs(m, target, v):.2f}")
    console.print(tf)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a run folder of benchmarks/accuracy.py")
    ap.add_argument("--method", choices=sorted(PARTS), default="coastdown")
    ap.add_argument("--cases", nargs="+", required=True)
    args = ap.parse_args(argv)
    inputs, params = load_project(args.run)
    for case in args.cases:
        budget(args.run, args.method, case, inputs, params)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
