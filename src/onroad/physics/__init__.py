"""Vehicle physics shared by the generator, the algorithms and the cycle simulation.

Plain numerics; nothing here knows about Kedro.
"""
