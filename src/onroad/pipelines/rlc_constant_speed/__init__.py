"""The ``rlc_constant_speed`` pipeline."""

from onroad.pipelines.rlc_constant_speed.pipeline import create_pipeline

__all__ = ["create_pipeline"]
