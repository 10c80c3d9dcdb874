"""The cycle_simulation Kedro pipeline on synthetic inputs (real DataCatalog, real datasets)."""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import pandas as pd
import pytest
from kedro.io import DataCatalog, MemoryDataset
from kedro.runner import SequentialRunner
from kedro_datasets.pandas import CSVDataset, ParquetDataset
from kedro_datasets.partitions import PartitionedDataset

from .cs_synthetic import (
    campaign_cases,
    campaign_reference,
    estimated_parameters,
    make_vehicle,
    synthetic_primary,
)
from onroad.cases import CaseRegistry
from onroad.pipelines.cycle_simulation.inputs import EstimateLinks
from onroad.pipelines.cycle_simulation.nodes import CYCLE_ENERGY_COLUMNS, DRIVE_REPLAY_COLUMNS
from onroad.pipelines.cycle_simulation.pipeline import create_pipeline
from onroad.project_config import project_parameters
from onroad.simulation.cycles import CycleFileError

CYCLES_DIR = Path(__file__).resolve().parents[2] / "data" / "01_raw" / "cycles"


@functools.lru_cache(maxsize=1)
def _conf() -> dict:
    return project_parameters()["cycle_simulation"]


def _project_params() -> dict:
    return copy.deepcopy(_conf())


def _flatten(prefix: str, value, out: dict) -> None:
    out[prefix] = value
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}.{k}", v, out)


NOT_ESTIMATED = {"status": "not_estimated", "reason": "not in this fixture"}


def _link_values(est: dict, n_gears: int) -> dict:
    """The outputs of the estimating pipelines that ``est`` stands for, by dataset name."""
    out = {}
    for kind, key, ds in EstimateLinks(CaseRegistry.for_vehicle(n_gears)).links:
        if kind == "road_load":
            model = est["road_load"].get(key)
            out[ds] = {**model, "status": "estimated"} if model else NOT_ESTIMATED
        elif kind in ("map", "map_status"):
            gear, direction = key
            table = est[direction].get(gear)
            if kind == "map":
                out[ds] = table if table is not None else pd.DataFrame()
            else:
                out[ds] = {"status": "estimated"} if table is not None else NOT_ESTIMATED
        elif kind == "shift_boundary":
            out[ds] = est["shift_boundary"].get(key, pd.DataFrame())
        else:
            out[ds] = est["downshift_rule"].get(key, NOT_ESTIMATED)
    return out


def _catalog(tmp_path, n_gears=2, reference=True, estimated=None, params_patch=None,
             cycles=("udds", "hwfet"), replay=False, modes=("normal", "sport")):
    folder = tmp_path / "cycles"
    folder.mkdir(exist_ok=True)
    for c in cycles:
        (folder / f"{c}.csv").write_text((CYCLES_DIR / f"{c}.csv").read_text())
    params = copy.deepcopy(_project_params())
    params["figures"]["cycles"] = list(cycles)
    for k, v in (params_patch or {}).items():
        params[k] = v
    # the synthetic vehicle regenerates every braking force at any deceleration (conftest)
    params["replay"]["blending"]["above_observed_decel"] = "constant_share"
    est = estimated or estimated_parameters(n_gears)
    drives = synthetic_primary(2) if replay else synthetic_primary(2).iloc[:0]
    feed = {
        "vehicle": make_vehicle(n_gears),
        "campaign_reference": campaign_reference(n_gears) if reference else
        {"road_load": {}, "efficiency": {}, "shift_strategy": None},
        "drives_primary": drives,
        "campaign_cases": campaign_cases(modes),
        "drives_meta": {},
        "ingestion_report": pd.DataFrame({"drive": ["drive_000"], "signals_missing": [""]}),
        **_link_values(est, n_gears),
    }
    flat: dict = {}
    _flatten("cycle_simulation", params, flat)
    # the campaign's power calibration (its node is part of the pipeline): the production block
    flat["efficiency_map.defaults.select_gear_samples"] = copy.deepcopy(
        project_parameters()["efficiency_map"]["defaults"]["select_gear_samples"])
    out = tmp_path / "out"
    catalog = DataCatalog({
        "cycle_simulation.cycle_files": PartitionedDataset(
            path=str(folder), dataset=CSVDataset, filename_suffix=".csv"),
        "cycle_simulation.parameter_variation": CSVDataset(
            filepath=str(out / "variation.csv"), save_args={"index": False}),
        "cycle_simulation.cycle_energy_details": CSVDataset(
            filepath=str(out / "details.csv"), save_args={"index": False}),
        "cycle_simulation.time_series": ParquetDataset(filepath=str(out / "series.parquet")),
    })
    for k, v in {**feed, **{f"params:{k}": v for k, v in flat.items()}}.items():
        catalog[k] = MemoryDataset(v, copy_mode="assign")
    catalog._test_n_gears = n_gears
    return catalog, params


def _run(catalog, params):
    pipe = create_pipeline(registry=CaseRegistry.for_vehicle(catalog._test_n_gears))
    out = SequentialRunner().run(pipe, catalog)
    return {k: (v.load() if hasattr(v, "load") else v) for k, v in out.items()}


