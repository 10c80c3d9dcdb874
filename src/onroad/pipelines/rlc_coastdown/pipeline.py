"""Wiring of the ``rlc_coastdown`` pipeline (not built yet)."""

from kedro.pipeline import Pipeline


def create_pipeline(**kwargs) -> Pipeline:
    return Pipeline([])
