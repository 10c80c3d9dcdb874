"""Nodes of the ``gear_strategy`` pipeline."""
