"""Wiring of the ``sweeps`` pipeline: one modular pipeline ``sweeps.<name>`` per sweep in conf.

Each sweep declared under ``sweeps:`` in ``conf/base/parameters_sweeps.yml`` becomes the
namespace ``sweeps.<name>``: expand -> evaluate (all configurations inside one node) -> ANOVA,
level statistics, Sobol indices, pair means -> figures -> robust selection. Its inputs are
``drives_primary``, ``campaign_reference`` (for the loss) and the static inputs of the
algorithm's stages; ``params:sweep`` is the sweep's block and ``params:base_params`` the base
case's production block ``params:<algorithm>.<base_case>``. A sweep whose algorithm or base
case is not available yet is skipped with a warning (the rest of the project still builds).
"""

from __future__ import annotations

import logging
from typing import Any

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.efficiency_map.pipeline import power_calibration_node
from onroad.project_config import cases, project_parameters
from onroad.sweeps.algorithms import resolve_algorithm
from onroad.sweeps.grid import SweepConfigError

from . import nodes

log = logging.getLogger(__name__)


def _sweep_nodes(extras: list[str]) -> list[Node]:
    ev_inputs: dict[str, str] = {
        "grid": "grid",
        "drives_primary": "drives_primary",
        "base_params": "params:base_params",
        "sweep": "params:sweep",
        "results_store": "results_store",
    }
    ev_inputs.update({e: e for e in dict.fromkeys([*extras, "campaign_reference"])})
    sel_inputs = {
        "results": "results", "anova": "anova", "level_statistics": "level_statistics", "sweep": "params:sweep",
        "base_params": "params:base_params", "drives_primary": "drives_primary",
    }
    sel_inputs.update({e: e for e in dict.fromkeys([*extras, "campaign_reference"])})
    return [
        Node(nodes.expand_sweep_grid, ["params:sweep", "params:base_params"], "grid", name="expand_sweep_grid"),
        Node(nodes.evaluate_sweep, ev_inputs, "results", name="evaluate_sweep"),
        Node(nodes.sweep_anova, ["results", "params:sweep"], "anova", name="sweep_anova"),
        Node(nodes.sweep_level_statistics, ["results", "params:sweep"], "level_statistics", name="sweep_level_statistics"),
        Node(nodes.sweep_sobol, ["results", "params:sweep"], "sobol", name="sweep_sobol"),
        Node(nodes.sweep_pair_means, ["results", "anova", "params:sweep"], "pair_means", name="sweep_pair_means"),
        Node(
            nodes.select_sweep_parameters,
            sel_inputs,
            ["selected", "selection"],
            name="select_sweep_parameters",
        ),
        Node(nodes.plot_sweep_anova, ["anova", "params:sweep"], "anova_plot", name="plot_sweep_anova"),
        Node(nodes.plot_sweep_boxplots, ["level_statistics", "params:sweep"], "boxplots", name="plot_sweep_boxplots"),
        Node(nodes.plot_sweep_pairs, ["pair_means", "params:sweep"], "pair_heatmaps", name="plot_sweep_pairs"),
        Node(nodes.plot_sweep_sobol, ["sobol", "params:sweep"], "sobol_plot", name="plot_sweep_sobol"),
    ]


def sweep_pipeline(name: str, block: dict[str, Any], params: dict[str, Any]) -> Pipeline | None:
    """The namespace ``sweeps.<name>``, or None (with a warning) when it cannot be built."""
    algorithm, base_case = str(block.get("algorithm")), str(block.get("base_case"))
    try:
        algo = resolve_algorithm(algorithm, block.get("chain"))
    except SweepConfigError as exc:
        log.warning("sweep %s skipped: %s", name, exc)
        return None
    if not isinstance((params.get(algorithm) or {}).get(base_case), dict):
        log.warning(
            "sweep %s skipped: base case %s.%s is not in the parameters (conf/base/parameters_%s.yml)",
            name, algorithm, base_case, algorithm,
        )
        return None
    pipe = Pipeline(
        _sweep_nodes(algo.extras),
        namespace=f"sweeps.{name}",
        inputs={"drives_primary", "campaign_reference", *algo.extras},
        parameters={"params:sweep": f"params:sweeps.{name}", "params:base_params": f"params:{algorithm}.{base_case}"},
        tags=["sweeps"],
    )
    if "power_calibration" in algo.extras:  # the map selection and the constant-speed force
        pipe += Pipeline([power_calibration_node()])
    return pipe


def create_pipeline(**kwargs: Any) -> Pipeline:
    """All sweeps of the conf (``kedro run --pipeline=sweeps --namespaces=sweeps.<name>``)."""
    params = project_parameters()
    blocks = params.get("sweeps") or {}
    pipe = Pipeline([])
    for name in cases("sweeps"):
        built = sweep_pipeline(name, dict(blocks[name]), params)
        if built is not None:
            pipe = pipe + built
    return pipe
