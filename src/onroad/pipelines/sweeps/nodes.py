"""Nodes of the ``sweeps`` pipeline."""
