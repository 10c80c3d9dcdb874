"""Wiring of the ``efficiency_map`` pipeline: one namespace per case declared in conf.

``efficiency_map.<case>`` = the stages of :data:`nodes.CHAIN` (one node each) + the map table,
the lab comparison, the coverage map and the figures; then one node combining every case's
metrics into ``efficiency_map_comparison``. Cases come from ``conf/base/
parameters_efficiency_map.yml`` (``onroad.project_config.cases``).
"""

from __future__ import annotations

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.efficiency_map.evaluation import (
    combine_comparisons,
    compare_with_reference,
    coverage_map,
    plot_efficiency_map,
)
from onroad.pipelines.efficiency_map.nodes import CHAIN, map_table
from onroad.project_config import cases
from onroad.stages import chain_nodes

SHARED_INPUTS = {"drives_primary", "vehicle", "campaign_reference"}
MODEL = CHAIN.stages[-1].output


def case_pipeline(case: str) -> Pipeline:
    """The modular pipeline of one case, namespaced ``efficiency_map.<case>``."""
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"})
    nodes += [
        Node(map_table, MODEL, "efficiency_map", name="extract_map_table"),
        Node(
            compare_with_reference,
            [MODEL, "params:compare_with_reference", "campaign_reference"],
            ["comparison_points", "comparison_metrics"],
            name="compare_with_reference",
        ),
        Node(
            coverage_map,
            [MODEL, "drives_primary", "params:coverage_map", "vehicle"],
            ["coverage_map", "under_covered_cells"],
            name="coverage_map",
        ),
        Node(
            plot_efficiency_map,
            [MODEL, "comparison_points", "coverage_map", "campaign_reference", "params:figures"],
            ["figure_contours", "figure_difference", "figure_points", "figure_coverage"],
            name="plot_efficiency_map",
        ),
    ]
    return Pipeline(nodes, namespace=f"efficiency_map.{case}", inputs=SHARED_INPUTS)


def create_pipeline(**kwargs) -> Pipeline:
    names = cases("efficiency_map")
    if not names:
        return Pipeline([])
    pipe = Pipeline([case_pipeline(c) for c in names])
    combine = Node(
        combine_comparisons,
        [f"efficiency_map.{c}.comparison_metrics" for c in names],
        "efficiency_map_comparison",
        name="combine_comparisons",
        namespace="efficiency_map",
    )
    return pipe + Pipeline([combine])
