"""The simulation core: closed-form wheel energy, time-step independence, efficiency and
regeneration bookkeeping, gear selection with hysteresis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from .cs_synthetic import UPSHIFT, make_vehicle, map_table, shift_boundary, trapezoid_cycle
from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.physics.road_load import RoadLoad
from onroad.simulation import (
    RegenSettings,
    ShiftStrategy,
    SimulationSetupError,
    VehicleSetup,
    cycle_from_frame,
    interval_kinematics,
    select_gears,
    simulate,
)
from onroad.simulation.electrical_power import electrical_power_w
from onroad.simulation.shift import ShiftStrategyError, left_of_polyline

CYCLES_DIR = Path(__file__).resolve().parents[2] / "data" / "01_raw" / "cycles"
RL = RoadLoad(184.0, 0.17, 0.0259)
M_KG, M_ROT_KG, R_M = 2432.0, 69.2, 0.358


def constant_map(eta: float, sign: float = 1.0) -> EfficiencyLookup:
    s, t = np.meshgrid([0.0, 20000.0], np.array([1e-3, 500.0]) * sign, indexing="ij")
    return EfficiencyLookup.from_table(pd.DataFrame(
        {"motor_speed_rpm": s.ravel(), "motor_torque_nm": t.ravel(), "efficiency": eta}))


def setup(n_gears=2, maps=None, regen=None, strategy="normal", **kw) -> VehicleSetup:
    ratios = (15.56, 8.16)[:n_gears]
    mot = maps or tuple(EfficiencyLookup.from_table(map_table(g, "motoring")) for g in (1, 2))
    reg = tuple(EfficiencyLookup.from_table(map_table(g, "regen")) for g in (1, 2))
    ss = None
    if n_gears == 2 and strategy:
        ss = ShiftStrategy.from_tables(shift_boundary(strategy), {"braking_speed_kmh": 40.0})
    return VehicleSetup("t", RL, M_KG, M_ROT_KG, R_M, ratios, tuple(mot)[:n_gears],
                        reg[:n_gears], ss, 357.0, 16000.0, regen=regen or RegenSettings(), **kw)


def closed_form_wheel_kwh(v_mps, a, d, cruise_s, rl=RL, m_eff=M_KG + M_ROT_KG):
    """Independent integration of F(v)*v over the trapezoid (positive and negative parts)."""
    def road_work(vmax, rate):  # integral of F(3.6 u) u du / rate, u from 0 to vmax
        return (rl.f0_n * vmax**2 / 2 + rl.f1_n_per_kmh * 3.6 * vmax**3 / 3
                + rl.f2_n_per_kmh2 * 3.6**2 * vmax**4 / 4) / rate
    kinetic = 0.5 * m_eff * v_mps**2
    positive = road_work(v_mps, a) + kinetic + float(rl.force_n(3.6 * v_mps)) * v_mps * cruise_s
    negative = road_work(v_mps, d) - kinetic
    return positive / 3.6e6, negative / 3.6e6


@pytest.mark.parametrize("rate_hz", [1.0, 10.0])
def test_wheel_energy_matches_closed_form_integration(rate_hz):
    frame, _ = trapezoid_cycle(rate_hz)
    c = cycle_from_frame(frame, "trapezoid")
    res = simulate(interval_kinematics(c.time_s, c.speed_kmh), setup())
    pos, neg = closed_form_wheel_kwh(30.0, 1.5, 2.5, 300.0)
    assert res.summary["wheel_positive_kwh"] == pytest.approx(pos, rel=1e-3)
    assert res.summary["wheel_negative_kwh"] == pytest.approx(neg, rel=1e-3)
    assert res.summary["distance_km"] == pytest.approx((30 * 10 + 9000 + 30 * 6) / 1000, rel=1e-9)


def test_constant_efficiency_gives_wheel_energy_over_eta_and_no_braking_credit():
    eta = 0.8
    s = setup(maps=(constant_map(eta), constant_map(eta)))
    frame, _ = trapezoid_cycle()
    c = cycle_from_frame(frame, "trapezoid")
    r = simulate(interval_kinematics(c.time_s, c.speed_kmh), s)
    assert r.summary["energy_kwh"] == pytest.approx(r.summary["wheel_positive_kwh"] / eta, rel=1e-9)
    assert r.summary["regen_kwh"] == 0.0
    assert r.summary["friction_brake_kwh"] == pytest.approx(r.summary["wheel_negative_kwh"])


def test_regeneration_recovers_braking_energy_within_its_limits():
    frame, _ = trapezoid_cycle()
    c = cycle_from_frame(frame, "trapezoid")
    kin = interval_kinematics(c.time_s, c.speed_kmh)
    reg = (constant_map(0.9, -1.0), constant_map(0.9, -1.0))
    mot = (constant_map(0.8), constant_map(0.8))
    base = dict(maps=mot)
    unlimited = setup(regen=RegenSettings(True, 1e9, float("inf"), 0.0), **base)
    unlimited = VehicleSetup(**{**unlimited.__dict__, "regen_maps": reg})
    r = simulate(kin, unlimited)
    assert r.summary["regen_kwh"] == pytest.approx(0.9 * r.summary["wheel_negative_kwh"], rel=1e-9)
    limited = VehicleSetup(**{**unlimited.__dict__,
                              "regen": RegenSettings(True, None, 50_000.0, 5.0)})
    rl_ = simulate(kin, limited)
    p_reg = rl_.series["regen_mechanical_power_w"]
    assert p_reg.min() >= -50_000.0 - 1e-6
    assert (p_reg[rl_.series["speed_kmh"] < 5.0] == 0).all()
    assert rl_.summary["friction_brake_kwh"] < 0.0  # 170 kW of braking, 50 kW recovered
    assert r.summary["friction_brake_kwh"] == pytest.approx(0.0, abs=1e-12)
    assert r.summary["regen_kwh"] < rl_.summary["regen_kwh"] < 0.0


def test_regen_on_without_regen_map_is_refused():
    s = setup()
    with pytest.raises(SimulationSetupError, match="no regen map"):
        VehicleSetup(**{**s.__dict__, "regen": RegenSettings(True), "regen_maps": (None, None)})


@pytest.mark.parametrize("name", ["wltc_class3b", "ftp75", "us06"])
@pytest.mark.parametrize("regen", [False, True])
def test_1hz_and_10hz_versions_of_a_cycle_give_the_same_energy(name, regen):
    c = cycle_from_frame(pd.read_csv(CYCLES_DIR / f"{name}.csv"), name)
    s = setup(regen=RegenSettings(regen, None, 150_000.0, 5.0))
    e1 = simulate(interval_kinematics(c.time_s, c.speed_kmh), s).summary
    c10 = c.resampled(10.0)
    e10 = simulate(interval_kinematics(c10.time_s, c10.speed_kmh), s).summary
    assert e10["n_intervals"] == 10 * e1["n_intervals"]
    assert e10["energy_kwh"] == pytest.approx(e1["energy_kwh"], rel=0.005)
    assert e10["distance_km"] == pytest.approx(e1["distance_km"], rel=1e-9)


def test_aux_power_adds_power_times_duration():
    frame, _ = trapezoid_cycle()
    c = cycle_from_frame(frame, "trapezoid")
    kin = interval_kinematics(c.time_s, c.speed_kmh)
    e0 = simulate(kin, setup()).summary["energy_kwh"]
    e1 = simulate(kin, setup(aux_power_w=1000.0)).summary["energy_kwh"]
    assert e1 - e0 == pytest.approx(1000.0 * c.duration_s / 3.6e6, rel=1e-9)


def test_efficiency_outside_map_is_counted():
    narrow = EfficiencyLookup.from_table(map_table(1, "motoring").query("motor_speed_rpm <= 4000"))
    s = setup(n_gears=1, maps=(narrow,))
    c = cycle_from_frame(pd.read_csv(CYCLES_DIR / "hwfet.csv"), "hwfet")
    r = simulate(interval_kinematics(c.time_s, c.speed_kmh), s)
    fast = (r.series["motor_speed_rpm"] > 4000) & (r.series["mechanical_power_w"] > 0)
    assert r.summary["n_outside_map"] >= fast.sum() > 0


def test_single_speed_vehicle_stays_in_gear_one():
    c = cycle_from_frame(pd.read_csv(CYCLES_DIR / "us06.csv"), "us06")
    r = simulate(interval_kinematics(c.time_s, c.speed_kmh), setup(n_gears=1, strategy=None))
    assert set(r.series["gear"]) == {1}
    assert r.summary["n_gear_changes"] == 0


def test_two_gears_without_strategy_is_refused():
    with pytest.raises(SimulationSetupError, match="shift strategy"):
        setup(strategy=None)


# ---------------------------------------------------------------- gear selection


def test_left_of_polyline_follows_the_staircase_and_extends_vertically():
    ps, pt = zip(*UPSHIFT["normal"])
    v = np.array([70.0, 80.0, 80.0, 90.0, 95.0, 74.0, 76.0, 91.0])
    t = np.array([50.0, 50.0, 200.0, 300.0, 300.0, -100.0, -100.0, 1000.0])
    expect = [True, False, True, True, False, True, False, True]
    assert left_of_polyline(v, t, ps, pt).tolist() == expect
    # orientation of the polyline does not matter
    assert left_of_polyline(v, t, ps[::-1], pt[::-1]).tolist() == expect


def _gears(speed, torque1, braking=None, mode="normal"):
    s = ShiftStrategy.from_tables(shift_boundary(mode), {"braking_speed_kmh": 40.0})
    speed = np.asarray(speed, float)
    t1 = np.asarray(torque1, float)
    torque = np.vstack([t1, t1 * 8.16 / 15.56])
    rpm = np.vstack([speed * 15.56, speed * 8.16]) / 3.6 / R_M * 30 / np.pi
    brk = np.zeros(speed.size, bool) if braking is None else np.asarray(braking, bool)
    return select_gears(speed, torque, rpm, brk, s, 16000.0)


def test_hysteresis_upshift_at_boundary_downshift_at_free_deceleration_speed():
    up = np.arange(0.0, 100.0, 1.0)
    down = np.arange(100.0, 0.0, -1.0)
    g = _gears(np.r_[up, down], np.r_[np.full(up.size, 50.0), np.full(down.size, 5.0)])
    speed = np.r_[up, down]
    first2 = speed[np.argmax(g == 2)]
    assert first2 == 75.0                          # light load: vertical part at 75 km/h
    back1 = speed[up.size + np.argmax(g[up.size:] == 1)]
    assert back1 == 53.0                           # free deceleration: below 54 km/h
    hold = (speed > 54) & (speed < 75) & (np.arange(speed.size) >= up.size)
    assert (g[hold] == 2).all()                    # hysteresis band held in gear 2


def test_high_torque_upshifts_later_and_braking_delays_the_downshift():
    up = np.arange(0.0, 100.0, 1.0)
    g = _gears(up, np.full(up.size, 250.0))
    assert up[np.argmax(g == 2)] == 92.0
    down = np.arange(100.0, 0.0, -1.0)
    g = _gears(np.r_[up, down], np.r_[np.full(up.size, 250.0), np.full(down.size, -100.0)],
               braking=np.r_[np.zeros(up.size), np.ones(down.size)])
    speed = np.r_[up, down]
    assert speed[up.size + np.argmax(g[up.size:] == 1)] == 39.0


def test_motor_speed_limit_forces_the_upshift():
    up = np.arange(0.0, 150.0, 1.0)
    g = _gears(up, np.full(up.size, 400.0))  # above the boundary's torque range: v_up = 92
    assert (g[up > 92] == 2).all()
    s = ShiftStrategy.from_tables(pd.DataFrame({"direction": "up", "vehicle_speed_kmh": [300, 300],
                                                "motor_torque_nm": [0, 400]}), None)
    rpm1 = up * 15.56 / 3.6 / R_M * 30 / np.pi
    g = select_gears(up, np.vstack([up * 0, up * 0]), np.vstack([rpm1, rpm1 / 2]),
                     np.zeros(up.size, bool), s, 16000.0)
    assert up[np.argmax(g == 2)] == pytest.approx(np.ceil(16000 / (15.56 / 3.6 / R_M * 30 / np.pi)))


def test_hold_gear_and_bad_tables():
    s = ShiftStrategy.holding(2)
    g = select_gears(np.ones(5), np.ones((2, 5)), np.ones((2, 5)), np.zeros(5, bool), s)
    assert set(g) == {2}
    with pytest.raises(ShiftStrategyError, match="upshift polyline"):
        ShiftStrategy.from_tables(shift_boundary("normal").query("direction == 'down'"), None)
    with pytest.raises(ShiftStrategyError, match="lacks columns"):
        ShiftStrategy.from_tables(pd.DataFrame({"speed": [1, 2]}), None)
    with pytest.raises(ShiftStrategyError, match="only one- and two-gear"):
        select_gears(np.ones(3), np.ones((3, 3)), np.ones((3, 3)), np.zeros(3, bool), s)


def test_vehicle_dict_helper_is_consistent():
    assert make_vehicle(1)["gear_ratios"] == [15.56]


def test_idle_power_is_drawn_only_while_the_motor_delivers_no_torque():
    frame, (t1, t2, t3) = trapezoid_cycle()
    c = cycle_from_frame(frame, "trapezoid")
    kin = interval_kinematics(c.time_s, c.speed_kmh)
    r0 = simulate(kin, setup())
    r1 = simulate(kin, setup(idle_power_w=300.0))
    no_torque_s = (t3 - t2) + (c.time_s[-1] - t3)   # braking without regen, then standstill
    assert r1.summary["idle_kwh"] == pytest.approx(300.0 * no_torque_s / 3.6e6, rel=1e-9)
    assert r1.summary["energy_kwh"] - r0.summary["energy_kwh"] == pytest.approx(r1.summary["idle_kwh"])


def test_outside_map_constant_loss_fallback_keeps_the_nodes_loss_power():
    """A lab-like grid from 10 N m; the true loss is torque-independent (500 W). Below the grid
    the constant-loss fallback is exact, the plain nearest-efficiency fallback is not; both
    count the sample as outside."""
    s, t = np.meshgrid(np.arange(1000.0, 10001.0, 1000.0), np.arange(10.0, 201.0, 10.0), indexing="ij")
    p = s * np.pi / 30 * t
    lab = EfficiencyLookup.from_table(pd.DataFrame({
        "motor_speed_rpm": s.ravel(), "motor_torque_nm": t.ravel(), "efficiency": (p / (p + 500.0)).ravel()}))
    rpm, trq = np.array([5000.0, 5000.0]), np.array([4.0, 150.0])
    res = {}
    for fb in ("constant_loss", "nearest"):
        su = setup(n_gears=1, maps=(lab,), outside_map_fallback=fb)
        res[fb] = electrical_power_w(su, np.zeros(2, int), rpm, trq)
    p_mech = rpm * np.pi / 30 * trq
    np.testing.assert_allclose(res["constant_loss"][0], p_mech + 500.0, rtol=1e-9)
    assert res["nearest"][0][0] < p_mech[0] + 400.0      # nearest efficiency: loss shrinks with P
    assert res["constant_loss"][2].tolist() == [True, False] == res["nearest"][2].tolist()
    with pytest.raises(SimulationSetupError, match="outside_map_fallback"):
        setup(outside_map_fallback="linear")
