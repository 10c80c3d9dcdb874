"""Fixtures of the cycle-simulation tests (helpers in ``cs_synthetic``)."""

from __future__ import annotations

import pandas as pd
import pytest

from .cs_synthetic import make_vehicle, synthetic_primary


@pytest.fixture
def vehicle() -> dict:
    return make_vehicle(2)


@pytest.fixture
def simulation_params() -> dict:
    return {"regeneration": {"enabled": False, "max_torque_nm": None, "max_power_w": 150000.0,
                             "min_speed_kmh": 5.0},
            "aux_power_w": 0.0, "gearbox_efficiency": 1.0, "min_efficiency": 0.05,
            "fallback_hysteresis_kmh": 5.0}


@pytest.fixture(scope="session")
def primary() -> pd.DataFrame:
    return synthetic_primary(3)


@pytest.fixture
def replay_params() -> dict:
    return {
        "regeneration": {"enabled": True, "max_torque_nm": None, "max_power_w": 150000.0,
                         "min_speed_kmh": 5.0},
        "aux_power_w": 0.0,
        "idle_power_w": "estimate",
        "idle_max_abs_torque_nm": 2.0,
        "drivetrain_loss": "conf",
        "drivetrain_loss_fit": {"cross_validate": True, "min_speed_kmh": 10.0,
                                "max_abs_accel_mps2": 2.0, "shift_guard_intervals": 10,
                                "f_scale_nm": 2.0, "min_intervals": 200,
                                "max_efficiency_loss": 0.1},
        "smoothing": {"method": "none"},
        # the synthetic vehicle (cs_synthetic, blend=False) regenerates every braking force up to
        # its motor limits, at any deceleration: keeping the share above the drives' hardest
        # braking is its truth (the project's default assumes friction takes harder braking)
        "blending": {"above_observed_decel": "constant_share"},
        "grade_source": "altitude",
        "altitude_window_m": 200.0,
        "grade_min_speed_kmh": 5.0,
        "max_abs_grade": 0.3,
        "use_measured_neutral": True,
        "use_measured_brake": True,
        "min_valid_samples": 50,
        "min_distance_km": 0.5,
    }
