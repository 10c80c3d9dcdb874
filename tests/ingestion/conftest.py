"""Fixtures of the ingestion tests: a small synthetic campaign and a Kedro run over it in an
isolated copy of the project's configuration (outputs go to a tmp folder, never to data/)."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from campaign_builder import BuiltCampaign, build_campaign  # noqa: E402

PROJECT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def campaign(tmp_path_factory) -> BuiltCampaign:
    return build_campaign(tmp_path_factory.mktemp("campaign") / "camp")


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


@pytest.fixture(scope="session")
def ingested(campaign, tmp_path_factory):
    """The ingestion pipeline run once over :func:`campaign`; returns the catalog."""
    project = make_project(tmp_path_factory.mktemp("kedro"))
    before = digest(campaign.root)
    out = run_pipeline(project, campaign.root)
    out["project"] = project
    out["raw_digest_before"] = before
    return out


def digest(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root``."""
    import hashlib

    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="session")
def sample_ingested(tmp_path_factory):
    """The default sample campaign (generated into tmp with the sample helper's Python API,
    preset and seed from conf) ingested by ``kedro run --pipeline=ingestion``; returns the
    catalog, the truth and the campaign folder."""
    from onroad.project_config import project_parameters
    from onroad.sample.truth import load_truth
    from onroad.sample.writer import generate_campaign

    conf = project_parameters().get("sample_data") or {}
    tmp = tmp_path_factory.mktemp("sample")
    camp, truth_dir = tmp / "sample_campaign", tmp / "sample_truth"
    generate_campaign(conf.get("preset", "taycan_2gear"), camp, truth_dir,
                      seed=int(conf.get("seed", 0)), scale=float(conf.get("scale", 1.0)),
                      progress=False)
    project = make_project(tmp)
    out = run_pipeline(project, camp)
    out.update(truth=load_truth(truth_dir), campaign=camp, project=project)
    return out
