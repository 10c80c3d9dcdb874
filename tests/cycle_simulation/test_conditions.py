"""The replay's road load at a drive's own conditions: the inverse of the reference-conditions
correction (GTR 15 §4.5.5) for the corrections the estimate applied."""

from __future__ import annotations

import pytest

from onroad.physics.reference_conditions import correct_to_reference
from onroad.physics.road_load import RoadLoad
from onroad.simulation.conditions import reference_road_load


def _block(corr) -> dict:
    """A results-contract model with its ``reference_conditions`` block."""
    rl = corr.road_load
    return {"reference_conditions": {
        "f0_n": rl.f0_n, "f1_n_per_kmh": rl.f1_n_per_kmh, "f2_n_per_kmh2": rl.f2_n_per_kmh2,
        "standard": "gtr15", "corrections": list(corr.applied), "inputs": dict(corr.inputs)}}


@pytest.mark.parametrize("weighed", [True, False])
def test_the_reference_road_load_goes_back_to_the_conditions_and_mass_it_was_driven_at(weighed):
    """A road load driven at 4 degC, 96 kPa and m_av 3 % above the test mass, corrected to
    reference conditions and taken back to 4 degC / 96 kPa, is the as-driven road load again:
    the test-mass correction K1 (f0 scaled to TM) is undone too, because the replayed drives ran
    at m_av. Without weighings no K1 was applied and none is undone."""
    driven = RoadLoad(180.0, 0.10, 0.0250)
    masses = {"mass_before_kg": 2505.0, "mass_after_kg": 2505.0} if weighed else {}
    corr = correct_to_reference(driven, ambient_temperature_c=4.0, ambient_pressure_kpa=96.0,
                                test_mass_kg=2432.0, **masses)
    assert ("test_mass" in corr.applied) == weighed
    back = reference_road_load(_block(corr)).at(4.0, 96.0)
    assert back.f0_n == pytest.approx(driven.f0_n, rel=1e-9)
    assert back.f1_n_per_kmh == pytest.approx(driven.f1_n_per_kmh, rel=1e-9)
    assert back.f2_n_per_kmh2 == pytest.approx(driven.f2_n_per_kmh2, rel=1e-9)
