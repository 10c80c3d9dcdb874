"""The ingestion DAG as kedro-viz shows it: KDD-step node names and tags, layered datasets,
free inputs only from the raw campaign and the parameters."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from onroad.pipelines.ingestion import create_pipeline
from onroad.stages import KDD_STEPS

CONF = Path(__file__).resolve().parents[2] / "conf" / "base"
EXPECTED_NODES = {
    "validate_vehicle", "read_drive_metadata", "validate_reference", "discover_drives",
    "decode_recordings", "read_decoded_tables", "collect_decoded_signals", "read_imu_exports",
    "estimate_clock_offsets", "align_imu", "resample_to_time_base", "derive_signals",
    "build_ingestion_report", "plot_ingestion_report",
}
SHARED = {"vehicle", "drives_meta", "campaign_reference", "drives_primary", "ingestion_report"}


def _catalog() -> dict:
    out = {}
    for name in ("catalog.yml", "catalog_ingestion.yml"):
        out.update(yaml.safe_load((CONF / name).read_text()))
    return out


def test_node_names_are_kdd_steps():
    pipe = create_pipeline()
    assert {n.name for n in pipe.nodes} == EXPECTED_NODES
    for node in pipe.nodes:
        assert len(node.tags & set(KDD_STEPS)) == 1, node.name


def test_shared_outputs_and_free_inputs():
    pipe = create_pipeline()
    assert SHARED <= pipe.all_outputs()
    free = pipe.inputs()
    assert all(x.startswith("raw_") or x.startswith("params:") for x in free), free
    assert {"params:raw_dir", "params:ingestion.clock", "params:ingestion.resample"} <= free


def test_persisted_datasets_have_layers_and_versions():
    catalog = _catalog()
    pipe = create_pipeline()
    for name in pipe.all_outputs() | pipe.inputs():
        if name.startswith("params:") or name not in catalog:
            continue
        entry = catalog[name]
        assert entry["metadata"]["kedro-viz"]["layer"], name
        if not name.startswith("raw_") and "MemoryDataset" not in entry["type"]:
            assert entry.get("versioned") is True, name
    for name in SHARED - {"ingestion_report"}:
        assert name in yaml.safe_load((CONF / "catalog.yml").read_text())
    assert catalog["ingestion_report"]["filepath"] == "data/03_primary/ingestion_report.csv"
    assert catalog["drives_primary"]["filepath"] == "data/03_primary/drives_primary.parquet"
    for name, entry in catalog.items():
        if name.startswith("raw_"):
            path = entry.get("filepath") or entry.get("path")
            assert path.startswith("${runtime_params:raw_dir, data/01_raw/sample_campaign}"), name


@pytest.mark.slow
def test_kedro_viz_build_shows_the_ingestion_dag(tmp_path):
    """``kedro viz build`` (headless) over a copy of the project: the ingestion pipeline's
    task nodes are the KDD steps and every dataset has a layer."""
    import json
    import os
    import subprocess
    import sys

    from ingestion_testlib import make_project

    project = make_project(tmp_path)
    kedro = Path(sys.executable).with_name("kedro")
    env = {**os.environ, "KEDRO_DISABLE_TELEMETRY": "true"}
    proc = subprocess.run([str(kedro), "viz", "build"], cwd=project, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    api = json.loads((project / "build" / "api" / "pipelines" / "ingestion").read_text())
    tasks = {n["name"] for n in api["nodes"] if n["type"] == "task"}
    assert tasks == EXPECTED_NODES
    data = [n for n in api["nodes"] if n["type"] == "data"]
    assert all(n.get("layer") for n in data), [n["name"] for n in data if not n.get("layer")]
