"""Nodes of the ``rlc_coastdown`` pipeline."""
