"""onroad.fitting."""
