"""Nodes of the ``rlc_constant_speed`` pipeline."""
