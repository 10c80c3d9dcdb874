"""The Kedro pipeline runs end to end with the project's catalog entries and parameters."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml
from kedro.io import DataCatalog
from kedro.runner import SequentialRunner

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.pipelines.efficiency_map.pipeline import create_pipeline
from onroad.pipelines.efficiency_map.state import COMPARISON_COLUMNS, MAP_COLUMNS
from onroad.project_config import PROJECT_ROOT, project_parameters


def _catalog(tmp_path: Path, pipeline, inputs: dict) -> DataCatalog:
    text = (PROJECT_ROOT / "conf/base/catalog_efficiency_map.yml").read_text()
    config = yaml.safe_load(text.replace("filepath: data/", f"filepath: {tmp_path}/data/"))
    catalog = DataCatalog.from_config(config)
    params = project_parameters()
    for name in pipeline.inputs():
        if name.startswith("params:"):
            value = params
            for key in name.removeprefix("params:").split("."):
                value = value[key]
            catalog[name] = value
    for name, value in inputs.items():
        catalog[name] = value
    return catalog


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, synthetic_primary):
    primary, vehicle, reference = synthetic_primary
    tmp = tmp_path_factory.mktemp("em_run")
    pipeline = create_pipeline()
    catalog = _catalog(
        tmp, pipeline,
        {"drives_primary": primary, "vehicle": vehicle, "campaign_reference": reference},
    )
    SequentialRunner().run(pipeline, catalog)
    return tmp / "data"


def _newest(path: Path) -> Path:
    versions = sorted(path.iterdir())
    assert versions, f"no version under {path}"
    return versions[-1] / path.name


def test_one_namespace_per_declared_case():
    pipe = create_pipeline()
    names = {n.name for n in pipe.nodes}
    for case in ("gear1_motoring", "gear2_motoring", "gear1_regen", "gear2_regen"):
        assert f"efficiency_map.{case}.select_gear_samples" in names
        assert f"efficiency_map.{case}.build_high_fidelity_grid" in names
    assert {"drives_primary", "vehicle", "campaign_reference"} <= set(pipe.inputs())
    assert "efficiency_map.gear1_regen.efficiency_map" in pipe.outputs()


def test_maps_written_as_versioned_contract_csv(run_dir):
    for case in ("gear1_motoring", "gear2_motoring", "gear1_regen", "gear2_regen"):
        table = pd.read_csv(_newest(run_dir / f"06_models/efficiency_map/{case}.csv"))
        assert list(table.columns) == list(MAP_COLUMNS) and len(table) > 100
        EfficiencyLookup.from_table(table, name=case)  # the cycle simulation's reader


def test_comparison_table_and_figures(run_dir):
    comp = pd.read_csv(_newest(run_dir / "08_reporting/efficiency_map_comparison.csv"))
    assert list(comp.columns) == list(COMPARISON_COLUMNS)
    assert comp[["gear", "direction"]].values.tolist() == [[1, "motoring"], [2, "motoring"]]
    assert (comp["mae_pct_points"] < 1.5).all() and (comp["n_points"] > 20).all()
    report = run_dir / "08_reporting/efficiency_map"
    for kind in ("contours", "difference", "points", "coverage"):
        assert _newest(report / f"gear1_motoring_{kind}.html").stat().st_size > 10_000
    under = pd.read_csv(_newest(report / "gear2_regen_under_covered.csv"))
    assert {"motor_speed_rpm", "motor_torque_nm", "n_samples"} <= set(under.columns)
