"""Wiring of the ``reporting`` pipeline: the campaign report from the results of the run.

The shape comes from conf, like the pipelines it reports on: one part node per road-load case,
efficiency-map case, drive mode and sweep (``reporting.<namespace>.render_*``), one node per
section (``reporting.build_<section>_section``) and the page (``reporting.build_campaign_report``
-> ``campaign_report``, ``data/08_reporting/campaign_report.html``). Every input is a persisted
result of the default pipeline (so ``kedro run --pipeline=reporting`` works after a run); sweep
results, which the default run does not make, are read through ``reporting.sweeps.<name>.*``
datasets that load ``None`` when the sweep has not been run.
"""

from __future__ import annotations

import warnings
from typing import Any

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.reporting import nodes as n
from onroad.project_config import project_parameters

NS = "reporting"
SWEEP_RESULTS = ("anova", "level_statistics", "selection", "selected")


def _cases(params: dict[str, Any], section: str, default: list[str] | None = None) -> list[str]:
    """Cases of ``section`` by the rule of :func:`onroad.project_config.cases`, from
    already-loaded parameters (the configuration is read once per build)."""
    from onroad.pipelines.rlc_common import declared_cases

    return declared_cases(params, section) or list(default or [])


def road_load_namespaces(params: dict[str, Any] | None = None) -> list[str]:
    """Every road-load model the rlc pipelines build (cases, compounds), from conf; the same
    rule as ``onroad.pipelines.rlc_constant_speed.pipeline.model_names``."""
    from onroad.pipelines.rlc_coastdown.pipeline import compound_specs

    params = project_parameters() if params is None else params
    names = [f"rlc_coastdown.{c}" for c in _cases(params, "rlc_coastdown")]
    names += [f"rlc_coastdown.{c}" for c in compound_specs(params)]
    names += [f"rlc_constant_speed.{c}" for c in _cases(params, "rlc_constant_speed")]
    return names


def gear_modes(params: dict[str, Any] | None = None) -> list[str]:
    """The drive modes of the gear_strategy pipeline (its default when conf declares none)."""
    from onroad.pipelines.gear_strategy.pipeline import DEFAULT_MODES

    params = project_parameters() if params is None else params
    return _cases(params, "gear_strategy", default=DEFAULT_MODES)


def _road_load_nodes(params: dict[str, Any]) -> list[Node]:
    names = road_load_namespaces(params)
    nodes = [
        Node(n.road_load_case_node(ns),
             [f"{ns}.road_load", f"{ns}.points", f"{ns}.comparison", f"{ns}.funnel",
              "campaign_reference"],
             f"{NS}.{ns}.report_part", name="render_road_load_case", namespace=f"{NS}.{ns}",
             tags=["reporting"])
        for ns in names
    ]
    nodes.append(Node(n.build_road_load_section,
                      ["campaign_reference", *(f"{NS}.{ns}.report_part" for ns in names)],
                      f"{NS}.road_load_section", name="build_road_load_section", namespace=NS,
                      tags=["reporting"]))
    return nodes


def _efficiency_nodes(params: dict[str, Any]) -> list[Node]:
    names = [f"efficiency_map.{c}" for c in _cases(params, "efficiency_map")]
    if not names:
        return [Node(n.missing_section("efficiency_map", "Efficiency maps",
                                       "no efficiency-map case is declared in "
                                       "conf/base/parameters_efficiency_map.yml"),
                     None, f"{NS}.efficiency_map_section", name="build_efficiency_map_section",
                     namespace=NS)]
    nodes = [
        Node(n.efficiency_case_node(ns),
             [f"{ns}.efficiency_map", f"{ns}.comparison_points", f"{ns}.coverage_map",
              "campaign_reference"],
             f"{NS}.{ns}.report_part", name="render_efficiency_map_case", namespace=f"{NS}.{ns}",
             tags=["reporting"])
        for ns in names
    ]
    nodes.append(Node(n.build_efficiency_map_section,
                      ["efficiency_map_comparison", *(f"{NS}.{ns}.report_part" for ns in names)],
                      f"{NS}.efficiency_map_section", name="build_efficiency_map_section",
                      namespace=NS, tags=["reporting"]))
    return nodes


def _gear_nodes(params: dict[str, Any]) -> list[Node]:
    modes = gear_modes(params)
    if not modes:
        return [Node(n.missing_section("gear_strategy", "Gear strategy", "no drive mode is "
                                       "declared in conf/base/parameters_gear_strategy.yml"),
                     None, f"{NS}.gear_strategy_section", name="build_gear_strategy_section",
                     namespace=NS)]
    nodes = []
    for mode in modes:
        ns = f"gear_strategy.{mode}"
        nodes.append(Node(n.gear_mode_node(mode),
                          [f"{ns}.shift_boundary", f"{ns}.shift_boundary_domains",
                           f"{ns}.downshift_rule", f"{ns}.gear_domains", "campaign_reference"],
                          f"{NS}.{ns}.report_part", name="render_gear_strategy_mode",
                          namespace=f"{NS}.{ns}", tags=["reporting"]))
    nodes.append(Node(n.build_gear_strategy_section,
                      ["vehicle", "gear_strategy_comparison",
                       *(f"{NS}.gear_strategy.{m}.report_part" for m in modes)],
                      f"{NS}.gear_strategy_section", name="build_gear_strategy_section",
                      namespace=NS, tags=["reporting"]))
    return nodes


