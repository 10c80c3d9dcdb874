"""onroad.config."""
