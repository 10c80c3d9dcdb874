"""onroad.can."""
