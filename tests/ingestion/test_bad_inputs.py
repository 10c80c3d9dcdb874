"""Every bad input of the issue gives its own one-paragraph error naming the file and the
problem and saying what to do (the nodes are run directly on the real datasets)."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from onroad.can.errors import SignalMapError
from onroad.can.frames import FrameBatch
from onroad.can.io import write_recording
from onroad.config import ConfigError
from onroad.datasets.campaign import CanCampaignDataset
from onroad.datasets.decoded_table import DecodedTablesDataset
from onroad.datasets.errors import CampaignError, DecodedTableError, ImuFormatError, IngestionError
from onroad.datasets.imu_csv import ImuFolderDataset
from onroad.datasets.optional import OptionalYAMLDataset
from onroad.pipelines.ingestion import nodes as n


@pytest.fixture()
def camp(campaign, tmp_path) -> Path:
    """A private copy of the test campaign to break."""
    root = tmp_path / "camp"
    shutil.copytree(campaign.root, root)
    return root


def _raw(root: Path):
    can = CanCampaignDataset(str(root / "can")).load()
    dec = DecodedTablesDataset(str(root / "decoded")).load()
    imu = ImuFolderDataset(str(root / "imu")).load()
    meta = n.read_drive_metadata(OptionalYAMLDataset(str(root / "drives.yml")).load(), str(root))
    inv = n.discover_drives(can, dec, imu, meta, str(root))
    return can, dec, imu, meta, inv


def _one_paragraph(text: str) -> None:
    assert "\n" not in text.strip() and len(text) > 60


def test_truncated_recording_decodes_what_is_readable(camp, caplog):
    path = camp / "can" / "d01.blf"
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * 0.6)])
    can, _, _, _, inv = _raw(camp)
    with caplog.at_level(logging.WARNING):
        long, log = n.decode_recordings(can, inv, {})
    row = log.set_index("drive").loc["d01"]
    assert row["status"] == "ok" and bool(row["truncated"])
    assert "d01.blf" in row["problem"]
    assert "d01.blf" in caplog.text
    t = long[(long["drive"] == "d01") & (long["signal"] == "vehicle_speed")]["time_s"]
    assert 60.0 < t.max() < 200.0  # the readable part only
    # ... and the report surfaces it
    report = n.build_ingestion_report(inv, log, pd.DataFrame(columns=["drive", "ok"]),
                                      pd.DataFrame(columns=["drive"]),
                                      pd.DataFrame(columns=["drive"]),
                                      pd.DataFrame(columns=["drive", "time_s", "vehicle_speed_kmh"]))
    rep = report.set_index("drive")
    assert bool(rep.loc["d01", "truncated"]) and "d01.blf" in rep.loc["d01", "problem"]


def _edit_map(root: Path, canonical: str, entry) -> None:
    p = root / "can" / "signal_map.yml"
    m = yaml.safe_load(p.read_text())
    m[canonical] = entry
    p.write_text(yaml.safe_dump(m))


def test_dbc_lacking_a_mapped_signal_lists_close_matches(camp):
    _edit_map(camp, "vehicle_speed", "ESP_21.ESP_v_Signl")
    can, _, _, _, inv = _raw(camp)
    with pytest.raises(SignalMapError) as info:
        n.decode_recordings(can, inv, {})
    text = str(info.value)
    assert "signal_map.yml" in text and "vehicle_speed" in text and "ESP_v_Signal" in text
    _one_paragraph(text)


def test_signal_map_pointing_at_a_missing_message(camp):
    _edit_map(camp, "rear_motor_torque", {"message": "MO_02", "signal": "MO_Moment"})
    can, _, _, _, inv = _raw(camp)
    with pytest.raises(SignalMapError) as info:
        n.decode_recordings(can, inv, {})
    text = str(info.value)
    assert "MO_02" in text and "MO_01" in text and "signal_map.yml" in text
    _one_paragraph(text)


def test_imu_csv_missing_a_column(camp):
    p = camp / "imu" / "d01.csv"
    pd.read_csv(p).drop(columns=["pitch"]).to_csv(p, index=False)
    _, _, imu, _, inv = _raw(camp)
    with pytest.raises(ImuFormatError) as info:
        n.read_imu_exports(imu, inv, {})
    text = str(info.value)
    assert "d01.csv" in text and "'pitch'" in text and "imu/" in text
    _one_paragraph(text)
    # a reduced requirement is a parameter
    out = n.read_imu_exports(imu, inv, {"required_columns": ["time", "speed_gnss"]})
    assert "pitch" not in out.columns or out[out.drive == "d01"]["pitch"].isna().all()


def test_empty_can_and_no_decoded(camp):
    for p in (camp / "can").iterdir():
        if p.suffix != ".dbc":
            p.unlink()
    shutil.rmtree(camp / "decoded")
    with pytest.raises(CampaignError) as info:
        _raw(camp)
    text = str(info.value)
    assert str(camp / "can") in text and str(camp / "decoded") in text and "raw_dir" in text
    _one_paragraph(text)


def test_recording_without_any_frame(camp, caplog):
    empty = FrameBatch()
    write_recording(camp / "can" / "d05.blf", empty)
    can, _, _, _, inv = _raw(camp)
    with caplog.at_level(logging.ERROR):
        _, log = n.decode_recordings(can, inv, {"on_unreadable": "skip"})
    row = log.set_index("drive").loc["d05"]
    assert row["status"] == "skipped" and "d05.blf" in row["problem"]
    assert "d05.blf" in caplog.text and "skipped" in caplog.text
    with pytest.raises(IngestionError) as info:
        n.decode_recordings(can, inv, {"on_unreadable": "raise"})
    assert "d05.blf" in str(info.value)
    _one_paragraph(str(info.value))


def test_garbage_recording_is_reported(camp):
    (camp / "can" / "d06.asc").write_bytes(b"\x00\x01garbage\xff" * 10)
    can, _, _, _, inv = _raw(camp)
    _, log = n.decode_recordings(can, inv, {})
    row = log.set_index("drive").loc["d06"]
    assert row["status"] == "skipped" or bool(row["truncated"])
    assert "d06.asc" in str(row["problem"])


def test_two_recordings_for_one_drive(camp):
    shutil.copy(camp / "can" / "d01.blf", camp / "can" / "d01.asc")
    with pytest.raises(CampaignError, match=r"'d01' has 2 files.*d01\.asc, d01\.blf"):
        _raw(camp)


def test_recordings_without_dbc(camp):
    (camp / "can" / "vehicle.dbc").unlink()
    with pytest.raises(CampaignError, match=r"no \.dbc file"):
        _raw(camp)


def test_duplicated_and_non_monotonic_timestamps_are_sorted_and_counted(campaign):
    """(d02 of the test campaign; see also test_ingestion_run)"""
    can = CanCampaignDataset(str(campaign.root / "can")).load()
    rec = can.load("d02")
    t = rec.signals["vehicle_speed"].time_s
    assert np.count_nonzero(np.diff(t) < 0) == 1  # the CAN layer keeps the logged order
    from onroad.signals.resample import clean_timestamps

    clean = clean_timestamps(t, rec.signals["vehicle_speed"].values)
    assert clean.n_nonmonotonic == 1 and np.all(np.diff(clean.time_s) > 0)


def test_decoded_table_with_a_missing_column(camp):
    p = camp / "decoded" / "columns.yml"
    spec = yaml.safe_load(p.read_text())
    spec["signals"]["vehicle_speed"] = {"column": "Velocity [kmh]"}
    p.write_text(yaml.safe_dump(spec))
    _, dec, _, meta, inv = _raw(camp)
    with pytest.raises(DecodedTableError) as info:
        n.read_decoded_tables(dec, inv, meta)
    text = str(info.value)
    assert "d04.csv" in text and "Velocity [km/h]" in text  # the close match
    _one_paragraph(text)


def test_decoded_table_with_wrong_separator(camp):
    p = camp / "decoded" / "columns.yml"
    spec = yaml.safe_load(p.read_text())
    spec["csv"]["sep"] = ","
    p.write_text(yaml.safe_dump(spec))
    _, dec, _, meta, inv = _raw(camp)
    with pytest.raises(DecodedTableError, match=r"d04\.csv"):
        n.read_decoded_tables(dec, inv, meta)


def test_bad_vehicle_and_drives_files_name_the_file(camp):
    v = yaml.safe_load((camp / "vehicle.yml").read_text())
    with pytest.raises(ConfigError, match=r"vehicle\.yml is not valid: field `mass_kg`"):
        n.validate_vehicle({**v, "mass_kg": -1}, str(camp))
    with pytest.raises(ConfigError, match=r"`gear_ratios`"):
        n.validate_vehicle({**v, "gear_ratios": []}, str(camp))
    with pytest.raises(ConfigError, match=r"drives\.yml.*`d01\.drive_mode`"):
        n.read_drive_metadata({"d01": {"drive_mode": "eco"}}, str(camp))
    (camp / "vehicle.yml").unlink()
    raw = OptionalYAMLDataset(str(camp / "vehicle.yml")).load()
    with pytest.raises(ConfigError, match=r"camp/vehicle\.yml is not valid: the file is missing"):
        n.validate_vehicle(raw, str(camp))


def test_reference_for_a_gear_the_vehicle_lacks(camp):
    from onroad.datasets.errors import ReferenceDataError
    from onroad.datasets.reference import read_reference

    shutil.copy(camp / "reference" / "efficiency_gear1.csv",
                camp / "reference" / "efficiency_gear3.csv")
    ref = read_reference(camp / "reference")
    with pytest.raises(ReferenceDataError, match="efficiency_gear3"):
        n.validate_reference(ref, {"n_gears": 2})
    pd.DataFrame({"motor_speed_rpm": [1], "motor_torque_nm": [1], "efficiency": [92.0]}).to_csv(
        camp / "reference" / "efficiency_gear2.csv", index=False)
    with pytest.raises(ReferenceDataError, match="percent"):
        read_reference(camp / "reference")
