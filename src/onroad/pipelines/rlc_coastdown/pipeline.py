"""Wiring of the ``rlc_coastdown`` pipeline: one namespace per case of the case registry
(:mod:`onroad.cases`): ``rlc_coastdown.<level>`` for every suspension level and
``fixed_level``, and ``rlc_coastdown.compound_<mode>`` per drive mode. A case the campaign has
no coastdowns for finishes as *not estimated* (:mod:`onroad.estimation`)."""

from __future__ import annotations

from kedro.pipeline import Pipeline

from onroad import estimation as est
from onroad import project_config
from onroad.cases import Case, CaseRegistry
from onroad.physics.coastdown_precision import PRECISION_COLUMNS
from onroad.pipelines.rlc_coastdown.balance import normalise_conditions
from onroad.pipelines.rlc_coastdown.compound import merge_level_cases
from onroad.pipelines.rlc_coastdown.nodes import CHAIN, fit_road_load
from onroad.pipelines.rlc_coastdown.pitch_effect import pitch_correction_effect
from onroad.pipelines.rlc_coastdown.precision import (
    coastdown_precision_table,
    merge_level_precision,
)
from onroad.rlc import (
    COMPARISON_COLUMNS,
    compare_with_references,
    estimate_uncertainty,
    funnel_table,
    points_table,
    reference_conditions_model,
    road_load_status,
)
from onroad.reporting.road_load_figures import force_figure, pitch_figure, segments_figure
from onroad.stages import case_node, chain_nodes

REFERENCE_INPUTS = {"vehicle", "drives_meta", "epa_test_car_list", "campaign_dyno_vehicle_loss"}
"""Shared inputs of the reference-conditions node (besides the case's own data)."""
SHARED_INPUTS = {"drives_primary", "campaign_reference", *REFERENCE_INPUTS}
POINT_COLUMNS = ("case", "method", "group", "speed_kmh", "force_n", "force_std_n",
                 "n_segments", "fitted_force_n")
PITCH_COLUMNS = ("variant", "group", "speed_kmh", "force_n", "force_std_n", "n_segments")


def not_estimated_model(case: Case) -> est.Placeholder:
    """The results-contract model file of a case without an estimate."""
    return est.model_record(case=case.name, method=case.method, f0_n=None, f1_n_per_kmh=None,
                            f2_n_per_kmh2=None, v_min_kmh=None, v_max_kmh=None, n_segments=0,
                            ci90={})


def evaluation_nodes(case: Case, strict: bool, bins: str = "velocity_bins",
                     fit: str = "road_load_fit") -> list:
    """Nodes after the chain: uncertainty -> ``road_load_as_driven``, reference conditions,
    units, dyno setting and EPA plausibility -> ``road_load``, comparison, points, figure,
    funnel, status."""
    ns = case.namespace
    return [
        case_node(estimate_uncertainty,
                  [bins, fit, "params:estimate_uncertainty", "params:fit_road_load", "vehicle"],
                  "road_load_as_driven", "estimate_uncertainty", ns, strict,
                  [not_estimated_model(case)], tags=["evaluation"]),
        case_node(reference_conditions_model,
                  {"model": "road_load_as_driven", "data": bins, "vehicle": "vehicle",
                   "drives_meta": "drives_meta", "epa_cars": "epa_test_car_list",
                   "dyno_vehicle_loss": "campaign_dyno_vehicle_loss",
                   "params": "params:reference_conditions", "fit_params": "params:fit_road_load"},
                  "road_load", "reference_conditions", ns, strict,
                  [not_estimated_model(case)], tags=["evaluation"]),
        case_node(compare_with_references, ["road_load", "campaign_reference"], "comparison",
                  "compare_with_references", ns, strict,
                  [est.empty_table([*COMPARISON_COLUMNS, "overlap_min_kmh", "overlap_max_kmh"])],
                  tags=["evaluation"]),
        case_node(points_table, [bins, "road_load"], "points", "points_table", ns, strict,
                  [est.empty_table(POINT_COLUMNS)], tags=["evaluation"]),
        case_node(force_figure, ["points", "road_load", "campaign_reference"], "force_figure",
                  "force_figure", ns, strict, [est.figure()], tags=["evaluation"]),
        case_node(funnel_table, [bins, fit], "funnel", "filter_funnel", ns, strict,
                  [est.funnel_table(case=case.name, method=case.method)], tags=["evaluation"]),
        case_node(road_load_status(ns), [bins, fit], "status", "case_status", ns, strict,
                  accepts_missing=True, tags=["evaluation"]),
    ]


