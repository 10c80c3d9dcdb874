"""onroad.sample."""