def _cycle_nodes(params: dict[str, Any]) -> list[Node]:
    block = params.get("cycle_simulation") or {}
    s = "cycle_simulation"
    if not (block.get("runs") or {}):
        why = "no run is declared in conf/base/parameters_cycle_simulation.yml"
        return [
            Node(n.missing_section("cycle_simulation", "Cycle simulation", why), None,
                 f"{NS}.cycle_simulation_section", name="build_cycle_simulation_section",
                 namespace=NS),
            Node(n.missing_section("drive_replay", "Drive replay validation", why), None,
                 f"{NS}.drive_replay_section", name="build_drive_replay_section", namespace=NS),
        ]
    nodes = [Node(n.build_cycle_simulation_section,
                  ["cycle_energy", f"{s}.cycle_table", f"{s}.comparison",
                   f"{s}.parameter_variation", f"{s}.time_series",
                   f"params:{NS}.cycle_simulation"],
                  f"{NS}.cycle_simulation_section", name="build_cycle_simulation_section",
                  namespace=NS, tags=["reporting"])]
    if (block.get("replay") or {}).get("enabled", True):
        nodes.append(Node(n.build_drive_replay_section,
                          ["drive_replay", f"{s}.drive_replay_details"],
                          f"{NS}.drive_replay_section", name="build_drive_replay_section",
                          namespace=NS, tags=["reporting"]))
    else:
        nodes.append(Node(n.missing_section("drive_replay", "Drive replay validation",
                                            "replay is disabled (cycle_simulation.replay.enabled)"),
                          None, f"{NS}.drive_replay_section", name="build_drive_replay_section",
                          namespace=NS))
    return nodes


def _sweeps_built() -> set[str]:
    """Outputs of the sweeps pipeline as it builds from conf (sweeps it cannot build are
    skipped there with a warning)."""
    from onroad.pipelines.sweeps.pipeline import create_pipeline as sweeps_pipeline

    return set(sweeps_pipeline().all_outputs())


def _sweep_nodes(params: dict[str, Any], sweeps_in_run: bool) -> list[Node]:
    names = _cases(params, "sweeps")
    built = _sweeps_built() if sweeps_in_run else set()
    nodes = []
    for name in names:
        in_run = all(f"sweeps.{name}.{r}" in built for r in SWEEP_RESULTS)
        prefix = f"sweeps.{name}" if in_run else f"{NS}.sweeps.{name}"
        nodes.append(Node(n.sweep_node(name),
                          [*(f"{prefix}.{r}" for r in SWEEP_RESULTS), f"params:sweeps.{name}",
                           f"params:{NS}.sweeps"],
                          f"{NS}.sweeps.{name}.report_part", name="render_sweep",
                          namespace=f"{NS}.sweeps.{name}", tags=["reporting"]))
    nodes.append(Node(n.build_sweeps_section,
                      [f"{NS}.sweeps.{name}.report_part" for name in names] or None,
                      f"{NS}.sweeps_section", name="build_sweeps_section", namespace=NS,
                      tags=["reporting"]))
    return nodes


SECTIONS = ("overview", "road_load", "efficiency_map", "gear_strategy", "cycle_simulation",
            "drive_replay", "sweeps")


def create_pipeline(**kwargs: Any) -> Pipeline:
    """The reporting pipeline for the cases declared in conf.

    Keyword Args:
        sweeps_in_run: read the sweep results from the sweeps pipeline's own outputs
            (``sweeps.<name>.anova`` ...) instead of the absence-tolerant
            ``reporting.sweeps.<name>.*`` datasets, for every sweep the sweeps pipeline builds;
            use it when the sweeps run in the same ``kedro run`` (the ``all`` pipeline), so
            the report waits for them.
    """
    params = project_parameters()
    with warnings.catch_warnings():  # the namespaced dataset names are dotted on purpose
        warnings.filterwarnings("ignore", message=".*contain '.' characters.*")
        return Pipeline(_nodes(params, bool(kwargs.get("sweeps_in_run", False))))


def _nodes(params: dict[str, Any], sweeps_in_run: bool) -> list[Node]:
    return [
        Node(n.extract_gnss_tracks, ["drives_primary", f"params:{NS}.overview"],
             f"{NS}.gnss_tracks", name="extract_gnss_tracks", namespace=NS, tags=["reporting"]),
        Node(n.build_overview_section,
             ["ingestion_report", "drives_meta", "vehicle", f"{NS}.gnss_tracks"],
             f"{NS}.overview_section", name="build_overview_section", namespace=NS,
             tags=["reporting"]),
        *_road_load_nodes(params),
        *_efficiency_nodes(params),
        *_gear_nodes(params),
        *_cycle_nodes(params),
        *_sweep_nodes(params, sweeps_in_run),
        Node(n.build_campaign_report,
             ["vehicle", "params:raw_dir", f"params:{NS}.page",
              *(f"{NS}.{s}_section" for s in SECTIONS)],
             ["campaign_report", f"{NS}.headlines"], name="build_campaign_report", namespace=NS,
             tags=["reporting"]),
    ]
