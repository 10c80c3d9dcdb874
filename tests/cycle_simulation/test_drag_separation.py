"""The in-gear drag is taken apart from the road load only where the campaign determines it.

Regression rows (:data:`onroad.simulation.drivetrain_loss.LOSS_COLUMNS`) are built directly: a
two-gear car whose logged torque carries a 0.6 N m drag at the motor and, per drive, a
wheel-force error of the estimated road load (wind, grade, tyres: it differs from drive to
drive). The drag is separated from that error only through the gear ratios, i.e. by drives
that drive the same speeds in both gears.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from onroad import project_config
from onroad.simulation.drivetrain_loss import (
    DRAG_SEPARATED,
    DRAG_UNDETERMINED,
    LOSS_COLUMNS,
    fit_drivetrain_loss,
)

WHEEL_RADIUS_M = 0.36
RATIOS = (15.5, 8.05)
TRUE_DRAG_NM = 0.6
OPTIONS = {"min_intervals": 50, "min_regen_intervals": 10**9, "f_scale_nm": 2.0,
           "nuisance_speed_step_kmh": 10.0, "min_cell_intervals": 20, "max_drag_std_nm": 1.0}


def _drag_at_nm(loss, n_krpm: float = 6.0) -> float:
    """The fitted drag torque at motor speed ``n_krpm`` (1000 1/min), N m."""
    return (loss.gearbox_drag_nm + loss.gearbox_drag_nm_per_krpm * n_krpm
            + loss.gearbox_drag_nm_per_krpm2 * n_krpm ** 2)


def _drive(rng: np.random.Generator, gears: tuple[int, ...], wheel_error_n: float,
           n_rows: int = 400) -> pd.DataFrame:
    """One drive's rows: speeds 40-100 km/h in each of ``gears``, a load of 20-120 N m, the
    logged torque = demand + drag + the drive's road-load error ``wheel_error_n`` (N at the
    wheel) seen at the motor + 0.3 N m noise."""
    parts = []
    for g in gears:
        ratio = RATIOS[g - 1]
        v = rng.uniform(40.0, 100.0, n_rows)
        model = rng.uniform(20.0, 120.0, n_rows)
        arm_m = WHEEL_RADIUS_M / ratio
        logged = model + TRUE_DRAG_NM + wheel_error_n * arm_m + rng.normal(0.0, 0.3, n_rows)
        n_krpm = v / 3.6 / WHEEL_RADIUS_M * ratio * 60.0 / (2 * np.pi) / 1000.0
        parts.append(pd.DataFrame({
            "residual_nm": logged - model, "t_pos_nm": model, "t_neg_nm": 0.0, "n_krpm": n_krpm,
            "rotor_accel": 0.0, "gear": g, "wheel_to_motor_m": arm_m, "case": "medium",
            "speed_kmh": v, "logged_nm": logged}))
    return pd.concat(parts, ignore_index=True)[list(LOSS_COLUMNS)]


def test_drives_in_both_gears_separate_the_drag_from_a_road_load_error():
    """Every drive drives 40-100 km/h in both gears with its own road-load error (up to
    +-40 N): the drag is found within 0.2 N m of the truth (the torque gain, fitted with it,
    takes up a little) and kept apart from the error."""
    rng = np.random.default_rng(3)
    frames = [_drive(rng, (1, 2), e) for e in rng.uniform(-40.0, 40.0, 6)]
    loss = fit_drivetrain_loss(frames, OPTIONS)
    assert loss.drag_source == DRAG_SEPARATED
    assert abs(_drag_at_nm(loss) - TRUE_DRAG_NM) < 0.2
    assert not any("not determined" in n for n in loss.notes)


def test_a_drag_the_campaign_does_not_determine_is_not_taken_apart():
    """The drives of gear 1 and those of gear 2 are different drives, each with its own
    road-load error: the 'separated' drag is then the difference of a few drives' errors
    (the fit without one drive moves it by N m). The fit says so and fits the drag with the
    road load instead; the drag it then finds stays within 1 N m of the truth, where the
    separation is off by more than that."""
    rng = np.random.default_rng(5)
    errors = [50.0, -45.0, 15.0, 55.0, -35.0, -55.0]
    frames = [_drive(rng, (1 + i % 2,), e) for i, e in enumerate(errors)]
    strict = fit_drivetrain_loss(frames, OPTIONS)
    assert strict.drag_source == DRAG_UNDETERMINED
    assert any("jackknife" in n and "not determined" in n for n in strict.notes)
    lax = fit_drivetrain_loss(frames, {**OPTIONS, "max_drag_std_nm": 1e9})
    assert lax.drag_source == DRAG_SEPARATED
    assert abs(_drag_at_nm(lax) - TRUE_DRAG_NM) > 1.0
    assert abs(_drag_at_nm(strict) - TRUE_DRAG_NM) < abs(_drag_at_nm(lax) - TRUE_DRAG_NM)


def test_the_project_default_rejects_a_separation_that_moves_the_drag_by_a_few_newtons():
    """Per-drive road-load errors of up to +-17 N (a breeze, a warmer tyre), each gear driven by
    other drives: the jackknife std of the separated drag is ~0.7 N m. The former limit (1 N m)
    took that separation, a drag 0.4 N m (~9 N at the wheels in top gear, ~2 % of a motorway
    road load) too high; the project's conf default leaves it out and fits the drag with the
    road load, within 0.15 N m of the truth."""
    default = project_config.project_parameters()["cycle_simulation"]["replay"][
        "drivetrain_loss_fit"]["max_drag_std_nm"]
    rng = np.random.default_rng(5)
    errors = [0.3 * e for e in (50.0, -45.0, 15.0, 55.0, -35.0, -55.0)]
    frames = [_drive(rng, (1 + i % 2,), e) for i, e in enumerate(errors)]
    former = fit_drivetrain_loss(frames, {**OPTIONS, "max_drag_std_nm": 1.0})
    assert former.drag_source == DRAG_SEPARATED
    assert _drag_at_nm(former) - TRUE_DRAG_NM > 0.3
    loss = fit_drivetrain_loss(frames, {**OPTIONS, "max_drag_std_nm": default})
    assert loss.drag_source == DRAG_UNDETERMINED
    assert any("jackknife" in n and f"max_drag_std_nm {default:g}" in n for n in loss.notes)
    assert abs(_drag_at_nm(loss) - TRUE_DRAG_NM) < 0.15


def test_too_few_drives_to_check_the_separation_are_said_so():
    """Two drives cannot give a jackknife: the drag is fitted with the road load and the note
    says why."""
    rng = np.random.default_rng(7)
    frames = [_drive(rng, (1, 2), e) for e in (10.0, -10.0)]
    loss = fit_drivetrain_loss(frames, OPTIONS)
    assert loss.drag_source == DRAG_UNDETERMINED
    assert any("three needed" in n for n in loss.notes)
