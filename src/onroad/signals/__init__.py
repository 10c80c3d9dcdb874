"""Signal processing shared by the pipelines (plain numerics, no Kedro).

* :mod:`.resample` - the common 10 Hz time base: interpolation, held signals, gaps, duplicates;
* :mod:`.clock` - CAN<->IMU clock offset by cross-correlating the speeds;
* :mod:`.derivatives` - acceleration from speed (gradient, central difference, Savitzky-Golay);
* :mod:`.filters` - smoothing specs (moving average, EMA, Savitzky-Golay);
* :mod:`.segments` - run lengths / contiguous segments.
"""
