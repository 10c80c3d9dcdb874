"""Nodes of the ``ingestion`` pipeline."""
