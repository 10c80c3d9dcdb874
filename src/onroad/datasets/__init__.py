"""onroad.datasets."""
