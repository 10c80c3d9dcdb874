"""Nodes of the ``sample_data`` pipeline."""
