"""The cycle-energy figure of the accuracy matrix split into its two sources.

``cycle energy, estimated vs reference`` (Table 5.11 "all") compares the campaign's estimates
with its laboratory reference, and a laboratory deviates from the vehicle too (the sample's
``reference.lab_sigma_rel``). After a finished ``kedro run`` this re-runs the cycle-simulation
nodes of that project in-process, unchanged, with the laboratory road load replaced by the
true one (:func:`onroad.sample.scoring.true_reference_road_load`; the laboratory maps and shift
polylines stay), into memory only (no result of the run is touched):

* ``cycle_energy_vs_true_road_load_pct``: estimated vs that reference, mean |diff| % — the
  estimators' own error;
* ``cycle_energy_lab_vs_true_pct``: the laboratory reference's cycle energy vs the true-road-load
  reference's, mean |diff| % — the part of the headline figure no estimator can remove.

Benchmark helper (Kedro-aware); the plain scoring lives in :mod:`onroad.sample.scoring`.
"""

from __future__ import annotations

import math
import os
from contextlib import contextmanager
from pathlib import Path

import pandas as pd

NODES = ("collect_estimated_parameters", "choose_runs", "load_cycles", "simulate_cycles",
         "compare_parameter_sets")
S = "cycle_simulation"


@contextmanager
def project_context(project: Path, campaign: Path):
    """The Kedro context of a finished accuracy run's project copy, reading ``campaign``."""
    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    os.environ.setdefault("KEDRO_DISABLE_TELEMETRY", "true")  # an in-process benchmark session
    os.environ.setdefault("DO_NOT_TRACK", "1")                # sends nothing anywhere
    bootstrap_project(project)
    with KedroSession.create(project_path=project,
                             runtime_params={"raw_dir": str(campaign)}) as session:
        yield session.load_context()


def truth_cycle_scores(project: Path, campaign: Path, truth) -> dict[str, float]:
    """The two figures above for the finished run in ``project`` (NaN when not computable)."""
    from kedro.framework.project import pipelines
    from kedro.io import MemoryDataset
    from kedro.runner import SequentialRunner

    from onroad.sample.scoring import true_reference_road_load

    nan = {"cycle_energy_vs_true_road_load_pct": math.nan, "cycle_energy_lab_vs_true_pct": math.nan}
    with project_context(project, campaign) as ctx:
        catalog = ctx.catalog
        reference = catalog.load("campaign_reference")
        if not reference or not reference.get("road_load"):
            return nan
        lab_details = catalog.load(f"{S}.cycle_energy_details")
        pipe = pipelines[S].only_nodes(*NODES)
        true_ref = {**reference, "road_load": true_reference_road_load(truth, reference["road_load"])}
        catalog["campaign_reference"] = MemoryDataset(true_ref, copy_mode="assign")
        for name in pipe.all_outputs():
            catalog[name] = MemoryDataset(copy_mode="assign")
        free = SequentialRunner().run(pipe, catalog)  # intermediate memory datasets are released
        variation = free[f"{S}.parameter_variation"].load()
        comparison = free[f"{S}.comparison"].load()
    out = dict(nan)
    if len(variation) and "all" in set(variation["varied_parameter"]):
        out["cycle_energy_vs_true_road_load_pct"] = float(
            variation.set_index("varied_parameter").loc["all", "mean_abs_diff_pct"])
    key = ["cycle", "drive_mode"]
    lab = lab_details[lab_details["parameter_set"] == "reference"].set_index(key)["energy_kwh"]
    est = comparison[comparison["parameter_set"] == "estimated"]
    true = est.set_index(key)["reference_kwh"]
    both = pd.concat([lab.rename("lab"), true.rename("true")], axis=1).dropna()
    if len(both):
        out["cycle_energy_lab_vs_true_pct"] = float(
            ((both["lab"] - both["true"]) / both["true"]).abs().mean() * 100.0)
    return out
