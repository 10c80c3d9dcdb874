"""The ``gear_strategy`` pipeline."""

from onroad.pipelines.gear_strategy.pipeline import create_pipeline

__all__ = ["create_pipeline"]
