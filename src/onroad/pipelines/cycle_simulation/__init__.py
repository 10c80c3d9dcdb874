"""The ``cycle_simulation`` pipeline."""

from onroad.pipelines.cycle_simulation.pipeline import create_pipeline

__all__ = ["create_pipeline"]
