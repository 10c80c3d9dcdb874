"""Wiring of the ``cycle_simulation`` pipeline: driving cycles and drive replays.

Shape from conf (``parameters_cycle_simulation.yml``): one namespace ``cycle_simulation.<run>``
per declared run (drive mode), and the estimated inputs (road-load cases, efficiency-map cases,
shift strategies) that the runs and the replay name.
"""

from __future__ import annotations

import re
from typing import Any

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.cycle_simulation.nodes import (
    EstimatedInputs,
    build_parameter_sets,
    combine_cycle_energy,
    combine_time_series,
    compare_parameter_sets,
    cycle_table,
    load_cycles,
    replay_drives,
    simulate_cycles,
)
from onroad.project_config import cases, project_parameters
from onroad.reporting.cycle_figures import (
    cycle_energy_figure,
    cycle_timeseries_figure,
    drive_replay_figure,
)

SECTION = "cycle_simulation"
_MAP_CASE = re.compile(r"^gear\d+_(motoring|regen)$")
DEFAULT_MAP_CASES = ("gear1_motoring", "gear1_regen", "gear2_motoring", "gear2_regen")


def estimated_input_keys(params: dict[str, Any]) -> list[tuple[tuple[str, str], str]]:
    """``((kind, key), dataset name)`` of every estimated input the runs and the replay need."""
    est = params.get("estimated_inputs") or {}
    runs = params.get("runs") or {}
    replay = params.get("replay") or {}
    if replay.get("enabled", True):
        runs = {**runs, **(replay.get("runs") or {})}
    rl_cases = [r["road_load"] for r in runs.values() if r.get("road_load")]
    if replay.get("enabled", True):
        rl_cases += list((replay.get("road_load_by_suspension") or {}).values())
    map_cases = est.get("efficiency_map_cases")
    if map_cases is None:
        map_cases = [c for c in cases("efficiency_map") if _MAP_CASE.match(c)] or list(
            DEFAULT_MAP_CASES
        )
    modes = [
        r["shift_strategy"] for r in runs.values()
        if r.get("shift_strategy") and r.get("hold_gear") is None
    ]
    keys: list[tuple[tuple[str, str], str]] = []
    for case in dict.fromkeys(rl_cases):
        keys.append((("road_load", case), est["road_load_dataset"].format(case=case)))
    for case in dict.fromkeys(map_cases):
        keys.append((("efficiency_map", case), est["efficiency_map_dataset"].format(case=case)))
    for mode in dict.fromkeys(modes):
        keys.append((("shift_boundary", mode), est["shift_boundary_dataset"].format(mode=mode)))
        keys.append((("downshift_rule", mode), est["downshift_rule_dataset"].format(mode=mode)))
    return keys


def _run_pipeline(run: str) -> Pipeline:
    return Pipeline(
        [
            Node(
                build_parameter_sets,
                inputs=["vehicle", "campaign_reference", f"{SECTION}.estimated_parameters",
                        "params:run", "params:simulation", "params:parameter_sets"],
                outputs="parameter_sets",
                name="build_parameter_sets",
            ),
            Node(
                simulate_cycles,
                inputs=[f"{SECTION}.cycles", "parameter_sets", "params:run"],
                outputs=["cycle_energy", "time_series"],
                name="simulate_cycles",
            ),
        ],
        namespace=f"{SECTION}.{run}",
        inputs={"vehicle", "campaign_reference", f"{SECTION}.estimated_parameters",
                f"{SECTION}.cycles"},
        parameters={
            "params:run": f"params:{SECTION}.runs.{run}",
            "params:simulation": f"params:{SECTION}.simulation",
            "params:parameter_sets": f"params:{SECTION}.parameter_sets",
        },
    )


def create_pipeline(**kwargs: Any) -> Pipeline:
    """The pipeline for the runs declared in conf (``kwargs["parameters"]``: the
    ``cycle_simulation`` parameter block to use instead, e.g. in tests)."""
    params = kwargs.get("parameters") or project_parameters().get(SECTION) or {}
    runs = list((params.get("runs") or {}).keys())
    if not runs:
        return Pipeline([])
    keys = estimated_input_keys(params)
    s = SECTION
    nodes = [
        Node(
            EstimatedInputs([k for k, _ in keys]),
            inputs=[ds for _, ds in keys],
            outputs=f"{s}.estimated_parameters",
            name="collect_estimated_parameters",
        ),
        Node(load_cycles, [f"{s}.cycle_files", f"params:{s}.cycles"], f"{s}.cycles",
             name="load_cycles"),
        Node(cycle_table, f"{s}.cycles", f"{s}.cycle_table", name="describe_cycles"),
        Node(
            combine_cycle_energy,
            inputs=[f"{s}.{r}.cycle_energy" for r in runs],
            outputs=["cycle_energy", f"{s}.cycle_energy_details"],
            name="combine_cycle_energy",
        ),
        Node(combine_time_series, [f"{s}.{r}.time_series" for r in runs], f"{s}.time_series",
             name="combine_time_series"),
        Node(
            compare_parameter_sets,
            inputs=[f"{s}.cycle_energy_details", f"params:{s}.variation_sets"],
            outputs=[f"{s}.comparison", f"{s}.parameter_variation"],
            name="compare_parameter_sets",
        ),
        Node(cycle_energy_figure, [f"{s}.comparison", f"{s}.parameter_variation"],
             f"{s}.energy_figure", name="plot_cycle_energy"),
        Node(cycle_timeseries_figure, [f"{s}.time_series", f"params:{s}.figures"],
             f"{s}.timeseries_figure", name="plot_cycle_timeseries"),
    ]
    if (params.get("replay") or {}).get("enabled", True):
        nodes += [
            Node(
                replay_drives,
                inputs=["drives_primary", "vehicle", f"{s}.estimated_parameters",
                        f"params:{s}.runs", f"params:{s}.simulation", f"params:{s}.replay"],
                outputs=["drive_replay", f"{s}.drive_replay_details", f"{s}.drive_replay_summary"],
                name="replay_drives",
            ),
            Node(drive_replay_figure, f"{s}.drive_replay_details", f"{s}.replay_figure",
                 name="plot_drive_replay"),
        ]
    pipe = Pipeline(nodes)
    for r in runs:
        pipe = pipe + _run_pipeline(r)
    return pipe
