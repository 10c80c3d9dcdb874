"""CanRecordingDataset: direct use, inside PartitionedDataset through a Kedro catalog, errors."""

from __future__ import annotations

import numpy as np
import pytest
from kedro.io import DataCatalog, DatasetError

from onroad.can.errors import DbcError, RecordingError, SignalMapError
from onroad.can.io import write_recording
from onroad.datasets.can_recording import CanRecordingDataset, DecodedRecording


@pytest.fixture()
def campaign(tmp_path, dbc_path, map_path, frames):
    can_dir = tmp_path / "can"
    can_dir.mkdir()
    (can_dir / "vehicle.dbc").write_text(dbc_path.read_text())
    (can_dir / "signal_map.yml").write_text(map_path.read_text())
    write_recording(can_dir / "drive_001.blf", frames)
    write_recording(can_dir / "drive_002.blf", frames.take(np.arange(len(frames) // 2)))
    return can_dir


def test_load_direct(campaign, frames):
    ds = CanRecordingDataset(
        filepath=str(campaign / "drive_001.blf"),
        dbc={"filepath": str(campaign / "vehicle.dbc")},
        signal_map={"filepath": str(campaign / "signal_map.yml")},
    )
    rec = ds.load()
    assert isinstance(rec, DecodedRecording)
    assert rec.n_frames == rec.n_expected == len(frames) and not rec.truncated and rec.problem is None
    assert rec.start_time_s == pytest.approx(frames.timestamp_s[0], abs=1e-6)
    assert {"vehicle_speed", "suspension_level", "hv_battery_current"} <= set(rec.signals)
    assert rec.signals["vehicle_speed"].unit == "km/h"
    assert ds.exists()
    assert "drive_001.blf" in str(ds)


def test_wanted_and_missing_map_file(campaign):
    ds = CanRecordingDataset(
        filepath=str(campaign / "drive_001.blf"),
        dbc=[{"filepath": str(campaign / "vehicle.dbc")}],
        signal_map={"filepath": str(campaign / "no_such_map.yml")},
        wanted=["ESP_v_Signal", "vehicle_speed"],
    )
    assert list(ds.load().signals) == ["ESP_v_Signal"]  # without a map: DBC names only


def test_partitioned_dataset_through_catalog(campaign, frames):
    catalog = DataCatalog.from_config({
        "can_recordings": {
            "type": "partitions.PartitionedDataset",
            "path": str(campaign),
            "filename_suffix": ".blf",
            "dataset": {
                "type": "onroad.datasets.can_recording.CanRecordingDataset",
                "dbc": {"filepath": str(campaign / "vehicle.dbc")},
                "signal_map": {"filepath": str(campaign / "signal_map.yml")},
            },
            "metadata": {"kedro-viz": {"layer": "raw"}},
        }
    })
    parts = catalog.load("can_recordings")
    assert sorted(parts) == ["drive_001", "drive_002"]
    first, second = parts["drive_001"](), parts["drive_002"]()
    assert first.n_frames == len(frames) and second.n_frames == len(frames) // 2


def test_preview_and_read_only(campaign):
    ds = CanRecordingDataset(filepath=str(campaign / "drive_001.blf"), dbc={"filepath": str(campaign / "vehicle.dbc")},
                             signal_map={"filepath": str(campaign / "signal_map.yml")})
    table = ds.preview()
    assert table["columns"] == ["signal", "source", "unit", "samples", "rate_hz"]
    by_name = {row[0]: row for row in table["data"]}
    assert by_name["vehicle_speed"][4] == pytest.approx(10.0, rel=0.05)  # 10 Hz, not 1 Hz
    assert by_name["drive_mode"][4] == pytest.approx(1.0, rel=0.05)
    with pytest.raises(DatasetError, match="read-only"):
        ds.save({"anything": 1})


def test_errors_name_the_file(campaign, tmp_path):
    bad_dbc = tmp_path / "bad.dbc"
    bad_dbc.write_text('BO_ x X: 8 Y\n SG_ A : 0|8@1+ (1,0) [0|1] "" Y\n')
    kwargs = {"filepath": str(campaign / "drive_001.blf"), "signal_map": {"filepath": str(campaign / "signal_map.yml")}}
    with pytest.raises(DatasetError, match="bad.dbc") as err:
        CanRecordingDataset(dbc={"filepath": str(bad_dbc)}, **kwargs).load()
    assert isinstance(err.value.__cause__, DbcError)
    with pytest.raises(DatasetError, match="missing.dbc.*does not exist"):
        CanRecordingDataset(dbc={"filepath": str(tmp_path / "missing.dbc")}, **kwargs).load()
    (campaign / "signal_map.yml").write_text("vehicle_speed: ESP_99.ESP_v_Signal\n")
    with pytest.raises(DatasetError, match="signal_map.yml.*ESP_99") as err:
        CanRecordingDataset(dbc={"filepath": str(campaign / "vehicle.dbc")}, **kwargs).load()
    assert isinstance(err.value.__cause__, SignalMapError)
    (campaign / "empty.log").write_text("")
    with pytest.raises(DatasetError, match="empty.log.*no CAN data frames") as err:
        CanRecordingDataset(filepath=str(campaign / "empty.log"), dbc={"filepath": str(campaign / "vehicle.dbc")}).load()
    assert isinstance(err.value.__cause__, RecordingError)
    with pytest.raises(DatasetError, match="filepath"):
        CanRecordingDataset(filepath="x.blf", dbc=[3])


def test_truncated_recording_is_data_not_an_error(campaign, frames):
    raw = (campaign / "drive_001.blf").read_bytes()
    (campaign / "cut.blf").write_bytes(raw[: len(raw) // 2])
    rec = CanRecordingDataset(filepath=str(campaign / "cut.blf"), dbc={"filepath": str(campaign / "vehicle.dbc")},
                              signal_map={"filepath": str(campaign / "signal_map.yml")}).load()
    assert rec.truncated and "cut.blf" in rec.problem
    assert rec.n_expected == len(frames) and 0 < rec.n_frames < len(frames)


def test_bad_map_entry_dropped_on_request(campaign):
    (campaign / "signal_map.yml").write_text(
        "vehicle_speed: ESP_21.ESP_v_Signal\nrear_motor_torque: MO_HA_02.MO_Ist_Moment\n")
    kwargs = {"filepath": str(campaign / "drive_001.blf"),
              "dbc": {"filepath": str(campaign / "vehicle.dbc")},
              "signal_map": {"filepath": str(campaign / "signal_map.yml")}}
    with pytest.raises(DatasetError, match="MO_HA_02"):
        CanRecordingDataset(**kwargs).load()
    rec = CanRecordingDataset(on_bad_map_entry="drop", **kwargs).load()
    assert "rear_motor_torque" not in rec.signals and len(rec.signals["vehicle_speed"]) > 0
    assert "MO_HA_02" in rec.dropped["rear_motor_torque"]
    assert "MO_HA_01" in rec.dropped["rear_motor_torque"]  # where the signal really is
    with pytest.raises(DatasetError, match="on_bad_map_entry"):
        CanRecordingDataset(on_bad_map_entry="ignore", **kwargs)


def test_a_dbc_with_a_layout_defect_is_used_and_the_defect_named(campaign, frames, truth,
                                                                  caplog):
    """cantools' strict mode refuses a whole DBC for two signals sharing bits in one message;
    real DBCs have such defects. The file is used (the mapped signals decode as before) and a
    warning names the file and the defect; a DBC that does not parse stays an error."""
    text = (campaign / "vehicle.dbc").read_text()
    (campaign / "vehicle.dbc").write_text(text.replace(
        ' SG_ DCDC_Status : 16|2@1+', ' SG_ DCDC_Overlap : 8|16@1+ (1,0) [0|65535] "" Vector__XXX\n'
        ' SG_ DCDC_Status : 16|2@1+'))
    with caplog.at_level("WARNING", logger="onroad.can.dbc"):
        rec = CanRecordingDataset(filepath=str(campaign / "drive_001.blf"),
                                  dbc={"filepath": str(campaign / "vehicle.dbc")},
                                  signal_map={"filepath": str(campaign / "signal_map.yml")}).load()
    np.testing.assert_allclose(rec.signals["vehicle_speed"].values,
                               truth["ESP_21"]["ESP_v_Signal"], atol=0.01)
    assert any("vehicle.dbc" in r.getMessage() and "overlapping" in r.getMessage()
               and "DCDC_Overlap" in r.getMessage() for r in caplog.records)
    (campaign / "vehicle.dbc").write_text(text.replace("BO_ 253 ESP_21", "BO_ x ESP_21"))
    with pytest.raises(DatasetError, match=r"vehicle\.dbc could not be parsed.*line 9") as err:
        CanRecordingDataset(filepath=str(campaign / "drive_001.blf"),
                            dbc={"filepath": str(campaign / "vehicle.dbc")}).load()
    assert isinstance(err.value.__cause__, DbcError)
