"""Wiring of the ``rlc_constant_speed`` pipeline: one namespace per case declared in
``conf/base/parameters_rlc_constant_speed.yml`` (``rlc_constant_speed.<case>``); and the
cross-method ``road_load_comparison`` pipeline (:func:`create_comparison_pipeline`)."""

from __future__ import annotations

from kedro.pipeline import Node, Pipeline

from onroad import project_config
from onroad.pipelines.rlc_coastdown.pipeline import compound_specs, evaluation_nodes
from onroad.pipelines.rlc_common import combine_comparisons, declared_cases, funnel_table
from onroad.pipelines.rlc_constant_speed.nodes import CHAIN
from onroad.reporting.road_load_figures import models_figure, segments_figure
from onroad.stages import chain_nodes

SHARED_INPUTS = {"drives_primary", "vehicle", "campaign_reference"}


def case_pipeline(case: str) -> Pipeline:
    """The chain and its evaluation for one case, namespaced ``rlc_constant_speed.<case>``."""
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"})
    nodes += evaluation_nodes()
    nodes += [
        Node(funnel_table, ["velocity_bins", "road_load_fit"], "funnel", name="filter_funnel",
             tags=["evaluation"]),
        Node(segments_figure, ["cruise_segments", "cruise_forces"], "segments_figure",
             name="segments_figure", tags=["evaluation"]),
    ]
    return Pipeline(nodes, namespace=f"rlc_constant_speed.{case}", inputs=SHARED_INPUTS)


def create_pipeline(**kwargs) -> Pipeline:
    pipe = Pipeline([])
    for case in declared_cases(project_config.project_parameters(), "rlc_constant_speed"):
        pipe += case_pipeline(case)
    return pipe


def _combine(campaign_reference: dict, *items):
    """(comparison tables..., models...) -> (combined comparison, all-models figure)."""
    half = len(items) // 2
    return combine_comparisons(*items[:half]), models_figure(list(items[half:]), campaign_reference)


def model_names() -> list[str]:
    """Namespaces of every road-load model the two pipelines build."""
    parameters = project_config.project_parameters()
    names = [f"rlc_coastdown.{c}" for c in declared_cases(parameters, "rlc_coastdown")]
    names += [f"rlc_coastdown.{c}" for c in compound_specs(parameters)]
    names += [f"rlc_constant_speed.{c}" for c in declared_cases(parameters, "rlc_constant_speed")]
    return names


def create_comparison_pipeline(**kwargs) -> Pipeline:
    """``road_load_comparison`` (results contract) and ``road_load_models_figure`` across every
    case of both methods (seed Tables 5.7-5.9, Figures 5.14/5.15). Needs both pipelines' outputs:
    run it together with ``rlc_coastdown`` and ``rlc_constant_speed``."""
    names = model_names()
    if not names:
        return Pipeline([])
    inputs = ["campaign_reference", *(f"{n}.comparison" for n in names),
              *(f"{n}.road_load" for n in names)]
    return Pipeline([Node(_combine, inputs, ["road_load_comparison", "road_load_models_figure"],
                          name="road_load_comparison", tags=["evaluation"])])
