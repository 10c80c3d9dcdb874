"""Nodes of the ``reporting`` pipeline."""