def case_pipeline(case: Case, strict: bool = False) -> Pipeline:
    """The chain and its evaluation for one level case, namespaced ``rlc_coastdown.<case>``."""
    ns = case.namespace
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"},
                        namespace=ns, strict=strict)
    nodes += evaluation_nodes(case, strict)
    nodes += [
        case_node(pitch_correction_effect,
                  ["coast_smoothed", "params:choose_speed_signal", "params:trim_segments",
                   "params:filter_by_derivative", "params:bin_by_speed", "params:compute_force",
                   "vehicle"],
                  "pitch_effect", "pitch_correction_effect", ns, strict,
                  [est.empty_table(PITCH_COLUMNS)], tags=["evaluation"]),
        case_node(segments_figure, ["coast_segments", "coast_filtered"], "segments_figure",
                  "segments_figure", ns, strict, [est.figure()], tags=["evaluation"]),
        case_node(pitch_figure, "pitch_effect", "pitch_figure", "pitch_figure", ns, strict,
                  [est.figure()], tags=["evaluation"]),
        case_node(coastdown_precision_table, ["coast_filtered", "params:coastdown_precision"],
                  "precision", "coastdown_precision", ns, strict,
                  [est.empty_table(PRECISION_COLUMNS)], tags=["evaluation"]),
    ]
    return Pipeline(nodes, namespace=ns, inputs=SHARED_INPUTS)


def compound_pipeline(case: Case, levels: list[Case], strict: bool = False) -> Pipeline:
    """Seed section 5.1.3, for every drive mode: the road load the vehicle has in that mode
    when it levels automatically — per speed band the velocity bins of the level the mode uses
    there (``campaign_cases``), merged, brought to the merged case's mean ambient conditions
    (each level was normalised to its own) and refitted; namespace ``rlc_coastdown.compound_<mode>``."""
    ns = case.namespace
    level_bins = {lv.name: lv.dataset("velocity_bins") for lv in levels}
    level_runs = {lv.name: lv.dataset("coast_filtered") for lv in levels}
    nodes = [
        case_node(merge_level_cases,
                  {"campaign_cases": "campaign_cases", "params": "params:merge_cases",
                   **level_bins},
                  "merged_bins", "merge_cases", ns, strict, accepts_missing=True,
                  tags=["transformation"]),
        case_node(normalise_conditions, ["merged_bins", "params:normalise_conditions"],
                  "velocity_bins", "normalise_conditions", ns, strict, tags=["transformation"]),
        case_node(fit_road_load, ["velocity_bins", "params:fit_road_load", "vehicle"],
                  "road_load_fit", "fit_road_load", ns, strict, tags=["mining"]),
        *evaluation_nodes(case, strict),
        case_node(merge_level_precision,
                  {"velocity_bins": "velocity_bins", "params": "params:coastdown_precision",
                   **level_runs},
                  "precision", "merge_precision", ns, strict, accepts_missing=True,
                  tags=["evaluation"]),
    ]
    return Pipeline(nodes, namespace=ns,
                    inputs={"campaign_reference", "campaign_cases", *REFERENCE_INPUTS,
                            *level_bins.values(), *level_runs.values()})


def create_pipeline(registry: CaseRegistry | None = None, **kwargs) -> Pipeline:
    registry = registry or project_config.case_registry()
    strict = project_config.strict()
    levels = registry.cases("rlc_coastdown", "level")
    pipe = Pipeline([])
    for case in levels:
        pipe += case_pipeline(case, strict)
    for case in registry.cases("rlc_coastdown", "compound"):
        pipe += compound_pipeline(case, levels, strict)
    return pipe
