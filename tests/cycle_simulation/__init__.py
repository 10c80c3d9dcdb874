"""Tests of the cycle_simulation pipeline (a package, so that module names are unique)."""
