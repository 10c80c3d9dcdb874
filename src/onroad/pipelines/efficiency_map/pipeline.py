"""Wiring of the ``efficiency_map`` pipeline: one namespace per gear and direction of the
vehicle (:mod:`onroad.cases`: ``efficiency_map.gear<N>_<motoring|regen>`` for every gear of
vehicle.yml).

``efficiency_map.<case>`` = the stages of :data:`nodes.CHAIN` (one node each) + the map table,
the lab comparison, the coverage map, the figures and the case status; then one node combining
every case's metrics into ``efficiency_map_comparison``. A case without material finishes as
*not estimated* (:mod:`onroad.estimation`): an empty map table and the reason.
"""

from __future__ import annotations

from kedro.pipeline import Node, Pipeline

from onroad import estimation as est
from onroad import project_config
from onroad.cases import Case, CaseRegistry
from onroad.pipelines.efficiency_map.campaign_calibration import campaign_power_calibration
from onroad.pipelines.efficiency_map.evaluation import (
    COVERAGE_COLUMNS,
    POINT_COLUMNS,
    combine_comparisons,
    compare_with_reference,
    coverage_map,
    plot_efficiency_map,
)
from onroad.pipelines.efficiency_map.nodes import CHAIN, map_table
from onroad.pipelines.efficiency_map.state import COMPARISON_COLUMNS, MAP_COLUMNS
from onroad.stages import case_node, chain_nodes

SHARED_INPUTS = {"drives_primary", "vehicle", "campaign_reference", "power_calibration"}
MODEL = CHAIN.stages[-1].output


def power_calibration_node() -> Node:
    """The node of the campaign's power calibration (dataset ``power_calibration``). Every
    pipeline that reads logged torque outside the maps includes it; Kedro keeps one copy of an
    identical node in the pipelines' sum."""
    return Node(campaign_power_calibration,
                ["drives_primary", "vehicle", "params:efficiency_map.defaults.select_gear_samples"],
                "power_calibration", name="estimate_power_calibration")


def map_status(namespace: str):
    """The case-status node function of map case ``namespace``."""

    def case_status(map_model):
        """Estimated (with the notes of the selection) or not estimated (with the reason)."""
        return est.status_record(namespace, map_model, getattr(map_model, "notes", ()))

    return case_status


def case_pipeline(case: Case, strict: bool = False) -> Pipeline:
    """The modular pipeline of one case, namespaced ``efficiency_map.<case>``."""
    ns = case.namespace
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"},
                        namespace=ns, strict=strict)
    nodes += [
        case_node(map_table, MODEL, "efficiency_map", "extract_map_table", ns, strict,
                  [est.empty_table(MAP_COLUMNS)]),
        case_node(compare_with_reference,
                  [MODEL, "params:compare_with_reference", "campaign_reference"],
                  ["comparison_points", "comparison_metrics"], "compare_with_reference", ns,
                  strict, [est.empty_table(POINT_COLUMNS), est.empty_table(COMPARISON_COLUMNS)]),
        case_node(coverage_map, [MODEL, "drives_primary", "params:coverage_map", "vehicle"],
                  ["coverage_map", "under_covered_cells"], "coverage_map", ns, strict,
                  [est.empty_table(COVERAGE_COLUMNS)] * 2),
        case_node(plot_efficiency_map,
                  [MODEL, "comparison_points", "coverage_map", "campaign_reference",
                   "params:figures"],
                  ["figure_contours", "figure_difference", "figure_points", "figure_coverage"],
                  "plot_efficiency_map", ns, strict, [est.figure()] * 4),
        case_node(map_status(ns), MODEL, "status", "case_status", ns, strict,
                  accepts_missing=True),
    ]
    return Pipeline(nodes, namespace=ns, inputs=SHARED_INPUTS)


def create_pipeline(registry: CaseRegistry | None = None, **kwargs) -> Pipeline:
    registry = registry or project_config.case_registry()
    strict = project_config.strict()
    cases = registry.cases("efficiency_map")
    pipe = Pipeline([case_pipeline(c, strict) for c in cases])
    combine = Node(combine_comparisons, [c.dataset("comparison_metrics") for c in cases],
                   "efficiency_map_comparison", name="combine_comparisons",
                   namespace="efficiency_map")
    return pipe + Pipeline([combine, power_calibration_node()])
