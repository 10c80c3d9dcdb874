"""The ``sweeps`` pipeline."""

from onroad.pipelines.sweeps.pipeline import create_pipeline

__all__ = ["create_pipeline"]
