"""The ``rlc_coastdown`` pipeline."""

from onroad.pipelines.rlc_coastdown.pipeline import create_pipeline

__all__ = ["create_pipeline"]
