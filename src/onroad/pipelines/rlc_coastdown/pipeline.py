"""Wiring of the ``rlc_coastdown`` pipeline: one namespace per case declared in
``conf/base/parameters_rlc_coastdown.yml`` (``rlc_coastdown.<case>``), plus one compound
pipeline per entry of ``rlc_coastdown_compound`` whose two cases exist."""

from __future__ import annotations

from kedro.pipeline import Node, Pipeline

from onroad import project_config
from onroad.pipelines.rlc_coastdown.nodes import CHAIN, fit_road_load, merge_cases, pitch_correction_effect
from onroad.pipelines.rlc_common import (
    compare_with_references,
    declared_cases,
    estimate_uncertainty,
    funnel_table,
    points_table,
)
from onroad.reporting.road_load_figures import force_figure, pitch_figure, segments_figure
from onroad.stages import chain_nodes

SHARED_INPUTS = {"drives_primary", "vehicle", "campaign_reference"}


def evaluation_nodes(bins: str = "velocity_bins", fit: str = "road_load_fit") -> list[Node]:
    """Nodes after the chain: uncertainty -> ``road_load``, comparison, funnel, points, figure."""
    return [
        Node(estimate_uncertainty, [bins, fit, "params:estimate_uncertainty", "params:fit_road_load"],
             "road_load", name="estimate_uncertainty", tags=["evaluation"]),
        Node(compare_with_references, ["road_load", "campaign_reference"], "comparison",
             name="compare_with_references", tags=["evaluation"]),
        Node(points_table, [bins, "road_load"], "points", name="points_table", tags=["evaluation"]),
        Node(force_figure, ["points", "road_load", "campaign_reference"], "force_figure",
             name="force_figure", tags=["evaluation"]),
    ]


def case_pipeline(case: str) -> Pipeline:
    """The chain and its evaluation for one case, namespaced ``rlc_coastdown.<case>``."""
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"})
    nodes += evaluation_nodes()
    nodes += [
        Node(funnel_table, ["velocity_bins", "road_load_fit"], "funnel", name="filter_funnel",
             tags=["evaluation"]),
        Node(pitch_correction_effect,
             ["coast_smoothed", "params:choose_speed_signal", "params:trim_segments",
              "params:filter_by_derivative", "params:bin_by_speed", "params:compute_force", "vehicle"],
             "pitch_effect", name="pitch_correction_effect", tags=["evaluation"]),
        Node(segments_figure, ["coast_segments", "coast_filtered"], "segments_figure",
             name="segments_figure", tags=["evaluation"]),
        Node(pitch_figure, "pitch_effect", "pitch_figure", name="pitch_figure", tags=["evaluation"]),
    ]
    return Pipeline(nodes, namespace=f"rlc_coastdown.{case}", inputs=SHARED_INPUTS)


def compound_pipeline(name: str, low_speed_case: str, high_speed_case: str) -> Pipeline:
    """Seed section 5.1.3: ``low_speed_case`` below the switch speed, ``high_speed_case`` above,
    merged velocity bins refitted; namespace ``rlc_coastdown.<name>``, parameters from
    ``rlc_coastdown_compound.<name>``."""
    lo = f"rlc_coastdown.{low_speed_case}.velocity_bins"
    hi = f"rlc_coastdown.{high_speed_case}.velocity_bins"
    nodes = [
        Node(merge_cases, ["low_speed_bins", "high_speed_bins", "params:merge_cases"],
             "velocity_bins", name="merge_cases",
             tags=["transformation"]),
        Node(fit_road_load, ["velocity_bins", "params:fit_road_load"], "road_load_fit",
             name="fit_road_load", tags=["mining"]),
        *evaluation_nodes(),
        Node(funnel_table, ["velocity_bins", "road_load_fit"], "funnel", name="filter_funnel",
             tags=["evaluation"]),
    ]
    src = f"params:rlc_coastdown_compound.{name}"
    return Pipeline(
        nodes, namespace=f"rlc_coastdown.{name}",
        inputs={"low_speed_bins": lo, "high_speed_bins": hi, "campaign_reference": "campaign_reference"},
        parameters={f"params:{k}": f"{src}.{k}"
                    for k in ("merge_cases", "fit_road_load", "estimate_uncertainty")},
    )


def compound_specs(parameters: dict | None = None) -> dict[str, tuple[str, str]]:
    """Compound models declared in conf whose two cases both exist: name -> (low, high)."""
    parameters = project_config.project_parameters() if parameters is None else parameters
    cases = set(declared_cases(parameters, "rlc_coastdown"))
    params = parameters.get("rlc_coastdown_compound") or {}
    out = {}
    for name in declared_cases(parameters, "rlc_coastdown_compound"):
        merge = (params.get(name) or {}).get("merge_cases") or {}
        lo, hi = merge.get("low_speed_case"), merge.get("high_speed_case")
        if lo in cases and hi in cases:
            out[name] = (lo, hi)
    return out


def create_pipeline(**kwargs) -> Pipeline:
    parameters = project_config.project_parameters()
    pipe = Pipeline([])
    for case in declared_cases(parameters, "rlc_coastdown"):
        pipe += case_pipeline(case)
    for name, (lo, hi) in compound_specs(parameters).items():
        pipe += compound_pipeline(name, lo, hi)
    return pipe
