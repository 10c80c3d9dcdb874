"""onroad.reporting."""
