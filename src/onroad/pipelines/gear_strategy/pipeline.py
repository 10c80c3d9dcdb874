"""Wiring of the ``gear_strategy`` pipeline: one modular pipeline per drive mode.

The drive modes are the cases declared in ``conf/base/parameters_gear_strategy.yml``
(``onroad.project_config.cases("gear_strategy")``: normal, sport, range); each becomes the
namespace ``gear_strategy.<mode>``: the stages of :data:`~.nodes.CHAIN`, then the contract
outputs, the metrics and the figures. One node outside the namespaces collects the metrics of
all modes into ``gear_strategy_comparison``.
"""

from __future__ import annotations

import warnings

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.gear_strategy import outputs
from onroad.pipelines.gear_strategy.nodes import CHAIN
from onroad.project_config import cases
from onroad.reporting import gear_figures as figs
from onroad.stages import chain_nodes

DEFAULT_MODES = ["normal", "sport", "range"]
MODEL = CHAIN.stages[-1].output


def _mode_pipeline(mode: str) -> Pipeline:
    nodes = chain_nodes(CHAIN, source="drives_primary", extras={"vehicle": "vehicle"})
    nodes += [
        Node(outputs.shift_boundary_table, MODEL, "shift_boundary", name="shift_boundary_table"),
        Node(outputs.boundary_domains_table, MODEL, "shift_boundary_domains",
             name="boundary_domains_table"),
        Node(outputs.downshift_rule, MODEL, "downshift_rule", name="downshift_rule"),
        Node(outputs.shift_events_table, MODEL, "shift_events", name="shift_events_table"),
        Node(outputs.boundary_metrics, [MODEL, "campaign_reference", "params:metrics"],
             "metrics", name="boundary_metrics"),
        Node(outputs.gear_domains,
             ["drives_primary", "params:select_mode_drives", "params:gear_domains"],
             "gear_domains", name="gear_domains"),
        Node(figs.raw_events_figure, MODEL, "fig_raw_events", name="plot_raw_events"),
        Node(figs.outliers_figure, MODEL, "fig_outliers", name="plot_outliers"),
        Node(figs.merged_figure, MODEL, "fig_merged_points", name="plot_merged_points"),
        Node(figs.boundary_figure, [MODEL, "campaign_reference"], "fig_boundary",
             name="plot_boundary"),
        Node(figs.gear_domains_figure, ["gear_domains", MODEL, "campaign_reference"],
             "fig_gear_domains", name="plot_gear_domains"),
    ]
    return Pipeline(nodes, namespace=f"gear_strategy.{mode}",
                    inputs={"drives_primary", "vehicle", "campaign_reference"})


def create_pipeline(**kwargs) -> Pipeline:
    """``gear_strategy.<mode>`` for every declared mode plus the comparison table."""
    modes = cases("gear_strategy", default=DEFAULT_MODES)
    pipe = Pipeline([])
    for mode in modes:
        pipe += _mode_pipeline(mode)
    with warnings.catch_warnings():  # the namespaced inputs are dotted on purpose
        warnings.filterwarnings("ignore", message=".*contain '.' characters.*")
        collect = Node(outputs.collect_metrics, [f"gear_strategy.{m}.metrics" for m in modes],
                       "gear_strategy_comparison", name="collect_gear_strategy_metrics",
                       tags=["evaluation"])
    return pipe + Pipeline([collect])
