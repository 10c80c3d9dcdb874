"""Fixtures of the sweep tests: the toy coast-down chain with a known truth (toy_chain.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import toy_chain  # noqa: E402

from sweeps_testlib import make_spec  # noqa: E402,F401


@pytest.fixture(scope="session")
def primary():
    return toy_chain.simulate_primary()


@pytest.fixture
def spec():
    return make_spec()


@pytest.fixture(autouse=True)
def _importable_toy_chain(monkeypatch):
    """Spawned workers (process pool, Dask nannies) must import toy_chain too."""
    import os

    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