def test_pipeline_runs_every_cycle_mode_and_parameter_set(tmp_path):
    catalog, params = _catalog(tmp_path, replay=True)
    out = _run(catalog, params)
    energy = out["cycle_energy"]
    assert list(energy.columns) == list(CYCLE_ENERGY_COLUMNS)
    assert len(energy) == 2 * 2 * len(params["parameter_sets"])
    assert set(energy["drive_mode"]) == {"normal", "sport"}
    e = energy.set_index(["cycle", "drive_mode", "parameter_set"])["kwh_per_100km"]
    seed = e.xs("seed_reference", level="parameter_set")
    assert seed.between(8, 30).all()  # the seed's set-up: no regeneration
    regen = e.xs("reference", level="parameter_set")
    assert (regen < seed).all() and (regen > 0.3 * seed).all()  # regeneration gives some back
    # estimated == reference in this fixture (same truth): Table 5.11 differences vanish,
    # with the campaign's regeneration and in the seed's set-up
    variation = catalog["cycle_simulation.parameter_variation"].load()
    assert set(variation["varied_parameter"]) == {"all", "road_load", "efficiency_map",
                                                  "shift_strategy", "all_seed_setup"}
    assert variation["mean_abs_diff_pct"].max() < 0.05
    base = variation.set_index("varied_parameter")["baseline"]
    assert base["all"] == "reference" and base["all_seed_setup"] == "seed_reference"
    details = catalog["cycle_simulation.cycle_energy_details"].load()
    on = details.groupby("parameter_set")["regeneration"].first()
    assert on["estimated"] and not on["seed_estimated"] and not on["seed_reference"]
    assert details.loc[details["regeneration"], "notes"].str.contains("brake blending").all()
    replay = out["drive_replay"]
    assert list(replay.columns) == list(DRIVE_REPLAY_COLUMNS)
    assert replay["error_pct"].abs().max() < 1.0
    assert "cycle_simulation.energy_figure" in out and "cycle_simulation.timeseries_figure" in out


def test_table_5_11_isolates_the_varied_parameter(tmp_path):
    est = estimated_parameters(rl_scale=1.08)
    catalog, params = _catalog(tmp_path, estimated=est)
    _run(catalog, params)
    v = catalog["cycle_simulation.parameter_variation"].load().set_index("varied_parameter")
    assert v.loc["road_load", "mean_abs_diff_pct"] > 2.0
    assert v.loc["efficiency_map", "mean_abs_diff_pct"] < 0.05
    assert v.loc["shift_strategy", "mean_abs_diff_pct"] < 0.05
    assert v.loc["all", "mean_abs_diff_pct"] == pytest.approx(v.loc["road_load", "mean_abs_diff_pct"], rel=0.02)


def test_single_speed_vehicle_runs_without_code_change(tmp_path):
    est = estimated_parameters(1)
    est["shift_boundary"] = {m: pd.DataFrame(columns=["direction", "vehicle_speed_kmh", "motor_torque_nm"])
                             for m in est["shift_boundary"]}
    catalog, params = _catalog(tmp_path, n_gears=1, estimated=est, replay=True)
    out = _run(catalog, params)
    series = catalog["cycle_simulation.time_series"].load()
    assert set(series["gear"]) == {1}
    assert len(out["cycle_energy"]) > 0 and len(out["drive_replay"]) == 2


def test_campaign_without_reference_gives_estimated_only(tmp_path):
    catalog, params = _catalog(tmp_path, reference=False)
    out = _run(catalog, params)
    assert set(out["cycle_energy"]["parameter_set"]) == {"estimated", "seed_estimated"}
    assert catalog["cycle_simulation.parameter_variation"].load().empty


def test_regen_on_with_reference_motoring_map_only_is_documented(tmp_path):
    sim = _project_params()["simulation"]
    sim["regeneration"]["enabled"] = True
    catalog, params = _catalog(tmp_path, params_patch={"simulation": sim})
    _run(catalog, params)
    details = catalog["cycle_simulation.cycle_energy_details"].load()
    ref = details[details["parameter_set"] == "reference"]
    assert ref["regeneration"].all()
    assert ref["notes"].str.contains("mirrored").all()
    assert (ref["regen_kwh"] < 0).all()


def test_a_cycle_listed_but_missing_is_a_clear_error(tmp_path):
    catalog, params = _catalog(tmp_path, params_patch={"cycles": ["udds", "nope"]})
    with pytest.raises(Exception, match="nope"):
        _run(catalog, params)


def test_an_mph_cycle_in_the_folder_is_converted(tmp_path):
    catalog, params = _catalog(tmp_path, cycles=("udds",))
    kmh = pd.read_csv(CYCLES_DIR / "udds.csv")
    pd.DataFrame({"time_s": kmh["time_s"], "speed_mph": kmh["speed_kmh"] / 1.609344}).to_csv(
        tmp_path / "cycles" / "udds_mph.csv", index=False)
    out = _run(catalog, params)
    e = out["cycle_energy"].set_index(["cycle", "drive_mode", "parameter_set"])["energy_kwh"]
    assert e[("udds_mph", "normal", "estimated")] == pytest.approx(e[("udds", "normal", "estimated")], rel=1e-9)
    (tmp_path / "cycles" / "bad.csv").write_text("time_s,speed\n0,0\n1,1\n")
    with pytest.raises(Exception, match="bad"):
        _run(*_catalog(tmp_path, cycles=("udds",)))
    assert issubclass(CycleFileError, ValueError)


def test_figures_offer_every_cycle_and_mode(tmp_path):
    catalog, params = _catalog(tmp_path)
    out = _run(catalog, params)
    fig = out["cycle_simulation.timeseries_figure"]
    labels = [b["label"] for b in fig.layout.updatemenus[0].buttons]
    assert labels == ["udds / normal", "udds / sport", "hwfet / normal", "hwfet / sport"]
    assert {t.name for t in fig.data} == {"reference", "estimated"}
    energy = out["cycle_simulation.energy_figure"]
    assert len(energy.data) == 5 * 2  # five varied parameters (with the seed's set-up) x two modes
