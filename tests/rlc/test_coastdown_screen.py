"""Coastdown drives without any grade source, checked against the graded drives of their case
(stage ``screen_ungraded_drives``): a public road of unknown grade is left out, a flat track
is kept, and nothing is screened where there is nothing to check against."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import rlc_synthetic as syn
from rlc_runs import run_cases

from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.pipelines.rlc_coastdown.screen import screen_ungraded_drives
from onroad.rlc import RoadLoadParameterError, RlcData

LOW = "rlc_coastdown.low"
HILL_GRADE_RAD = 0.008
"""Amplitude of the hill road's grade, rad (±0.8 %: ±190 N of climbing force on 2.4 t)."""


def _ungraded(name: str, amplitude_rad: float) -> syn.Scenario:
    """A coastdown drive with neither IMU nor GNSS altitude, on a road of this grade amplitude
    (6 km wavelength: a coast sees a grade of one sign for most of its length)."""
    return syn.Scenario(name, "low", syn.coast_phases(2), imu=False, altitude=False,
                        drive_mode="sport", grade_amplitude_rad=amplitude_rad,
                        grade_wavelength_m=6000.0)


def _campaign(seed: int, graded: bool = True) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    scen = ([syn.Scenario(f"imu_{k}", "low", syn.coast_phases(2), imu=True, drive_mode="sport")
             for k in range(2)] if graded else [])
    scen += [_ungraded("hill", HILL_GRADE_RAD), _ungraded("track", 0.0)]
    return pd.concat([syn.simulate_drive(s, rng) for s in scen], ignore_index=True)


def _run(primary: pd.DataFrame, enabled: bool = True, drives_meta: dict | None = None,
         **extra) -> dict:
    block = {"screen_ungraded_drives": {"enabled": enabled, **extra}}
    return run_cases(primary, syn.VEHICLE, [LOW], drives_meta=drives_meta,
                     overrides={"rlc_coastdown": {"low": block}})


def _rmse_n(res: dict) -> float:
    m = res[f"{LOW}.road_load"]
    est = RoadLoad(m["f0_n"], m["f1_n_per_kmh"], m["f2_n_per_kmh2"], m["v_min_kmh"], m["v_max_kmh"])
    return rmse_between_n(est, syn.TRUTH["low"])


def _drives(res: dict) -> set[str]:
    return set(res[f"{LOW}.velocity_bins"].samples["drive"].astype(str))


SEEDS = range(5)


@pytest.fixture(scope="module")
def screened_and_kept() -> list[tuple[dict, dict]]:
    """Per seed, the low case screened (default) and with ``enabled: false``."""
    out = []
    for seed in SEEDS:
        primary = _campaign(seed)
        out.append((_run(primary), _run(primary, enabled=False)))
    return out


def test_a_drive_on_a_road_of_unknown_grade_is_left_out_and_a_flat_one_kept(screened_and_kept):
    """Two IMU drives, one drive on a ±0.8 % road and one on a flat track, neither with a grade
    source, over five seeds. Against the graded drives the hill scatters 78-131 N (limit 0.2 % =
    48 N) and is left out; the track scatters < 12 N with an offset < 12 N and stays."""
    for screened, kept in screened_and_kept:
        assert _drives(screened) == {"imu_0", "imu_1", "track"}
        assert "hill" in _drives(kept)
        data = screened[f"{LOW}.velocity_bins"]
        table = data.extra["ungraded_screen"]
        assert table["hill"]["left_out"] and table["hill"]["scatter_n"] > 70.0
        assert not table["track"]["left_out"]
        assert table["track"]["scatter_n"] < 12.0 and abs(table["track"]["offset_n"]) < 12.0
        row = next(r for r in data.funnel if r["step"] == "screen_ungraded_drives")
        assert "left out: ['hill']" in row["note"] and "0.2 % grade" in row["note"]
        assert any("drive hill" in n and "max_grade_variation_pct" in n for n in data.notes)


def test_leaving_the_hill_out_recovers_the_road_load(screened_and_kept):
    """Kept uncorrected, the hill puts 8-24 N of error into the fit (14-24 N on four of five
    seeds); screened, every seed is within 10 N of the truth and the mean error falls by more
    than 8 N."""
    screened = [_rmse_n(s) for s, _ in screened_and_kept]
    kept = [_rmse_n(k) for _, k in screened_and_kept]
    assert max(screened) < 10.0, screened
    assert np.mean(kept) - np.mean(screened) > 8.0, (screened, kept)


def test_without_graded_drives_nothing_is_screened():
    """Only drives without a grade source: nothing to check against; the hill stays with the
    choose_speed_signal warning."""
    res = _run(_campaign(5, graded=False))
    assert _drives(res) == {"hill", "track"}
    data = res[f"{LOW}.velocity_bins"]
    assert not any(r["step"] == "screen_ungraded_drives" for r in data.funnel)
    assert any(n.startswith("WARNING drive hill") for n in data.notes)


def test_a_drive_declared_flat_is_a_grade_source_of_its_own():
    """drives.yml ``road_grade: flat`` on the track: grade zero by declaration, no warning, not
    screened (only the hill is); the declaration is the user's, and the note says it was used."""
    res = _run(_campaign(0), drives_meta={"track": {"road_grade": "flat"}})
    data = res[f"{LOW}.velocity_bins"]
    assert data.extra["grade_sources"]["track"] == "flat"
    assert set(data.extra["ungraded_screen"]) == {"hill"}
    assert "track" in _drives(res)
    assert any("drive track: declared flat" in n for n in data.notes)
    assert not any(n.startswith("WARNING drive track") for n in data.notes)


def test_too_few_common_bins_keeps_the_drive_and_says_so():
    res = _run(_campaign(6), min_common_bins=100)
    assert _drives(res) == {"imu_0", "imu_1", "hill", "track"}
    notes = res[f"{LOW}.velocity_bins"].notes
    assert any("not checked" in n and "min_common_bins" in n for n in notes)


@pytest.mark.parametrize("bad", [{"max_grade_variation_pct": 0.0}, {"max_grade_offset_pct": -1.0},
                                 {"min_common_bins": 1},
                                 {"min_heading_share": 2.0}])
def test_bad_settings_name_the_block(bad):
    data = RlcData(case="low", method="coastdown", samples=pd.DataFrame(), raw=pd.DataFrame(),
                   sample_rate_hz=10.0, funnel=())
    with pytest.raises(RoadLoadParameterError, match="screen_ungraded_drives"):
        screen_ungraded_drives(data, bad, syn.VEHICLE)
