"""Nodes of the ``cycle_simulation`` pipeline (seed study sections 3.4 and 5.4, Appendix B).

Small pure functions: data and parameters in, data out. The numerics live in
:mod:`onroad.simulation`; figures in :mod:`onroad.reporting.cycle_figures`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

from onroad.simulation.blending import RegenBlend
from onroad.simulation.cycles import Cycle, CycleFileError, cycle_from_frame, interval_kinematics
from onroad.simulation.parameter_sets import (
    MissingParameterError,
    build_setup,
    road_load_from,
)
from onroad.simulation.powertrain import simulate
from onroad.simulation.vehicle_setup import VehicleSetup
from onroad.pipelines.cycle_simulation.settings import level_road_loads, regen_limit  # noqa: F401

log = logging.getLogger(__name__)

CYCLE_ENERGY_COLUMNS = (
    "cycle", "drive_mode", "parameter_set", "energy_kwh", "kwh_per_100km", "distance_km",
)
"""Columns of ``07_model_output/cycle_energy.csv`` (results contract)."""


def load_cycles(partitions: Mapping[str, Callable[[], pd.DataFrame]], selection: Any) -> dict[str, Cycle]:
    """Read and unit-check the cycle CSVs (a PartitionedDataset: name -> loader).

    Args:
        partitions: cycle name (file stem) -> load function.
        selection: ``"all"`` or a list of cycle names (``params:cycle_simulation.cycles``).
    """
    names = sorted(partitions)
    if selection not in (None, "all"):
        wanted = [str(c) for c in selection]
        unknown = sorted(set(wanted) - set(names))
        if unknown:
            raise CycleFileError(
                f"cycles {unknown} are listed in cycle_simulation.cycles but not in the cycles "
                f"folder (available: {names}); add <name>.csv or fix the list"
            )
        names = wanted
    if not names:
        raise CycleFileError("no driving cycles found: the cycles folder has no .csv files")
    return {n: cycle_from_frame(partitions[n](), n) for n in names}


def cycle_table(cycles: Mapping[str, Cycle]) -> pd.DataFrame:
    """Duration and distance of every cycle, for the report (``cycle``, ``duration_s``,
    ``distance_km``, ``max_speed_kmh``, ``mean_speed_kmh``, ``time_step_s``)."""
    rows = []
    for name, c in cycles.items():
        rows.append({
            "cycle": name,
            "duration_s": c.duration_s,
            "distance_km": c.distance_km,
            "max_speed_kmh": float(c.speed_kmh.max()),
            "mean_speed_kmh": c.distance_km / c.duration_s * 3600.0,
            "time_step_s": float(np.median(np.diff(c.time_s))),
        })
    return pd.DataFrame(rows)


def build_parameter_sets(
    vehicle: Mapping[str, Any],
    run: Mapping[str, Any],
    simulation: Mapping[str, Any],
    parameter_sets: Mapping[str, Mapping[str, str]],
    blend: RegenBlend | None = None,
) -> dict[str, VehicleSetup]:
    """The parameter sets of one run (drive mode): ``reference``, ``estimated``, the
    single-parameter variations of Table 5.11 and the seed's set-up, as declared in conf, from
    the run's ``estimated`` and ``reference`` inputs (:func:`.inputs.choose_runs`) and the brake
    blending ``blend``. A set whose inputs are not available (e.g. no laboratory reference in
    the campaign) is skipped with a warning; a run without any set is skipped."""
    out: dict[str, VehicleSetup] = {}
    mode = str(run["drive_mode"])
    for name, sources in parameter_sets.items():
        try:
            out[name] = build_setup(
                name, sources, vehicle, run["estimated"], run["reference"], simulation, mode,
                hold_gear=run.get("hold_gear"), blend=blend,
            )
        except MissingParameterError as exc:
            log.warning("cycle_simulation.%s: parameter set %r skipped: %s", mode, name, exc)
    return out


def simulate_cycles(
    cycles: Mapping[str, Cycle], runs: Mapping[str, Mapping[str, Any]],
    vehicle: Mapping[str, Any], simulation: Mapping[str, Any],
    parameter_sets: Mapping[str, Mapping[str, str]],
    campaign_cases: Mapping[str, Any] | None = None,
    regen_blending: pd.DataFrame | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Simulate every cycle with every parameter set of every run (drive mode).

    Returns ``(details, series)``: one row per (cycle, drive mode, parameter set) with the
    contract columns plus diagnostics, the set's ``baseline``, ``regeneration`` and notes; and
    the per-interval time series (long format). Empty tables (contract columns) when no run
    could be built. The regeneration limit ``vehicle`` is resolved by :func:`regen_limit`; the
    brake blending is the campaign's (``regen_blending``, estimated by the replay node) when
    ``simulation.regeneration.blending`` is ``campaign``."""
    block = dict(simulation.get("regeneration") or {})
    regen, _ = regen_limit(block, vehicle, campaign_cases)
    simulation = {**dict(simulation), "regeneration": regen}
    blend = None
    if str(block.get("blending", "campaign")) == "campaign" and regen_blending is not None:
        blend = RegenBlend.from_frame(regen_blending)
    rows, frames = [], []
    for mode, run in runs.items():
        setups = build_parameter_sets(vehicle, run, simulation, parameter_sets, blend)
        if not setups:
            log.warning("cycle_simulation.%s: no parameter set could be built; the mode is not "
                        "simulated (see cycle_simulation/inputs_used.csv)", mode)
            continue
        for cname, cycle in tqdm(cycles.items(), desc=f"cycles ({mode})", leave=False, disable=None):
            kin = interval_kinematics(cycle.time_s, cycle.speed_kmh, cycle.grade_rad)
            for sname, setup in setups.items():
                res = simulate(kin, setup)
                rows.append({
                    "cycle": cname, "drive_mode": mode, "parameter_set": sname,
                    **res.summary,
                    "regeneration": setup.regen.enabled,
                    "baseline": str(parameter_sets[sname].get("baseline", "reference")),
                    "notes": "; ".join(setup.notes),
                })
                frames.append(res.series.assign(cycle=cname, drive_mode=mode, parameter_set=sname))
    series = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    details = pd.DataFrame(rows) if rows else pd.DataFrame(columns=list(CYCLE_ENERGY_COLUMNS))
    return details, series


