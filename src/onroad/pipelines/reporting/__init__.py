"""The ``reporting`` pipeline."""

from onroad.pipelines.reporting.pipeline import create_pipeline

__all__ = ["create_pipeline"]
