"""Wiring of the ``cycle_simulation`` pipeline: driving cycles and drive replays.

The estimates it reads are declared once, by case, in :class:`.inputs.EstimateLinks` (the
case registry's links); which of them each drive mode uses is decided from the data
(:func:`.inputs.choose_runs`: coastdown, else constant speed, else the reference, else skip)
and written to ``cycle_simulation.inputs_used``.
"""

from __future__ import annotations

from typing import Any

from kedro.pipeline import Node, Pipeline

from onroad import project_config
from onroad.cases import CaseRegistry
from onroad.pipelines.cycle_simulation.inputs import EstimateLinks, choose_runs
from onroad.pipelines.efficiency_map.pipeline import power_calibration_node
from onroad.pipelines.cycle_simulation.nodes import (
    compare_parameter_sets,
    cycle_energy_table,
    cycle_table,
    load_cycles,
    replay_drives,
    simulate_cycles,
)
from onroad.reporting.cycle_figures import (
    cycle_energy_figure,
    cycle_timeseries_figure,
    drive_replay_figure,
)

S = "cycle_simulation"


def choose_cycle_runs(campaign_cases: dict, estimated: dict, campaign_reference: dict,
                      vehicle: dict, road_load_sources: list[str], road_load_at: str = "reference"):
    """One run per drive mode of the campaign and the table of the inputs each uses
    (``road_load_at``: ``reference`` conditions where an estimate has them, or ``as_driven``)."""
    if road_load_at not in ("reference", "as_driven"):
        raise ValueError(f"cycle_simulation.road_load_at must be reference or as_driven, got "
                         f"{road_load_at!r} (conf/base/parameters_cycle_simulation.yml)")
    return choose_runs(campaign_cases, estimated, campaign_reference, vehicle, road_load_sources,
                       road_load_at == "reference")


def create_pipeline(registry: CaseRegistry | None = None, **kwargs: Any) -> Pipeline:
    registry = registry or project_config.case_registry()
    links = EstimateLinks(registry)
    nodes = [
        Node(links.node_function(), ["campaign_cases", *links.inputs],
             f"{S}.estimated_parameters", name="collect_estimated_parameters"),
        Node(choose_cycle_runs,
             ["campaign_cases", f"{S}.estimated_parameters", "campaign_reference", "vehicle",
              f"params:{S}.road_load_sources", f"params:{S}.road_load_at"],
             [f"{S}.runs", f"{S}.inputs_used"], name="choose_runs"),
        Node(load_cycles, [f"{S}.cycle_files", f"params:{S}.cycles"], f"{S}.cycles",
             name="load_cycles"),
        Node(cycle_table, f"{S}.cycles", f"{S}.cycle_table", name="describe_cycles"),
        Node(simulate_cycles,
             [f"{S}.cycles", f"{S}.runs", "vehicle", f"params:{S}.simulation",
              f"params:{S}.parameter_sets", "campaign_cases", f"{S}.regen_blending"],
             [f"{S}.cycle_energy_details", f"{S}.time_series"], name="simulate_cycles"),
        Node(cycle_energy_table, f"{S}.cycle_energy_details", "cycle_energy",
             name="cycle_energy_table"),
        Node(compare_parameter_sets,
             [f"{S}.cycle_energy_details", f"params:{S}.variation_sets"],
             [f"{S}.comparison", f"{S}.parameter_variation"], name="compare_parameter_sets"),
        Node(cycle_energy_figure, [f"{S}.comparison", f"{S}.parameter_variation"],
             f"{S}.energy_figure", name="plot_cycle_energy"),
        Node(cycle_timeseries_figure, [f"{S}.time_series", f"params:{S}.figures"],
             f"{S}.timeseries_figure", name="plot_cycle_timeseries"),
        Node(replay_drives,
             ["drives_primary", "vehicle", f"{S}.estimated_parameters", f"{S}.runs",
              f"params:{S}.simulation", f"params:{S}.replay", "campaign_cases", "drives_meta",
              "power_calibration", "ingestion_report"],
             ["drive_replay", f"{S}.drive_replay_details", f"{S}.drive_replay_summary",
              f"{S}.regen_blending"],
             name="replay_drives"),
        Node(drive_replay_figure, f"{S}.drive_replay_details", f"{S}.replay_figure",
             name="plot_drive_replay"),
        power_calibration_node(),
    ]
    return Pipeline(nodes)
