"""The shared GNSS geometry: displacements, bearings and distances in metres and degrees."""

from __future__ import annotations

import numpy as np
import pytest

from onroad.physics.geodesy import EARTH_RADIUS_M, bearing_deg, displacement_m, distance_m

LAT0, LON0 = 48.15, 11.57  # Munich


def test_a_thousandth_of_a_degree_of_latitude_is_111_m_north():
    east, north = displacement_m(LAT0, LON0, LAT0 + 0.001, LON0)
    assert east == pytest.approx(0.0, abs=1e-9)
    assert north == pytest.approx(EARTH_RADIUS_M * np.radians(0.001))  # 111.19 m
    assert float(bearing_deg(east, north)) == pytest.approx(0.0)


def test_longitude_shrinks_with_the_cosine_of_the_latitude():
    """0.001 deg of longitude at 48 deg N is 0.667 x the same at the equator (74.2 m)."""
    east, north = displacement_m(LAT0, LON0, LAT0, LON0 + 0.001)
    assert east == pytest.approx(111.19 * np.cos(np.radians(LAT0)), rel=1e-3)
    assert north == pytest.approx(0.0, abs=1e-9)
    assert float(bearing_deg(east, north)) == pytest.approx(90.0)


@pytest.mark.parametrize("d_lat, d_lon, bearing", [(-0.01, 0.0, 180.0), (0.0, -0.01, 270.0),
                                                   (0.01, 0.01 / np.cos(np.radians(LAT0)), 45.0)])
def test_bearings_run_clockwise_from_north(d_lat, d_lon, bearing):
    east, north = displacement_m(LAT0, LON0, LAT0 + d_lat, LON0 + d_lon)
    assert float(bearing_deg(east, north)) == pytest.approx(bearing, abs=0.05)


def test_distance_is_symmetric_and_works_on_arrays():
    lat1 = LAT0 + np.array([0.0, 0.01, 0.02])
    d = distance_m(LAT0, LON0, lat1, LON0 + 0.01)
    back = distance_m(lat1, LON0 + 0.01, LAT0, LON0)
    np.testing.assert_allclose(d, back)
    assert d[0] == pytest.approx(741.87, rel=1e-4)  # 0.01 deg of longitude at 48.15 deg N
    assert np.all(np.diff(d) > 0)
