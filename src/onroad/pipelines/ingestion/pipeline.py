"""Wiring of the ``ingestion`` pipeline: raw campaign -> ``drives_primary`` (see
docs/ingestion.md). Node names are the KDD steps; tags ``selection``, ``preprocessing``,
``transformation``, ``evaluation``."""

from __future__ import annotations

from kedro.pipeline import Node, Pipeline

from onroad.pipelines.ingestion import nodes as n


def create_pipeline(**kwargs) -> Pipeline:
    return Pipeline([
        # selection: read and validate the campaign, find and decode its drives
        Node(n.validate_vehicle, ["raw_vehicle", "params:raw_dir"], "vehicle",
             name="validate_vehicle", tags=["selection"]),
        Node(n.read_drive_metadata, ["raw_drives", "params:raw_dir"], "drives_meta",
             name="read_drive_metadata", tags=["selection"]),
        Node(n.validate_reference, ["raw_reference", "vehicle"], "campaign_reference",
             name="validate_reference", tags=["selection"]),
        Node(n.discover_drives,
             ["raw_can_recordings", "raw_decoded_tables", "raw_imu_exports", "drives_meta",
              "params:raw_dir"],
             "drive_inventory", name="discover_drives", tags=["selection"]),
        Node(n.decode_recordings,
             ["raw_can_recordings", "drive_inventory", "params:ingestion.recordings"],
             ["can_decoded", "can_decode_log"], name="decode_recordings", tags=["selection"]),
        Node(n.read_decoded_tables,
             ["raw_decoded_tables", "drive_inventory", "drives_meta",
              "params:ingestion.recordings"],
             ["table_decoded", "table_decode_log"], name="read_decoded_tables",
             tags=["selection"]),
        Node(n.collect_decoded_signals,
             ["can_decoded", "can_decode_log", "table_decoded", "table_decode_log"],
             ["drives_decoded", "decode_log"], name="collect_decoded_signals",
             tags=["selection"]),
        Node(n.read_imu_exports,
             ["raw_imu_exports", "drive_inventory", "params:ingestion.imu",
              "params:ingestion.recordings"],
             ["imu_exports", "imu_read_log"], name="read_imu_exports", tags=["selection"]),
        # preprocessing: one clock, one time base, gaps marked
        Node(n.estimate_clock_offsets,
             ["drives_decoded", "decode_log", "imu_exports", "params:ingestion.clock",
              "vehicle"],
             "clock_offsets", name="estimate_clock_offsets", tags=["preprocessing"]),
        Node(n.align_imu,
             ["imu_exports", "clock_offsets", "decode_log", "params:ingestion.resample"],
             "imu_aligned", name="align_imu", tags=["preprocessing"]),
        Node(n.resample_to_time_base,
             ["drives_decoded", "imu_aligned", "decode_log", "params:ingestion.resample"],
             ["drives_resampled", "resample_log"], name="resample_to_time_base",
             tags=["preprocessing"]),
        # transformation: derived signals -> the primary table
        Node(n.derive_signals,
             ["drives_resampled", "vehicle", "drives_meta", "params:ingestion.derive",
              "drive_inventory"],
             ["drives_primary", "derive_log"], name="derive_signals", tags=["transformation"]),
        # evaluation: what was ingested
        Node(n.build_ingestion_report,
             ["drive_inventory", "decode_log", "clock_offsets", "resample_log", "derive_log",
              "drives_primary", "imu_read_log"],
             "ingestion_report", name="build_ingestion_report", tags=["evaluation"]),
        Node(n.plot_ingestion_report, "ingestion_report", "ingestion_report_figure",
             name="plot_ingestion_report", tags=["evaluation"]),
    ])
