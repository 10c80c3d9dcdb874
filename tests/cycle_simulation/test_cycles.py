"""The shipped cycles match their provenance table; cycle files declare their speed unit."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from onroad.simulation.cycles import CycleFileError, cycle_from_frame, interval_kinematics

CYCLES_DIR = Path(__file__).resolve().parents[2] / "data" / "01_raw" / "cycles"
EXPECTED = {
    "wltc_class3b", "wltc_class3b_city", "udds", "ftp75", "hwfet", "us06", "nedc",
    "artemis_urban", "artemis_road", "artemis_motorway_130", "artemis_motorway_150",
    "ftm_city", "ftm_rural", "ftm_highway",
}


def provenance_rows() -> dict[str, tuple[float, float]]:
    rows = {}
    for line in (CYCLES_DIR / "PROVENANCE.md").read_text().splitlines():
        m = re.match(r"^\|\s*([\w.]+\.csv)\s*\|[^|]*\|\s*([\d.]+)\s*\|\s*([\d.]+)\s*\|", line)
        if m:
            rows[m.group(1)[:-4]] = (float(m.group(2)), float(m.group(3)))
    return rows


def test_every_shipped_cycle_is_in_the_provenance_table():
    files = {p.stem for p in CYCLES_DIR.glob("*.csv")}
    assert EXPECTED <= files
    assert set(provenance_rows()) == files


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_cycle_duration_and_distance_match_provenance(name):
    duration_s, distance_km = provenance_rows()[name]
    c = cycle_from_frame(pd.read_csv(CYCLES_DIR / f"{name}.csv"), name)
    assert c.duration_s == pytest.approx(duration_s, abs=0.5)
    assert c.distance_km == pytest.approx(distance_km, abs=0.0015)
    assert np.median(np.diff(c.time_s)) == pytest.approx(1.0)


def test_ftp75_is_in_kmh_not_mph():
    """The seed's FTP-75 was a mph trace read as km/h: its real peak is 91.2 km/h (56.7 mph)."""
    c = cycle_from_frame(pd.read_csv(CYCLES_DIR / "ftp75.csv"), "ftp75")
    assert 90.0 < c.speed_kmh.max() < 92.0
    assert c.distance_km == pytest.approx(17.77, abs=0.01)


def test_mph_file_is_converted_to_kmh():
    kmh = pd.read_csv(CYCLES_DIR / "udds.csv")
    mph = pd.DataFrame({"time_s": kmh["time_s"], "speed_mph": kmh["speed_kmh"] / 1.609344})
    a, b = cycle_from_frame(kmh, "udds"), cycle_from_frame(mph, "udds_mph")
    np.testing.assert_allclose(b.speed_kmh, a.speed_kmh, rtol=1e-12)
    assert b.distance_km == pytest.approx(11.99, abs=0.002)


@pytest.mark.parametrize(
    "columns",
    [["time_s", "speed"], ["time_s", "v"], ["time_s", "speed_kmh", "speed_mph"], ["t", "speed_kmh"]],
)
def test_undeclared_or_ambiguous_speed_unit_is_refused(columns):
    frame = pd.DataFrame(np.ones((3, len(columns))) * np.arange(3)[:, None], columns=columns)
    with pytest.raises(CycleFileError, match="cycle 'bad'"):
        cycle_from_frame(frame, "bad")


def test_bad_time_and_values_are_refused():
    with pytest.raises(CycleFileError, match="increase strictly"):
        cycle_from_frame(pd.DataFrame({"time_s": [0, 1, 1], "speed_kmh": [0, 1, 2]}), "dup")
    with pytest.raises(CycleFileError, match="non-numeric"):
        cycle_from_frame(pd.DataFrame({"time_s": [0, 1, 2], "speed_kmh": [0, None, 2]}), "nan")
    with pytest.raises(CycleFileError, match="negative"):
        cycle_from_frame(pd.DataFrame({"time_s": [0, 1, 2], "speed_kmh": [0, -3, 2]}), "neg")


def test_grade_column_and_time_step_from_data():
    frame = pd.DataFrame({"time_s": [0.0, 0.5, 1.5, 3.5], "speed_kmh": [0, 3.6, 3.6, 0],
                          "grade_pct": [0, 10, 10, 0]})
    c = cycle_from_frame(frame, "g")
    np.testing.assert_allclose(c.grade_rad[1], np.arctan(0.1))
    kin = interval_kinematics(c.time_s, c.speed_kmh, c.grade_rad)
    np.testing.assert_allclose(kin.dt_s, [0.5, 1.0, 2.0])
    np.testing.assert_allclose(kin.acceleration_mps2, [2.0, 0.0, -0.5])
    assert c.distance_km == pytest.approx((0.25 + 1.0 + 1.0) / 1000.0)
