"""Helpers of the ingestion tests (import as ``from ingestion_testlib import ...``; test
modules must not import ``conftest``: several test folders have one)."""

from __future__ import annotations

import shutil
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[2]


def make_project(tmp: Path) -> Path:
    """A project folder with the real pyproject and conf (outputs land under ``tmp/data``)."""
    proj = tmp / "project"
    proj.mkdir()
    shutil.copy(PROJECT / "pyproject.toml", proj / "pyproject.toml")
    shutil.copytree(PROJECT / "conf", proj / "conf", ignore=shutil.ignore_patterns("local"))
    (proj / "conf" / "local").mkdir()
    (proj / "src").mkdir()  # the onroad package is imported from the installed project
    return proj


def run_pipeline(project: Path, raw_dir: Path | str, pipeline: str = "ingestion",
                 extra_params: dict | None = None) -> dict:
    """``kedro run --pipeline=<pipeline> --params raw_dir=<raw_dir>`` through a KedroSession."""
    import os

    os.environ["KEDRO_DISABLE_TELEMETRY"] = "true"
    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    bootstrap_project(project)
    params = {"raw_dir": str(raw_dir), **(extra_params or {})}
    with KedroSession.create(project_path=project, runtime_params=params) as session:
        session.run(pipeline_names=[pipeline])
        context = session.load_context()
        return {"catalog": context.catalog, "params": context.params}


def true_can_speed_latency_s(truth) -> float:
    """The sample campaign's true CAN speed latency, s (how much its CAN vehicle_speed lags the
    motion), from its ground truth: a ``can_speed_latency_s`` the generator records, else its
    sensor model's ``sensors.latency_s.speed``."""
    import json

    value = getattr(truth, "can_speed_latency_s", None)
    if value is not None:
        return float(value)
    d = json.loads((Path(truth.truth_dir) / "truth.json").read_text(encoding="utf-8"))
    if d.get("can_speed_latency_s") is not None:
        return float(d["can_speed_latency_s"])
    lat = (d.get("parameters", {}).get("sensors", {}) or {}).get("latency_s", 0.0)
    return float(lat.get("speed", 0.0) if isinstance(lat, dict) else lat)


def digest(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root``."""
    import hashlib

    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def run_nodes(root: Path, params: dict | None = None, vehicle_extra: dict | None = None) -> dict:
    """Every ingestion node in order on the campaign ``root``, without a Kedro session (the real
    campaign datasets, the conf/base parameters updated with ``params`` per block); returns
    every output by its catalog name. Faster than :func:`run_pipeline` for node-level checks."""
    import yaml

    from onroad.datasets.campaign import CanCampaignDataset
    from onroad.datasets.decoded_table import DecodedTablesDataset
    from onroad.datasets.imu_csv import ImuFolderDataset
    from onroad.datasets.optional import OptionalYAMLDataset
    from onroad.datasets.reference import CampaignReferenceDataset
    from onroad.pipelines.ingestion import nodes as n

    conf = yaml.safe_load((PROJECT / "conf/base/parameters_ingestion.yml").read_text())["ingestion"]
    for block, values in (params or {}).items():
        conf[block] = {**conf.get(block, {}), **values}
    raw = str(root)
    out: dict = {}
    raw_vehicle = OptionalYAMLDataset(str(root / "vehicle.yml"), required=True).load()
    out["vehicle"] = n.validate_vehicle({**raw_vehicle, **(vehicle_extra or {})}, raw)
    out["drives_meta"] = n.read_drive_metadata(
        OptionalYAMLDataset(str(root / "drives.yml")).load(), raw)
    out["campaign_reference"] = n.validate_reference(
        CampaignReferenceDataset(str(root / "reference")).load(), out["vehicle"])
    can = CanCampaignDataset(str(root / "can")).load()
    dec = DecodedTablesDataset(str(root / "decoded")).load()
    imu = ImuFolderDataset(str(root / "imu")).load()
    inv = out["drive_inventory"] = n.discover_drives(can, dec, imu, out["drives_meta"], raw)
    can_long, can_log = n.decode_recordings(can, inv, conf["recordings"])
    tab_long, tab_log = n.read_decoded_tables(dec, inv, out["drives_meta"], conf["recordings"])
    out["drives_decoded"], out["decode_log"] = n.collect_decoded_signals(
        can_long, can_log, tab_long, tab_log)
    out["imu_exports"], out["imu_read_log"] = n.read_imu_exports(
        imu, inv, conf["imu"], conf["recordings"])
    out["clock_offsets"] = n.estimate_clock_offsets(
        out["drives_decoded"], out["decode_log"], out["imu_exports"], conf["clock"],
        out["vehicle"])
    out["imu_aligned"] = n.align_imu(out["imu_exports"], out["clock_offsets"], out["decode_log"],
                                     conf["resample"])
    out["drives_resampled"], out["resample_log"] = n.resample_to_time_base(
        out["drives_decoded"], out["imu_aligned"], out["decode_log"], conf["resample"])
    out["drives_primary"], out["derive_log"] = n.derive_signals(
        out["drives_resampled"], out["vehicle"], out["drives_meta"], conf["derive"], inv)
    out["ingestion_report"] = n.build_ingestion_report(
        inv, out["decode_log"], out["clock_offsets"], out["resample_log"], out["derive_log"],
        out["drives_primary"], out["imu_read_log"])
    return out
