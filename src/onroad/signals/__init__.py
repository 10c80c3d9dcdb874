"""onroad.signals."""
