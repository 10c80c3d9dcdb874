"""Any campaign runs end to end with ``kedro run --params raw_dir=<folder>`` and nothing else.

Campaigns that differ from the bundled sample are generated (the sample generator's variants,
small ``scale``), some are then broken the way real campaigns are (a CSV header typo, a
truncated BLF), and each runs through a real ``kedro run`` process of a temporary copy of this
project with no other option. Each must exit 0, and its ``campaign_summary.json`` must list
exactly the cases that had material as estimated and every other case with its reason.
Defects after which nothing meaningful can follow stop with one paragraph naming the defect.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from onroad.project_config import PROJECT_ROOT
from onroad.sample import generate_campaign

pytestmark = pytest.mark.slow
KEDRO = Path(sys.executable).with_name("kedro")


def temp_project(root: Path) -> Path:
    proj = root / "project"
    (proj / "data" / "01_raw").mkdir(parents=True)
    (proj / "src").mkdir()
    shutil.copy(PROJECT_ROOT / "pyproject.toml", proj / "pyproject.toml")
    shutil.copytree(PROJECT_ROOT / "conf", proj / "conf", ignore=shutil.ignore_patterns("local"))
    (proj / "conf" / "local").mkdir()
    for shipped in ("cycles", "reference"):
        if (PROJECT_ROOT / "data" / "01_raw" / shipped).exists():
            (proj / "data" / "01_raw" / shipped).symlink_to(PROJECT_ROOT / "data" / "01_raw" / shipped)
    return proj


def kedro_run(proj: Path, campaign: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "KEDRO_DISABLE_TELEMETRY": "true", "COLUMNS": "200"}
    return subprocess.run([str(KEDRO), "run", "--params", f"raw_dir={campaign}"], cwd=proj,
                          env=env, capture_output=True, text=True, timeout=1200)


def newest(data: Path, relative: str) -> Path:
    path = data / relative
    return sorted(p for p in path.iterdir() if (p / path.name).is_file())[-1] / path.name


class Run:
    """A finished run: its process, data folder, summary and case statuses."""

    def __init__(self, root: Path, campaign: Path) -> None:
        self.proj = temp_project(root)
        self.proc = kedro_run(self.proj, campaign)
        self.data = self.proj / "data"

    @property
    def summary(self) -> dict:
        return json.loads(newest(self.data, "08_reporting/campaign_summary.json").read_text())

    @property
    def cases(self) -> dict[str, dict]:
        return {c["namespace"]: c for c in self.summary["cases"]}

    def estimated(self, prefix: str = "") -> set[str]:
        return {k for k, c in self.cases.items() if c["status"] == "estimated" and k.startswith(prefix)}

    def csv(self, relative: str) -> pd.DataFrame:
        return pd.read_csv(newest(self.data, relative))

    def assert_completed(self) -> None:
        assert self.proc.returncode == 0, self.proc.stderr[-3000:]
        for name, case in self.cases.items():
            assert case["status"] in ("estimated", "not_estimated"), name
            if case["status"] == "not_estimated":
                assert len(case["reason"]) > 20, f"{name} has no reason"
        assert "estimated (" in self.proc.stdout  # the terminal summary of the cases


def campaign(root: Path, variant: str | None = None, preset: str = "taycan_2gear", seed: int = 3,
             scale: float = 0.15) -> Path:
    camp = root / "campaign"
    generate_campaign(preset, camp, root / "truth", seed=seed, scale=scale, progress=False,
                      variant=variant)
    return camp


def test_one_level_and_one_drive_mode(tmp_path):
    from onroad.sample import load_truth

    run = Run(tmp_path, campaign(tmp_path, "one_level_one_mode"))
    run.assert_completed()
    (level,) = load_truth(tmp_path / "truth").road_load
    est = run.estimated("rlc_")
    assert est and {name.split(".")[1] for name in est} == {level}, est
    assert run.estimated("gear_strategy") == {"gear_strategy.normal"}
    assert run.cases["gear_strategy.sport"]["status"] == "not_estimated"
    assert set(run.csv("07_model_output/cycle_energy.csv")["drive_mode"]) == {"normal"}


def test_no_coastdowns_uses_the_constant_speed_road_load(tmp_path):
    run = Run(tmp_path, campaign(tmp_path, "no_coastdowns"))
    run.assert_completed()
    assert not run.estimated("rlc_coastdown")
    assert run.estimated("rlc_constant_speed")
    used = run.csv("08_reporting/cycle_simulation/inputs_used.csv")
    rl = used[(used["parameter"] == "road_load") & (used["parameter_set"] == "estimated")]
    assert set(rl["source"]) == {"constant_speed"}, rl


def test_no_steering_signal_skips_the_steering_filter_and_filters_curves_by_the_track(tmp_path):
    """Without a steering signal the steering filter is skipped (the funnel says so). The
    coastdown selection filters curves by the GNSS track's lateral acceleration instead; on
    this small campaign (scale 0.15) that leaves too few bins for a level fit, and those cases
    say why instead of fitting curve drag; the constant-speed chain (its 0.5 m/s^2 track limit
    on every drive with positions) still estimates a level."""
    from onroad.rlc.path_curvature import lateral_acceleration_mps2
    from onroad.rlc.selection import base_masks

    run = Run(tmp_path, campaign(tmp_path, "no_steering"))
    run.assert_completed()
    est = sorted(run.estimated("rlc_constant_speed"))
    assert est, run.cases
    funnel = run.csv(f"08_reporting/road_load/constant_speed_{est[0].split('.')[1]}_funnel.csv")
    note = funnel.set_index("step").loc["steering_within_limit", "note"]
    assert "not logged" in note and "skipped" in note
    lateral = funnel.set_index("step").loc["lateral_acceleration_within_limit", "note"]
    assert "every drive with positions" in lateral and "0.5 m/s^2" in lateral
    # the coastdown selection on the run's own primary table
    primary = pd.read_parquet(newest(run.data, "03_primary/drives_primary.parquet"))
    primary = primary.sort_values(["drive", "time_s"], kind="stable").reset_index(drop=True)
    params = yaml.safe_load((PROJECT_ROOT / "conf" / "base" / "parameters_rlc_coastdown.yml")
                            .read_text())["rlc_coastdown"]["defaults"]["select_coast_segments"]
    steps = {name: (mask, note) for name, mask, note in
             base_masks(primary, params, "select_coast_segments")}
    mask, note = steps["lateral_acceleration_within_limit"]
    a_lat = lateral_acceleration_mps2(primary, float(params["curvature_window_m"]))
    curve = np.abs(a_lat) > 2.0 * float(params["max_lateral_acceleration_mps2"])
    assert curve.sum() > 100 and not mask[curve].any()
    assert mask[np.isfinite(a_lat) & (np.abs(a_lat) < 0.05)].mean() > 0.9  # straights stay
    assert "GNSS track" in note
    for name, case in run.cases.items():
        if name.startswith("rlc_coastdown.") and case["status"] == "not_estimated":
            assert len(case["reason"]) > 20


def test_a_drive_mode_with_three_shifts_is_not_estimated_and_says_why(tmp_path):
    run = Run(tmp_path, campaign(tmp_path, "few_shifts"))
    run.assert_completed()
    reason = run.cases["gear_strategy.sport_plus"]["reason"]
    assert run.cases["gear_strategy.sport_plus"]["status"] == "not_estimated"
    assert "found 3 event(s)" in reason and "needs at least" in reason


def test_decoded_tables_only_with_a_malformed_header(tmp_path):
    """Every drive as a decoded CSV; one table's speed column header has a typo: that drive is
    left out and named, the others are used."""
    camp = campaign(tmp_path, "decoded_only")
    columns = yaml.safe_load((camp / "decoded" / "columns.yml").read_text())
    header = columns["signals"]["vehicle_speed"]["column"]
    broken = sorted((camp / "decoded").glob("*.csv"))[0]
    text = broken.read_text(encoding=columns.get("csv", {}).get("encoding", "utf-8"))
    typo = header.replace("e", "", 1) if "e" in header else header + "x"
    broken.write_text(text.replace(header, typo, 1),
                      encoding=columns.get("csv", {}).get("encoding", "utf-8"))
    run = Run(tmp_path, camp)
    run.assert_completed()
    report = run.csv("03_primary/ingestion_report.csv").set_index("drive")
    row = report.loc[broken.stem]
    assert row["status"] == "excluded" and broken.name in row["problem"]
    assert (report.drop(index=broken.stem)["status"] != "excluded").all()
    assert run.estimated()


def test_a_truncated_blf_is_used_as_far_as_it_goes(tmp_path):
    camp = campaign(tmp_path)
    blf = sorted((camp / "can").glob("*.blf"))[0]
    data = blf.read_bytes()
    blf.write_bytes(data[: int(len(data) * 0.5)])
    run = Run(tmp_path, camp)
    run.assert_completed()
    row = run.csv("03_primary/ingestion_report.csv").set_index("drive").loc[blf.stem]
    assert row["status"] == "partial" and blf.name in row["problem"]


def test_the_single_speed_family_runs_with_the_same_conf(tmp_path):
    run = Run(tmp_path, campaign(tmp_path, preset="compact_bev_1gear", scale=0.3))
    run.assert_completed()
    assert run.estimated("efficiency_map") <= {"efficiency_map.gear1_motoring",
                                               "efficiency_map.gear1_regen"}
    assert not run.estimated("gear_strategy")
    assert "single gear" in run.cases["gear_strategy.normal"]["reason"]


def test_an_everyday_trips_export_with_a_charging_stop(tmp_path):
    """The shape of a public logger export (``everyday_trips``: decoded CSV, no gear, neutral,
    brake, steering or DCDC column) with a stop at a charger: no coastdown case, a
    constant-speed road load, and every trip replayed with its altitude grade, the blending
    estimated without a brake pedal and the charge left out of the first trip."""
    camp = tmp_path / "campaign"
    generate_campaign("compact_bev_1gear", camp, tmp_path / "truth", seed=3, scale=0.3,
                      progress=False, variant="everyday_trips+charging_stop")
    run = Run(tmp_path, camp)
    run.assert_completed()
    assert not run.estimated("rlc_coastdown")
    assert "neutral" in run.cases["rlc_coastdown.fixed_level"]["reason"]
    assert run.estimated("rlc_constant_speed")
    replay = run.csv("07_model_output/drive_replay_details.csv").set_index("drive")
    assert len(replay) == 6 and (replay["grade_source"] == "altitude").all()
    assert not replay["blending"].str.contains("too few braking intervals").any()
    assert replay.loc["drive_001", "charging_kwh"] > 0.3  # 300 s at 11 kW less the heating
    assert (replay.drop(index="drive_001")["charging_kwh"] == 0.0).all()
    assert replay["error_pct"].abs().max() < 10.0


@pytest.mark.parametrize("defect", ["negative_mass", "no_vehicle_speed"])
def test_defects_after_which_nothing_can_follow_stop_with_one_paragraph(tmp_path, defect):
    camp = campaign(tmp_path, preset="compact_bev_1gear", scale=0.1)
    if defect == "negative_mass":
        vehicle = yaml.safe_load((camp / "vehicle.yml").read_text())
        vehicle["test_mass_kg"] = -vehicle["test_mass_kg"]
        (camp / "vehicle.yml").write_text(yaml.safe_dump(vehicle))
        expected = ("vehicle.yml", "test_mass_kg")
    else:
        smap = camp / "can" / "signal_map.yml"
        mapping = yaml.safe_load(smap.read_text())
        mapping.pop("vehicle_speed")
        smap.write_text(yaml.safe_dump(mapping))
        expected = ("vehicle_speed",)
    run = Run(tmp_path, camp)
    assert run.proc.returncode == 1
    errors = [line for line in run.proc.stderr.splitlines() if line.startswith("Error: ")]
    assert len(errors) == 1 and all(word in errors[0] for word in expected), run.proc.stderr[-2000:]
    assert "Traceback" not in run.proc.stderr
