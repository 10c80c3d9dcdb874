"""Wiring of the ``rlc_constant_speed`` pipeline: one namespace per case of the case registry
(:mod:`onroad.cases`): ``rlc_constant_speed.<level>`` for every suspension level and
``fixed_level``, and ``all_levels`` (every level pooled, the seed's Table 5.8). A case without
constant-speed driving finishes as *not estimated* (:mod:`onroad.estimation`)."""

from __future__ import annotations

from kedro.pipeline import Pipeline

from onroad import estimation as est
from onroad import project_config
from onroad.cases import Case, CaseRegistry
from onroad.pipelines.efficiency_map.pipeline import power_calibration_node
from onroad.pipelines.rlc_coastdown.pipeline import REFERENCE_INPUTS, evaluation_nodes
from onroad.pipelines.rlc_constant_speed.nodes import CHAIN
from onroad.reporting.road_load_figures import segments_figure
from onroad.stages import case_node, chain_nodes

SHARED_INPUTS = {"drives_primary", "campaign_reference", "power_calibration", *REFERENCE_INPUTS}


def case_pipeline(case: Case, strict: bool = False) -> Pipeline:
    """The chain and its evaluation for one case, namespaced ``rlc_constant_speed.<case>``."""
    ns = case.namespace
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"},
                        namespace=ns, strict=strict)
    nodes += evaluation_nodes(case, strict)
    nodes.append(case_node(segments_figure, ["cruise_segments", "cruise_forces"],
                           "segments_figure", "segments_figure", ns, strict, [est.figure()],
                           tags=["evaluation"]))
    return Pipeline(nodes, namespace=ns, inputs=SHARED_INPUTS)


def create_pipeline(registry: CaseRegistry | None = None, **kwargs) -> Pipeline:
    registry = registry or project_config.case_registry()
    strict = project_config.strict()
    pipe = Pipeline([power_calibration_node()])
    for case in registry.cases("rlc_constant_speed"):
        pipe += case_pipeline(case, strict)
    return pipe
