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


def digest(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root``."""
    import hashlib

    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}
