"""Unit conversions. Speeds in km/h at every interface, m/s inside the dynamics."""

from __future__ import annotations

import numpy as np

KMH_PER_MPS = 3.6
KMH_PER_MPH = 1.609344
"""km/h per mile per hour (international mile)."""
KMH_PER_KNOT = 1.852
"""km/h per knot (NMEA GNSS speed over ground)."""
G_MPS2 = 9.80665
"""Standard gravity, m/s^2."""
RPM_PER_RADPS = 60.0 / (2.0 * np.pi)


def kmh_to_mps(speed_kmh):
    return np.asarray(speed_kmh, dtype=float) / KMH_PER_MPS


def mps_to_kmh(speed_mps):
    return np.asarray(speed_mps, dtype=float) * KMH_PER_MPS


def rpm_to_radps(speed_rpm):
    return np.asarray(speed_rpm, dtype=float) / RPM_PER_RADPS


def radps_to_rpm(speed_radps):
    return np.asarray(speed_radps, dtype=float) * RPM_PER_RADPS
