"""onroad: vehicle parameters from on-road driving logs of electric vehicles."""

__version__ = "0.1.0"
