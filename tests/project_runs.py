"""Kedro runs on the project for tests (import as ``from project_runs import ...``; test
modules must not import ``conftest``: several test folders have one)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

os.environ.setdefault("KEDRO_DISABLE_TELEMETRY", "true")
os.environ.setdefault("DO_NOT_TRACK", "1")

PROJECT_ROOT = Path(__file__).resolve().parents[1]
SAMPLE_DIR = PROJECT_ROOT / "data" / "01_raw" / "sample_campaign"
TRUTH_DIR = PROJECT_ROOT / "data" / "01_raw" / "sample_truth"


def run_kedro(
    pipeline_name: str,
    runtime_params: dict[str, Any] | None = None,
    namespaces: list[str] | None = None,
    env: str | None = None,
) -> Any:
    """Run ``pipeline_name`` like ``kedro run`` and return the project's catalog."""
    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    bootstrap_project(PROJECT_ROOT)
    with KedroSession.create(
        project_path=PROJECT_ROOT, runtime_params=runtime_params, env=env
    ) as session:
        session.run(pipeline_names=[pipeline_name], namespaces=namespaces)
        return session.load_context().catalog


def project_catalog(runtime_params: dict[str, Any] | None = None) -> Any:
    """The project catalog without running anything (newest versions of persisted results)."""
    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    bootstrap_project(PROJECT_ROOT)
    with KedroSession.create(project_path=PROJECT_ROOT, runtime_params=runtime_params) as session:
        return session.load_context().catalog
