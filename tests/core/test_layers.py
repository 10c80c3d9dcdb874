"""Dataset layers follow the data flow, so kedro-viz can draw its layer bands.

kedro-viz drops every layer band of a pipeline when one node reads a dataset of a later layer
than one it writes (the layer order becomes cyclic). This checks every node of ``all``.
"""

import os
import re
from pathlib import Path

import pytest

PROJECT_ROOT = Path(__file__).resolve().parents[2]

ORDER = ["raw", "intermediate", "primary", "feature", "model_input", "models", "model_output",
         "reporting"]


@pytest.fixture(scope="module")
def catalog_and_pipeline():
    os.environ.setdefault("KEDRO_DISABLE_TELEMETRY", "true")
    from kedro.framework.project import pipelines
    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    bootstrap_project(PROJECT_ROOT)
    with KedroSession.create(project_path=PROJECT_ROOT) as session:

        yield session.load_context().catalog, pipelines["all"]


def _layer(catalog, name):
    md = getattr(catalog.get(name), "metadata", None) or {}
    return (md.get("kedro-viz") or {}).get("layer")


def test_every_dataset_has_a_known_layer_and_no_node_writes_backwards(catalog_and_pipeline):
    catalog, pipeline = catalog_and_pipeline
    backwards, missing = set(), set()
    for node in pipeline.nodes:
        ins = [i for i in node.inputs if not i.startswith("params:") and i != "parameters"]
        for out in node.outputs:
            lo = _layer(catalog, out)
            if lo not in ORDER:
                missing.add(out)
                continue
            for i in ins:
                li = _layer(catalog, i)
                if li not in ORDER:
                    missing.add(i)
                elif ORDER.index(li) > ORDER.index(lo):
                    backwards.add(f"{i} ({li}) -> {node.name} -> {out} ({lo})")
    assert not missing, f"datasets without a kedro-viz layer: {sorted(missing)[:20]}"
    assert not backwards, "layer order runs backwards:\n" + "\n".join(sorted(backwards)[:20])


def test_node_names_are_kdd_steps_under_their_namespace(catalog_and_pipeline):
    _, pipeline = catalog_and_pipeline
    names = {n.name for n in pipeline.nodes}
    for step in ("rlc_coastdown.low.select_coast_segments", "rlc_coastdown.low.fit_road_load",
                 "efficiency_map.gear1_motoring.select_gear_samples",
                 "gear_strategy.sport.fit_boundary_spline", "derive_signals"):
        assert step in names, step
    assert all(re.fullmatch(r"[a-z0-9_.]+", n) for n in names)
