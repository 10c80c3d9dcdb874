"""onroad.sweeps."""