def cycle_energy_table(details: pd.DataFrame) -> pd.DataFrame:
    """The results-contract table ``cycle_energy`` (:data:`CYCLE_ENERGY_COLUMNS`)."""
    return details.reindex(columns=list(CYCLE_ENERGY_COLUMNS)).copy()


def compare_parameter_sets(
    cycle_energy: pd.DataFrame, variations: Mapping[str, str], baseline: str = "reference"
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Percentage differences against each set's baseline (Figures B.1-B.4, Table 5.11).

    A set's baseline is its ``baseline`` column (conf ``parameter_sets.<set>.baseline``:
    the seed's set-up compares with ``seed_reference``), else ``baseline``; a baseline set is
    not compared with itself. Returns ``(comparison, variation)``: per cycle, mode and
    parameter set ``energy_kwh``, ``reference_kwh`` (the baseline's), ``diff_pct = (E_set -
    E_ref) / E_ref * 100`` and ``baseline``; and per varied parameter (``all``,
    ``road_load``, ...) the mean absolute difference over all cycles and modes
    (``mean_abs_diff_pct``), the mean signed one and ``n_cases``. Empty tables when the
    campaign has no reference.
    """
    cols = ["cycle", "drive_mode", "parameter_set", "varied_parameter", "energy_kwh",
            "reference_kwh", "diff_pct", "baseline"]
    vcols = ["varied_parameter", "parameter_set", "mean_abs_diff_pct", "mean_diff_pct",
             "max_abs_diff_pct", "n_cases", "baseline"]
    ce = cycle_energy.copy()
    ce["baseline"] = ce["baseline"].fillna(baseline) if "baseline" in ce else baseline
    energy = ce.set_index(["parameter_set", "cycle", "drive_mode"])["energy_kwh"]
    other = ce[ce["parameter_set"] != ce["baseline"]].copy()
    other = other[other["baseline"].isin(set(ce["parameter_set"]))]
    if other.empty:
        log.warning("cycle_simulation: no %r parameter set: no comparison tables", baseline)
        return pd.DataFrame(columns=cols), pd.DataFrame(columns=vcols)
    keys = zip(other["baseline"], other["cycle"], other["drive_mode"])
    other["reference_kwh"] = [energy.get(k, np.nan) for k in keys]
    other["diff_pct"] = (other["energy_kwh"] - other["reference_kwh"]) / other["reference_kwh"] * 100
    label = {v: k for k, v in variations.items()}
    other["varied_parameter"] = other["parameter_set"].map(label).fillna("")
    comparison = other[cols].reset_index(drop=True)
    rows = []
    for varied, pset in variations.items():
        sel = comparison["parameter_set"] == pset
        d = comparison.loc[sel, "diff_pct"].dropna()
        if d.empty:
            continue
        rows.append({"varied_parameter": varied, "parameter_set": pset,
                     "mean_abs_diff_pct": float(d.abs().mean()), "mean_diff_pct": float(d.mean()),
                     "max_abs_diff_pct": float(d.abs().max()), "n_cases": int(d.size),
                     "baseline": str(comparison.loc[sel, "baseline"].iloc[0])})
    return comparison, pd.DataFrame(rows, columns=vcols)


from onroad.pipelines.cycle_simulation.replay_nodes import (  # noqa: E402  (re-exported)
    DRIVE_REPLAY_COLUMNS,
    replay_drives,
)
