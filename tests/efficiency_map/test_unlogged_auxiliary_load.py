"""A logged auxiliary power that leaves out a load (the 12 V DC/DC load of an export that sums
only heating and air conditioning): the efficiency map counts that load as drive-unit loss,
and vehicle.yml's ``unlogged_auxiliary_power_w`` gives it back.

The synthetic campaign's battery delivers ``T w + P_loss + P_aux`` exactly; here its logged
``aux_power_w`` misses ``MISSING_W`` of ``P_aux``."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic as syn

from onroad.pipelines.efficiency_map.evaluation import compare_points
from onroad.pipelines.efficiency_map.nodes import CHAIN
from onroad.pipelines.ingestion.primary import with_unlogged_auxiliary_load

MISSING_W = 350.0
NO_RECORD = {"power_calibration": None}


def _motoring_errors_pp(primary, vehicle, params) -> np.ndarray:
    """Estimated minus true motoring efficiency of gear 1 at the laboratory grid points, pp."""
    state = CHAIN.run(primary, params["gear1_motoring"], NO_RECORD | {"vehicle": vehicle})
    lab = syn.lab_grid(1, 2, "motoring")
    pts = compare_points(state, lab, params["gear1_motoring"]["compare_with_reference"])
    truth = syn.true_efficiency(1, pts.motor_speed_rpm, pts.motor_torque_nm, "motoring")
    return 100.0 * (pts.efficiency_drive.to_numpy() - truth)


@pytest.fixture(scope="module")
def errors(synthetic_primary, em_params):
    primary, vehicle, _ = synthetic_primary
    short = primary.assign(aux_power_w=primary["aux_power_w"] - MISSING_W)
    given = short.assign(aux_power_w=with_unlogged_auxiliary_load(
        short["aux_power_w"].to_numpy(), MISSING_W))
    return {"complete": _motoring_errors_pp(primary, vehicle, em_params),
            "short": _motoring_errors_pp(short, vehicle, em_params),
            "given": _motoring_errors_pp(given, vehicle, em_params)}


def test_a_load_left_out_of_the_logged_auxiliaries_reads_as_drive_unit_loss(errors):
    """Without the vehicle.yml value the map is low (a constant 350 W of 'loss'), worst at low
    load; with it the map is the one of the complete log."""
    short, complete = errors["short"], errors["complete"]
    assert np.mean(short) < np.mean(complete) - 0.5
    assert np.mean(np.abs(short)) > np.mean(np.abs(complete)) + 0.5
    np.testing.assert_allclose(errors["given"], complete, atol=0.05)


def test_the_value_is_added_where_the_auxiliaries_are_logged_only():
    aux = np.array([400.0, np.nan, 0.0])
    out = with_unlogged_auxiliary_load(aux, 350.0)
    np.testing.assert_array_equal(out[[0, 2]], [750.0, 350.0])
    assert np.isnan(out[1])  # not logged stays not logged
    np.testing.assert_array_equal(with_unlogged_auxiliary_load(aux, None)[[0, 2]], aux[[0, 2]])
    assert aux[0] == 400.0  # the input is not modified
