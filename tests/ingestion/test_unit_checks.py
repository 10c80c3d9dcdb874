"""Unit checks of the logged signals against each other (onroad.pipelines.ingestion.unit_checks):
a CAN speed in mph or m/s leaves its drive out, a GNSS speed in knots, a motor speed in rad/s and
an inverted battery current are removed from their drive, a wrong wheel radius is reported and
kept; through the ingestion nodes, a decoded table in mph is excluded in the report and the other
drive goes on, and a campaign with every speed in mph stops naming the scale to set."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import yaml

from campaign_builder import VEHICLE
from ingestion_testlib import run_nodes
from onroad.config.ingestion import UnitCheckParams
from onroad.datasets.errors import NoUsableDriveError
from onroad.physics.units import KMH_PER_KNOT, KMH_PER_MPH, KMH_PER_MPS, RPM_PER_RADPS
from onroad.pipelines.ingestion.unit_checks import check_drive
from onroad.pipelines.ingestion.unit_findings import apply_findings, propagate_by_source

RADIUS_M, RATIO = 0.35, 9.0
P = UnitCheckParams()


def drive_frame(n: int = 1200, speed_bias: float = 0.015) -> pd.DataFrame:
    """A consistent drive: 10-130 km/h, the CAN speed reading ``speed_bias`` high (a
    speedometer offset inside the tolerance), 30 kW at the wheels, 90 % drive efficiency
    and 500 W of auxiliaries on the battery."""
    t = np.arange(n) / 10.0
    v_true = 70.0 + 60.0 * np.sin(2.0 * np.pi * t / 40.0)  # up to 2.6 m/s^2
    radps = v_true / KMH_PER_MPS / RADIUS_M * RATIO
    mech = np.full(n, 30000.0)
    batt = mech / 0.9 + 500.0
    return pd.DataFrame({
        "vehicle_speed_kmh": v_true * (1.0 + speed_bias), "speed_gnss_kmh": v_true,
        "acceleration_mps2": np.gradient(v_true / KMH_PER_MPS, t),
        "gear_ratio": RATIO, "motor_speed_radps": radps, "motor_speed_rpm": radps * RPM_PER_RADPS,
        "motor_torque_nm": mech / radps, "mechanical_power_w": mech, "battery_power_w": batt,
        "battery_current_a": batt / 400.0, "aux_power_w": 500.0})


def checks(frame: pd.DataFrame, radius_m: float = RADIUS_M, motor_logged: bool = True):
    results = check_drive("d01", frame, radius_m, motor_logged, P)
    return {r.check: r for r in results}, apply_findings(frame, results)


def test_consistent_drive_passes_unchanged():
    found, out = checks(drive_frame())
    assert {r.verdict for r in found.values()} == {"ok"}
    assert found["speed_vs_motor"].value == pytest.approx(1.015, abs=1e-9)
    assert found["speed_vs_gnss"].value == pytest.approx(1.015, abs=1e-9)
    assert found["battery_power"].value == pytest.approx(1.0 / 0.9)  # net of the 500 W aux
    assert out is not None and out.equals(drive_frame())


@pytest.mark.parametrize("unit,factor", [("mph", KMH_PER_MPH), ("m/s", KMH_PER_MPS)])
def test_can_speed_in_another_unit_leaves_the_drive_out(unit, factor):
    frame = drive_frame()
    frame["vehicle_speed_kmh"] /= factor
    found, out = checks(frame)
    assert out is None
    assert found["speed_vs_motor"].verdict == found["speed_vs_gnss"].verdict == \
        f"vehicle_speed in {unit}"
    text = found["speed_vs_motor"].problem
    assert f"scale: {factor}" in text and "vehicle_speed" in text and "left out" in text
    assert "x the GNSS speed" in text and found["speed_vs_gnss"].problem == ""  # one sentence


def test_can_speed_in_mph_found_from_the_motor_speed_alone():
    frame = drive_frame().assign(speed_gnss_kmh=np.nan)
    frame["vehicle_speed_kmh"] /= KMH_PER_MPH
    found, out = checks(frame)
    assert out is None and found["speed_vs_gnss"].verdict == "not_logged"
    assert found["speed_vs_motor"].verdict == "vehicle_speed in mph"


def test_gnss_speed_in_knots_is_removed_from_the_drive():
    frame = drive_frame()
    frame["speed_gnss_kmh"] /= KMH_PER_KNOT
    found, out = checks(frame)
    assert found["speed_vs_gnss"].verdict == "speed_gnss in knots"
    assert "1.852" in found["speed_vs_gnss"].problem
    assert out["speed_gnss_kmh"].isna().all()
    assert out["vehicle_speed_kmh"].equals(frame["vehicle_speed_kmh"])
    assert out["battery_power_w"].notna().all()


def test_motor_speed_in_radps_is_removed_with_the_mechanical_power():
    frame = drive_frame()
    frame["motor_speed_radps"] /= RPM_PER_RADPS  # rad/s values read as 1/min
    found, out = checks(frame)
    assert found["speed_vs_motor"].verdict == "engine_rpm in rad/s"
    assert found["speed_vs_gnss"].verdict == "ok"
    # the battery's sign is checked, its size not: the mechanical power is gone
    assert found["battery_power"].verdict == "ok" and np.isnan(found["battery_power"].value)
    for col in ("motor_speed_rpm", "motor_speed_radps", "mechanical_power_w"):
        assert out[col].isna().all()
    assert out["vehicle_speed_kmh"].notna().all()


def test_inverted_battery_current_is_removed_from_the_drive():
    frame = drive_frame()
    frame[["battery_current_a", "battery_power_w"]] *= -1.0
    found, out = checks(frame)
    assert found["battery_power"].verdict == "hv_battery_current sign inverted"
    assert "scale: -1" in found["battery_power"].problem
    assert out["battery_current_a"].isna().all() and out["battery_power_w"].isna().all()
    assert out["mechanical_power_w"].notna().all()


def test_inverted_torque_is_removed_and_not_taken_for_an_inverted_current():
    """With the torque's sign inverted the regeneration looks like traction against a charging
    battery; the sign checks use the acceleration instead, so only the torque is removed."""
    frame = drive_frame()
    frame[["motor_torque_nm", "mechanical_power_w"]] *= -1.0
    found, out = checks(frame)
    assert found["torque_sign"].verdict == "rear_motor_torque sign inverted"
    assert "rear_motor_torque" in found["torque_sign"].problem
    assert found["battery_power"].verdict == "ok" and np.isnan(found["battery_power"].value)
    assert out["motor_torque_nm"].isna().all() and out["mechanical_power_w"].isna().all()
    assert out["battery_power_w"].notna().all()


def test_a_speed_in_mph_under_a_derived_motor_speed_shows_in_the_power_balance():
    """A single-speed log without motor speed and GNSS: the motor speed comes from the CAN
    speed, so a speed in mph leaves the speed checks nothing to compare, but the drive unit
    then seems to turn 1.6 times the input it gets: reported (not removed: a torque scale of
    0.62 looks the same)."""
    frame = drive_frame().assign(speed_gnss_kmh=np.nan, mechanical_power_w=50000.0,
                                 battery_power_w=50000.0 / 0.9 + 500.0)
    for col in ("vehicle_speed_kmh", "motor_speed_radps", "motor_speed_rpm", "mechanical_power_w"):
        frame[col] /= KMH_PER_MPH
    found, out = checks(frame, motor_logged=False)
    battery = found["battery_power"]
    assert battery.verdict == "inconsistent" and not battery.remove
    assert battery.value == pytest.approx(KMH_PER_MPH / 0.9)
    assert "mph" in battery.problem and "vehicle_speed" in battery.problem
    assert out is not None


def test_a_wrong_wheel_radius_is_reported_and_the_drive_kept():
    found, out = checks(drive_frame(), radius_m=RADIUS_M * 1.15)
    assert found["speed_vs_motor"].verdict == "inconsistent"
    assert "wheel_radius_m" in found["speed_vs_motor"].problem
    assert found["speed_vs_gnss"].verdict == "ok"
    assert out is not None and out.equals(drive_frame())


def test_speed_checks_that_disagree_assume_no_unit():
    """The GNSS speed 1.609 x the CAN speed while the motor speed agrees with the CAN speed: no
    receiver writes such a unit, so the drive is kept and nothing removed."""
    frame = drive_frame()
    frame["speed_gnss_kmh"] *= KMH_PER_MPH
    found, out = checks(frame)
    assert found["speed_vs_motor"].verdict == "ok"
    assert found["speed_vs_gnss"].verdict == "inconsistent"
    assert out is not None and out["speed_gnss_kmh"].notna().all()


def test_too_few_samples_or_a_derived_motor_speed_are_not_checked():
    slow = drive_frame().assign(vehicle_speed_kmh=5.0, speed_gnss_kmh=5.0,
                                motor_speed_radps=5.0 / KMH_PER_MPS / RADIUS_M * RATIO,
                                mechanical_power_w=2000.0, aux_power_w=np.nan)
    found, out = checks(slow)
    assert {r.verdict for r in found.values()} == {"not_checked", "not_logged"}
    assert found["aux_power"].verdict == "not_logged"  # NaN throughout
    found, _ = checks(drive_frame(), motor_logged=False)
    assert found["speed_vs_motor"].verdict == "not_logged"


def _table(path, v_kmh: np.ndarray, divisor: float) -> None:
    """A decoded table in gear 2 whose speed column is ``v_kmh / divisor``."""
    t = 1.7e9 + np.arange(v_kmh.size) * 0.1
    radps = v_kmh / KMH_PER_MPS / VEHICLE["wheel_radius_m"] * VEHICLE["gear_ratios"][1]
    pd.DataFrame({"time": t, "vehicle_speed": v_kmh / divisor,
                  "engine_rpm": radps * RPM_PER_RADPS,
                  "gear_selected": 2, "rear_motor_torque": 120.0, "hv_battery_current": 60.0,
                  "hv_battery_voltage": 800.0}).to_csv(path, index=False)


def _campaign(tmp_path, speeds: dict[str, float]):
    root = tmp_path / "camp"
    (root / "decoded").mkdir(parents=True)
    (root / "vehicle.yml").write_text(yaml.safe_dump(VEHICLE))
    v = 60.0 + 30.0 * np.sin(np.linspace(0.0, 4.0 * np.pi, 1800))
    for name, divisor in speeds.items():
        _table(root / "decoded" / f"{name}.csv", v, divisor)
    return root


def test_a_decoded_table_in_mph_is_excluded_and_the_campaign_goes_on(tmp_path):
    out = run_nodes(_campaign(tmp_path, {"good": 1.0, "in_mph": KMH_PER_MPH}))
    assert set(out["drives_primary"]["drive"]) == {"good"}
    report = out["ingestion_report"].set_index("drive")
    assert report.loc["in_mph", "status"] == "excluded"
    assert "vehicle_speed in" not in report.loc["good", "unit_problem"]
    assert "scale: 1.609344" in report.loc["in_mph", "problem"]
    assert report.loc["in_mph", "speed_ratio_motor"] == pytest.approx(1.0 / KMH_PER_MPH, rel=1e-3)
    assert report.loc["good", "unit_status"] == "ok"
    assert report.loc["good", "speed_ratio_motor"] == pytest.approx(1.0, rel=1e-3)
    from onroad.reporting.ingestion_figures import ingestion_report_figure

    table = ingestion_report_figure(out["ingestion_report"]).data[0]  # the HTML report's table
    cells = dict(zip(table.header.values, table.cells.values))
    row = list(cells["drive"]).index("in_mph")
    assert cells["unit_status"][row] == "excluded" and "1.609344" in cells["unit_problem"][row]


def test_every_drive_in_mph_stops_with_the_scale_to_set(tmp_path):
    root = _campaign(tmp_path, {"a": KMH_PER_MPH, "b": KMH_PER_MPH})
    with pytest.raises(NoUsableDriveError, match=r"scale: 1\.609344.*vehicle_speed"):
        run_nodes(root)
    disabled = run_nodes(root, params={"derive": {"unit_checks": {"enabled": False}}})
    assert set(disabled["drives_primary"]["drive"]) == {"a", "b"}


def test_ambient_signals_in_another_unit_are_removed_and_named():
    frame = drive_frame().assign(ambient_temperature_c=293.15, ambient_pressure_kpa=1013.0)
    found, out = checks(frame)
    assert found["ambient_temperature"].verdict == "ambient_temperature out of range"
    assert "kelvin" in found["ambient_temperature"].problem
    assert "hPa/mbar: divide by 10" in found["ambient_pressure"].problem
    assert out["ambient_temperature_c"].isna().all() and out["ambient_pressure_kpa"].isna().all()
    assert out["vehicle_speed_kmh"].notna().all()
    found, out = checks(drive_frame().assign(ambient_temperature_c=-3.0,
                                             ambient_pressure_kpa=98.2))
    assert found["ambient_pressure"].verdict == "ok" and out["ambient_pressure_kpa"].eq(98.2).all()


def test_a_logged_pressure_in_hpa_gives_way_to_drives_yml(tmp_path):
    """The drive's logged pressure in hPa is removed and drives.yml's kPa value fills it."""
    root = _campaign(tmp_path, {"trip": 1.0})
    table = pd.read_csv(root / "decoded" / "trip.csv").assign(ambient_pressure=1013.0)
    table.to_csv(root / "decoded" / "trip.csv", index=False)
    (root / "drives.yml").write_text(yaml.safe_dump({"trip": {"ambient_pressure_kpa": 98.5}}))
    out = run_nodes(root)
    assert out["drives_primary"]["ambient_pressure_kpa"].eq(98.5).all()
    row = out["ingestion_report"].set_index("drive").loc["trip"]
    assert row["status"] == "partial" and row["ambient_pressure_source"] == "drives.yml"
    assert "1013 kPa" in row["problem"] and "divide by 10" in row["problem"]


def test_a_drive_too_short_to_check_takes_the_finding_of_its_sources_other_drives():
    """Two long decoded drives find the battery current inverted; a 5 s one cannot be checked
    but shares their columns.yml, so it loses the current too; a CAN drive (another map) that
    could not be checked keeps it, and a single finding is not carried over."""
    def inverted(n: int) -> pd.DataFrame:
        f = drive_frame(n)
        f[["battery_current_a", "battery_power_w"]] *= -1.0
        return f

    frames = {"d1": inverted(1200), "d2": inverted(900), "d3": inverted(50), "c1": inverted(50)}
    found = {d: check_drive(d, f, RADIUS_M, True, P) for d, f in frames.items()}
    verdict = {d: {r.check: r.verdict for r in res} for d, res in found.items()}
    assert verdict["d3"]["battery_power"] == verdict["c1"]["battery_power"] == "not_checked"
    source = {"d1": "decoded", "d2": "decoded", "d3": "decoded", "c1": "can"}
    carried = propagate_by_source(found, source, min_drives=2)
    d3 = {r.check: r for r in carried["d3"]}["battery_power"]
    assert d3.verdict == "hv_battery_current sign inverted" and "see drive d1" in d3.problem
    assert apply_findings(frames["d3"], carried["d3"])["battery_current_a"].isna().all()
    assert {r.check: r for r in carried["c1"]}["battery_power"].verdict == "not_checked"
    alone = propagate_by_source({k: found[k] for k in ("d1", "d3")}, source, min_drives=2)
    assert {r.check: r for r in alone["d3"]}["battery_power"].verdict == "not_checked"
    # a GNSS finding reaches no drive without a GNSS export (its check is not_logged there)
    knots = {d: drive_frame().assign(speed_gnss_kmh=lambda f: f["speed_gnss_kmh"] / KMH_PER_KNOT)
             for d in ("g1", "g2")}
    knots["g3"] = drive_frame().assign(speed_gnss_kmh=np.nan)
    found = {d: check_drive(d, f, RADIUS_M, True, P) for d, f in knots.items()}
    carried = propagate_by_source(found, dict.fromkeys(knots, "can"), min_drives=2)
    g3 = {r.check: r for r in carried["g3"]}
    assert g3["speed_vs_gnss"].verdict == "not_logged" and not g3["speed_vs_gnss"].remove


def test_a_time_column_in_ms_declared_as_seconds_excludes_its_table(tmp_path):
    """Rows 100 "s" apart are a 10 Hz log in ms: the table is excluded naming the unit."""
    root = _campaign(tmp_path, {"good": 1.0, "in_ms": 1.0})
    table = pd.read_csv(root / "decoded" / "in_ms.csv")
    table["time"] = (table["time"] - table["time"].iloc[0]) * 1000.0 + 1.7e9
    table.to_csv(root / "decoded" / "in_ms.csv", index=False)
    out = run_nodes(root)
    report = out["ingestion_report"].set_index("drive")
    assert report.loc["in_ms", "status"] == "excluded"
    assert "set `time: {unit: ms}`" in report.loc["in_ms", "problem"]
    assert set(out["drives_primary"]["drive"]) == {"good"}


def test_an_auxiliary_power_in_kw_read_as_w_is_removed_and_a_mostly_idle_heater_is_not():
    kw = drive_frame().assign(aux_power_w=np.linspace(0.3, 0.5, 1200))  # 300-500 W in kW
    found, out = checks(kw)
    assert found["aux_power"].verdict == "dcdc_power_hv kW read as W"
    assert "scale: 1000" in found["aux_power"].problem
    assert out["aux_power_w"].isna().all() and out["battery_power_w"].notna().all()
    heater = np.where(np.arange(1200) % 10 == 0, 3000.0, 0.0)  # on 10 % of the time: median 0
    found, out = checks(drive_frame().assign(aux_power_w=heater))
    assert found["aux_power"].verdict == "ok" and out["aux_power_w"].eq(heater).all()
    found, _ = checks(drive_frame().assign(aux_power_w=350e3))  # W scaled by 1000
    assert found["aux_power"].verdict == "dcdc_power_hv W scaled as kW"


def test_a_header_in_mph_converts_its_column_and_the_report_says_so(tmp_path):
    """``Speed [mph]`` mapped without a scale: read as mph (the drive passes the speed check
    against the motor speed), and the report's unit_problem names the conversion."""
    root = _campaign(tmp_path, {"trip": KMH_PER_MPH})
    table = pd.read_csv(root / "decoded" / "trip.csv").rename(columns={"vehicle_speed": "Speed [mph]"})
    table.to_csv(root / "decoded" / "trip.csv", index=False)
    (root / "decoded" / "columns.yml").write_text(yaml.safe_dump({"signals": {
        "vehicle_speed": {"column": "Speed [mph]"},
        **{c: {"column": c} for c in ("engine_rpm", "gear_selected", "rear_motor_torque",
                                       "hv_battery_current", "hv_battery_voltage")}}}))
    out = run_nodes(root)
    row = out["ingestion_report"].set_index("drive").loc["trip"]
    assert row["status"] == "ok" and row["unit_status"] == "ok"
    assert row["speed_ratio_motor"] == pytest.approx(1.0, rel=1e-3)
    assert "'mph'" in row["unit_problem"] and "converted to km/h" in row["unit_problem"]
    assert "converted to km/h" in out["decode_log"].set_index("drive").loc["trip", "signal_notes"]
    assert out["drives_primary"]["vehicle_speed_kmh"].max() == pytest.approx(90.0, rel=1e-3)
