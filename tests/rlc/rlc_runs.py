"""Run the road-load Kedro pipelines of some case namespaces on an in-memory campaign (real
pipelines, real node functions, a real DataCatalog and SequentialRunner) and keep every
dataset, so tests can read intermediate and final results."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd
from kedro.io import DataCatalog, MemoryDataset
from kedro.runner import SequentialRunner

from onroad import project_config
from onroad.campaign_facts import campaign_facts
from onroad.cases import CaseRegistry
from onroad.cases import deep_merge
from onroad.pipelines import rlc_coastdown, rlc_constant_speed

EPA_LIST = Path(project_config.PROJECT_ROOT) / "data/01_raw/reference/epa_test_car_list_2022_electric.csv"


class KeptDataset(MemoryDataset):
    """A MemoryDataset the runner does not release after its last use."""

    def _release(self) -> None:
        pass


def _param(params: Mapping[str, Any], dotted: str) -> Any:
    node: Any = params
    for part in dotted.split("."):
        node = node[part]
    return node


def run_cases(primary: pd.DataFrame, vehicle: Mapping[str, Any], namespaces: Sequence[str],
              drives_meta: Mapping[str, Any] | None = None,
              dyno_vehicle_loss: Mapping[str, Any] | None = None,
              overrides: Mapping[str, Any] | None = None, n_resamples: int = 0,
              epa_cars: pd.DataFrame | None | str = "shipped") -> dict[str, Any]:
    """Every dataset of the given case namespaces after a run. ``overrides``: merged over the
    project parameters (``{"rlc_coastdown": {"low": {...}}}``)."""
    registry = CaseRegistry.for_vehicle(len(vehicle.get("gear_ratios", [1])))
    full = rlc_coastdown.create_pipeline(registry) + rlc_constant_speed.create_pipeline(registry)
    wanted = set(namespaces)
    while True:  # add the cases whose outputs the wanted ones read (the compound's levels)
        pipe = full.only_nodes_with_namespaces(sorted(wanted))
        more = {i.rsplit(".", 1)[0] for i in pipe.inputs() if i.startswith("rlc_")} - wanted
        if not more:
            break
        wanted |= more
    params = deep_merge(copy.deepcopy(project_config.project_parameters()), dict(overrides or {}))
    feed = {
        "drives_primary": primary, "vehicle": dict(vehicle), "drives_meta": dict(drives_meta or {}),
        "campaign_reference": {"road_load": {}, "efficiency": {}, "shift_strategy": None},
        "campaign_dyno_vehicle_loss": dyno_vehicle_loss,
        "epa_test_car_list": pd.read_csv(EPA_LIST) if isinstance(epa_cars, str) else epa_cars,
        "power_calibration": {},  # the campaign's torque calibration: none (torque as logged)
    }
    if "campaign_cases" in pipe.inputs():
        feed["campaign_cases"] = campaign_facts(primary, dict(vehicle), params["campaign_cases"])
    catalog = DataCatalog()
    for name in pipe.inputs():
        if name.startswith("params:"):
            value = _param(params, name.removeprefix("params:"))
            if name.endswith(".estimate_uncertainty"):
                value = {**value, "n_resamples": n_resamples}
            catalog[name] = value
        else:
            catalog[name] = KeptDataset(feed[name], copy_mode="assign")
    for name in pipe.all_outputs():
        catalog[name] = KeptDataset(copy_mode="assign")
    SequentialRunner().run(pipe, catalog)
    return {name: catalog[name].load() for name in pipe.all_outputs()}
