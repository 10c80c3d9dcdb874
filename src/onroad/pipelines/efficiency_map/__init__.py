"""The ``efficiency_map`` pipeline."""

from onroad.pipelines.efficiency_map.pipeline import create_pipeline

__all__ = ["create_pipeline"]
