"""Fixtures of the efficiency-map tests: a synthetic primary table with a known truth and the
project's production parameters."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

import synthetic  # noqa: E402


@pytest.fixture(scope="session")
def em_params() -> dict:
    """The production parameters of every efficiency-map case (conf/base)."""
    from onroad.project_config import project_parameters

    return project_parameters()["efficiency_map"]


@pytest.fixture(scope="session")
def synthetic_primary():
    """(drives_primary, vehicle, campaign_reference) of a two-gear synthetic campaign."""
    return synthetic.make_primary(), synthetic.vehicle(2), synthetic.campaign_reference(2)


@pytest.fixture(scope="session")
def single_speed_primary():
    return (
        synthetic.make_primary(n_drives=2, duration_s=1200, n_gears=1, seed=5),
        synthetic.vehicle(1),
        synthetic.campaign_reference(1),
    )


SAMPLE_ENTRIES = ("drives_primary", "vehicle", "campaign_reference")


@pytest.fixture(scope="session")
def em_sample_primary(request):
    """(drives_primary, vehicle, campaign_reference, truth) of the default sample campaign.

    The lead's session fixture ``sample_primary`` (tests/conftest.py) when it exists, else the
    newest versions in data/03_primary read through the project's catalog entries; skipped when
    the sample campaign has not been ingested.
    """
    try:
        return request.getfixturevalue("sample_primary")
    except pytest.FixtureLookupError:
        pass
    import yaml
    from kedro.io import DataCatalog

    from onroad.project_config import PROJECT_ROOT

    # ONROAD_SAMPLE_DATA_ROOT: a folder holding 01_raw/sample_truth and 03_primary (default:
    # the project's data/), e.g. for a private ingestion run
    import os

    root = Path(os.environ.get("ONROAD_SAMPLE_DATA_ROOT", PROJECT_ROOT / "data"))
    truth_dir = Path(os.environ.get("ONROAD_SAMPLE_TRUTH_DIR", root / "01_raw/sample_truth"))
    primary_dir = root / "03_primary/drives_primary.parquet"
    if not (truth_dir / "truth.json").is_file() or not primary_dir.is_dir():
        pytest.skip("sample campaign not ingested: run kedro run --pipeline=sample_data, then "
                    "--pipeline=ingestion")
    from onroad.sample.truth import load_truth

    config = yaml.safe_load((PROJECT_ROOT / "conf/base/catalog.yml").read_text())
    config = {k: v for k, v in config.items() if k in SAMPLE_ENTRIES}
    for entry in config.values():
        entry["filepath"] = str(root / Path(entry["filepath"]).relative_to("data"))
    catalog = DataCatalog.from_config(config)
    return (*(catalog.load(k) for k in SAMPLE_ENTRIES), load_truth(truth_dir))
