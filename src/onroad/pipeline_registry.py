"""Explicit pipeline registry.

Kedro >= 1.5 loads pipelines selectively (``kedro run --pipeline=X`` imports only
``pipelines/X`` through ``find_pipelines``), which breaks composites built from it; so every
pipeline is imported here by name and the composites are assembled explicitly.
"""

from __future__ import annotations

from kedro.pipeline import Pipeline

from onroad.pipelines.rlc_constant_speed.pipeline import create_comparison_pipeline
from onroad.pipelines import (
    cycle_simulation,
    efficiency_map,
    gear_strategy,
    ingestion,
    reporting,
    rlc_coastdown,
    rlc_constant_speed,
    sample_data,
    sweeps,
)

ANALYSIS = (
    "rlc_coastdown",
    "rlc_constant_speed",
    "road_load_comparison",
    "efficiency_map",
    "gear_strategy",
)


def register_pipelines() -> dict[str, Pipeline]:
    """Every pipeline by name, plus ``__default__`` (ingestion -> algorithms -> simulation ->
    report) and ``all`` (default plus the sweeps). ``sample_data`` is never part of a
    composite: it writes the bundled campaign and runs on its own (``make run`` calls it when
    the sample is missing)."""
    pipes: dict[str, Pipeline] = {
        "sample_data": sample_data.create_pipeline(),
        "ingestion": ingestion.create_pipeline(),
        "rlc_coastdown": rlc_coastdown.create_pipeline(),
        "rlc_constant_speed": rlc_constant_speed.create_pipeline(),
        "road_load_comparison": create_comparison_pipeline(),
        "efficiency_map": efficiency_map.create_pipeline(),
        "gear_strategy": gear_strategy.create_pipeline(),
        "cycle_simulation": cycle_simulation.create_pipeline(),
        "sweeps": sweeps.create_pipeline(),
        "reporting": reporting.create_pipeline(),
    }
    default = Pipeline([])
    for name in ("ingestion", *ANALYSIS, "cycle_simulation", "reporting"):
        default = default + pipes[name]
    pipes["__default__"] = default
    # "all": the sweeps too, and a report that waits for them (reads their fresh outputs)
    analysis = Pipeline([])
    for name in ("ingestion", *ANALYSIS, "cycle_simulation"):
        analysis = analysis + pipes[name]
    pipes["all"] = analysis + pipes["sweeps"] + reporting.create_pipeline(sweeps_in_run=True)
    return pipes
