"""Nodes of the ``efficiency_map`` pipeline."""
