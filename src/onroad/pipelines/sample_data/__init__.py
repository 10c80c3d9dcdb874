"""The ``sample_data`` pipeline."""

from onroad.pipelines.sample_data.pipeline import create_pipeline

__all__ = ["create_pipeline"]
