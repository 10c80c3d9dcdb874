"""Nodes of the ``cycle_simulation`` pipeline."""
