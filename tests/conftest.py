"""Session fixtures shared by the test folders: the sample campaign and Kedro runs on it.

The sample campaign (``data/01_raw/sample_campaign``, its truth in ``data/01_raw/sample_truth``)
is built by ``make test`` before pytest starts (``kedro run --pipeline=sample_data``); the
fixtures build it too when it is missing, so ``pytest`` alone works in a fresh clone.

``run_kedro(pipeline)`` runs a registered pipeline through a real ``KedroSession`` (the same
path as ``kedro run``) and returns the project catalog, whose versioned datasets load their
newest version.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from project_runs import (  # noqa: E402
    PROJECT_ROOT,
    SAMPLE_DIR,
    TRUTH_DIR,
    project_catalog,
    run_kedro,
)

__all__ = ["PROJECT_ROOT", "SAMPLE_DIR", "TRUTH_DIR", "project_catalog", "run_kedro"]


@pytest.fixture(scope="session")
def sample_campaign() -> Path:
    """The bundled sample campaign folder (built when missing)."""
    if not (SAMPLE_DIR / "vehicle.yml").exists():
        run_kedro("sample_data")
    return SAMPLE_DIR


@pytest.fixture(scope="session")
def sample_truth(sample_campaign: Path) -> Any:
    """The ground truth of the sample campaign (``onroad.sample.truth.SampleTruth``)."""
    from onroad.sample.truth import load_truth

    return load_truth(TRUTH_DIR)


@pytest.fixture(scope="session")
def ingested_catalog(sample_campaign: Path) -> Any:
    """The catalog after ``kedro run --pipeline=ingestion`` on the sample campaign.

    Set ``ONROAD_REUSE_INGESTION=1`` to reuse the newest ``drives_primary`` instead of running
    ingestion again (local iteration only; CI always runs it)."""
    if os.environ.get("ONROAD_REUSE_INGESTION") == "1" and not os.environ.get("CI"):
        catalog = project_catalog()
        try:
            catalog.load("drives_primary")
            return catalog
        except Exception:  # noqa: BLE001 - nothing to reuse: run it
            pass
    return run_kedro("ingestion")


@pytest.fixture(scope="session")
def sample_primary(ingested_catalog: Any, sample_truth: Any) -> tuple:
    """(drives_primary DataFrame, vehicle dict, campaign_reference dict, truth) of the sample."""
    cat = ingested_catalog
    return (
        cat.load("drives_primary"),
        cat.load("vehicle"),
        cat.load("campaign_reference"),
        sample_truth,
    )


@pytest.fixture(autouse=True)
def _project_config_is_this_projects() -> None:
    """Tests that run a temporary project (another conf folder, an env, runtime params) leave
    its config loader recorded in :mod:`onroad.project_config`; drop it before each test so that
    pipelines built afterwards read this project's own base + local conf."""
    from onroad import project_config

    loader = project_config._loader_holder.get("loader")
    if loader is None:
        return
    ours = Path(str(loader.conf_source)).resolve() == (PROJECT_ROOT / "conf").resolve()
    if not ours or getattr(loader, "env", None) not in (None, "local") or loader.runtime_params:
        project_config.forget_config_loader()
