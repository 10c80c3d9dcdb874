"""Wiring of the ``sample_data`` pipeline: parameters -> simulated campaign -> campaign folder."""

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.sample_data.nodes import generate_sample_campaign


def create_pipeline(**kwargs) -> Pipeline:
    return Pipeline([
        Node(generate_sample_campaign, inputs="params:sample_data", outputs="sample_campaign",
             name="generate_sample_campaign"),
    ])
