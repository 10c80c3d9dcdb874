"""The physical loss model used outside (and in the holes of) a driving-data map: it recovers a
known loss, and with a map that has a coverage hole at low load (as an on-road gear-1 map) the
energy of low-load operating points is close to the full map's, where the former fills (nearest
node's constant loss outside, linear loss across holes) overstate it."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.physics.road_load import RoadLoad
from onroad.simulation import VehicleSetup
from onroad.simulation.loss_model import (
    LossModelError,
    fit_gear_models,
    fit_loss_model,
    settings,
    with_model_holes,
)
from onroad.simulation.parameter_sets import build_setup
from onroad.simulation.electrical_power import electrical_power_w

RPM_TO_RADPS = np.pi / 30.0


def true_loss_w(rpm, torque_nm):
    """A drive's loss: standby, iron (w, w^2), conduction (|T|), copper (T^2), W."""
    w = np.asarray(rpm) * RPM_TO_RADPS
    t = np.abs(np.asarray(torque_nm))
    return 250.0 + 0.9 * w + 1.5e-3 * w ** 2 + 1.2 * t + 0.15 * t ** 2


def map_table(keep=lambda s, t: np.ones_like(s, bool), sign=1.0) -> pd.DataFrame:
    s, t = np.meshgrid(np.arange(250.0, 12001.0, 250.0), np.arange(5.0, 301.0, 5.0), indexing="ij")
    k = keep(s, t)
    s, t = s[k], t[k] * sign
    m = np.abs(s * RPM_TO_RADPS * t)
    loss = true_loss_w(s, t)
    eta = m / (m + loss) if sign > 0 else (m - loss) / m
    df = pd.DataFrame({"motor_speed_rpm": s, "motor_torque_nm": t, "efficiency": eta})
    return df[(df.efficiency > 0.05) & (df.efficiency <= 1.0)]


def holed(s, t):
    """Covered as a campaign covers gear 1: low speeds only above 70 N m, a hole of 20-60 N m
    at 4000-8000 1/min (between two constant-speed lines), nothing below 1000 1/min."""
    low_speed = (s < 4000.0) & (t < 70.0)
    hole = (s > 4000.0) & (s < 8000.0) & (t > 20.0) & (t < 60.0)
    return ~low_speed & ~hole & (s >= 1000.0)


def one_gear(mot: EfficiencyLookup, fallback: str, block=None) -> VehicleSetup:
    tables = {"motoring": {1: mot.to_table()}, "regen": {}, "road_load": RoadLoad(100.0, 0, 0.02)}
    vehicle = {"test_mass_kg": 2000.0, "wheel_radius_m": 0.35, "gear_ratios": [10.0],
               "rotating_mass_effective_kg": 50.0}
    sim = {"outside_map_fallback": fallback, "outside_map_loss_model": block or {},
           "regeneration": {"enabled": False}}
    src = {"road_load": "estimated", "efficiency_map": "estimated", "shift_strategy": "estimated"}
    return build_setup("t", src, vehicle, tables, {}, sim, "normal")


def test_fit_recovers_a_known_loss_model():
    lk = EfficiencyLookup.from_table(map_table())
    model = fit_loss_model([lk], {"terms": ["const", "w", "ww", "t", "tt"]})
    assert model.rms_relative < 1e-6
    np.testing.assert_allclose(model.coefficients, [250.0, 0.9, 1.5e-3, 1.2, 0.15], rtol=1e-4)
    rpm, trq = np.array([300.0, 3000.0, 11000.0]), np.array([2.0, 8.0, 250.0])
    np.testing.assert_allclose(model.loss_power_w(rpm, -trq), true_loss_w(rpm, trq), rtol=1e-6)


def test_pooled_gear_model_uses_motoring_and_regen_nodes_alike():
    mot = EfficiencyLookup.from_table(map_table(lambda s, t: s < 6000.0))
    reg = EfficiencyLookup.from_table(map_table(lambda s, t: s >= 6000.0, sign=-1.0))
    (m,), (r,) = fit_gear_models([mot], [reg], {"pool": "gear"})
    assert m is r and m.n_nodes == int(mot.covered.sum() + reg.covered.sum())
    np.testing.assert_allclose(m.loss_power_w([9000.0], [30.0]), true_loss_w(9000.0, 30.0),
                               rtol=1e-3)   # a speed only the regen nodes cover


def test_low_load_energy_with_a_coverage_hole_is_close_to_the_full_maps():
    """Urban operating points (1000-6000 1/min, 5-40 N m): with the holed map the loss-model
    energy is within 0.5 % of the full map's; constant loss (outside) with the linear hole fill
    overstates it by more than 1.5 %, and the points outside the coverage are flagged either way."""
    full = one_gear(EfficiencyLookup.from_table(map_table()), "constant_loss")
    hole = EfficiencyLookup.from_table(map_table(holed))
    rng = np.random.default_rng(1)
    rpm = rng.uniform(1000.0, 6000.0, 4000)
    trq = rng.uniform(5.0, 40.0, 4000)
    gear = np.zeros(rpm.size, int)
    e_true = electrical_power_w(full, gear, rpm, trq)[0].sum()
    new = electrical_power_w(one_gear(hole, "loss_model"), gear, rpm, trq)
    old = electrical_power_w(one_gear(hole, "constant_loss", {"hole_fill": "linear"}), gear,
                             rpm, trq)
    assert abs(new[0].sum() / e_true - 1.0) < 0.005
    assert old[0].sum() / e_true - 1.0 > 0.015
    assert new[2].any() and new[2].tolist() == old[2].tolist()


def test_hole_fill_keeps_covered_nodes_and_follows_the_model_in_holes():
    hole = EfficiencyLookup.from_table(map_table(holed))
    model = fit_loss_model([hole])
    filled = with_model_holes(hole, model)
    cov = hole.covered
    np.testing.assert_array_equal(filled.loss_grid_w[cov], hole.loss_grid_w[cov])
    s, t = np.meshgrid(hole.speed_axis_rpm, hole.torque_axis_nm, indexing="ij")
    inside_hole = ~cov & np.isfinite(hole.loss_grid_w)
    err_new = np.abs(filled.loss_grid_w[inside_hole] - true_loss_w(s, t)[inside_hole]).max()
    err_old = np.abs(hole.loss_grid_w[inside_hole] - true_loss_w(s, t)[inside_hole]).max()
    assert err_new < 0.2 * err_old


def test_too_few_nodes_no_model_and_bad_settings_are_named():
    tiny = EfficiencyLookup.from_table(map_table(lambda s, t: (s < 600.0) & (t < 20.0)))
    assert fit_loss_model([tiny]) is None
    su = one_gear(tiny, "loss_model")
    assert su.motoring_loss_models == (None,)
    assert any("too few covered nodes" in n for n in su.notes)
    electrical_power_w(su, np.zeros(1, int), np.array([5000.0]), np.array([50.0]))  # no crash
    with pytest.raises(LossModelError, match="terms"):
        settings({"terms": ["t3"]})
    with pytest.raises(LossModelError, match="pool"):
        settings({"pool": "all"})
