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


def _run(primary: pd.DataFrame, enabled: bool = True, **extra) -> dict:
    block = {"screen_ungraded_drives": {"enabled": enabled, **extra}}
    return run_cases(primary, syn.VEHICLE, [LOW], overrides={"rlc_coastdown": {"low": block}})


def _rmse_n(res: dict) -> float:
    m = res[f"{LOW}.road_load"]
    est = RoadLoad(m["f0_n"], m["f1_n_per_kmh"], m["f2_n_per_kmh2"], m["v_min_kmh"], m["v_max_kmh"])
    return rmse_between_n(est, syn.TRUTH["low"])


def _drives(res: dict) -> set[str]:
    return set(res[f"{LOW}.velocity_bins"].samples["drive"].astype(str))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_drive_on_a_road_of_unknown_grade_is_left_out_and_a_flat_one_kept(seed):
    """Two IMU drives, one drive on a ±0.8 % road and one on a flat track, neither with a grade
    source. Kept uncorrected, the hill puts 14-24 N of error into the fit (seeds 0-2); screened,
    it deviates > 100 N from the graded drives (limit 0.2 % = 48 N) and is left out, the track
    (< 12 N) stays, and the fit is within 6 N of the truth."""
    primary = _campaign(seed)
    screened, kept = _run(primary), _run(primary, enabled=False)
    assert _rmse_n(kept) > 12.0
    assert _rmse_n(screened) < 6.0
    assert _drives(screened) == {"imu_0", "imu_1", "track"}
    assert "hill" in _drives(kept)
    table = screened[f"{LOW}.velocity_bins"].extra["ungraded_screen"]
    assert table["hill"]["left_out"] and table["hill"]["rms_n"] > 80.0
    assert not table["track"]["left_out"] and table["track"]["rms_n"] < 12.0
    row = next(r for r in screened[f"{LOW}.velocity_bins"].funnel
               if r["step"] == "screen_ungraded_drives")
    assert "left out: ['hill']" in row["note"] and "0.2 % grade" in row["note"]
    notes = screened[f"{LOW}.velocity_bins"].notes
    assert any("drive hill" in n and "max_grade_equivalent_pct" in n for n in notes)


def test_without_graded_drives_nothing_is_screened():
    """Only drives without a grade source: nothing to check against; the hill stays with the
    choose_speed_signal warning."""
    res = _run(_campaign(3, graded=False))
    assert _drives(res) == {"hill", "track"}
    data = res[f"{LOW}.velocity_bins"]
    assert not any(r["step"] == "screen_ungraded_drives" for r in data.funnel)
    assert any(n.startswith("WARNING drive hill") for n in data.notes)


def test_too_few_common_bins_keeps_the_drive_and_says_so():
    res = _run(_campaign(4), min_common_bins=100)
    assert _drives(res) == {"imu_0", "imu_1", "hill", "track"}
    notes = res[f"{LOW}.velocity_bins"].notes
    assert any("not checked" in n and "min_common_bins" in n for n in notes)


@pytest.mark.parametrize("bad", [{"max_grade_equivalent_pct": 0.0}, {"min_common_bins": 0},
                                 {"min_heading_share": 2.0}])
def test_bad_settings_name_the_block(bad):
    data = RlcData(case="low", method="coastdown", samples=pd.DataFrame(), raw=pd.DataFrame(),
                   sample_rate_hz=10.0, funnel=())
    with pytest.raises(RoadLoadParameterError, match="screen_ungraded_drives"):
        screen_ungraded_drives(data, bad, syn.VEHICLE)
