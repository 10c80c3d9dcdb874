"""Fixtures of the sweep tests: the toy coast-down chain with a known truth (toy_chain.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import toy_chain  # noqa: E402

from onroad.sweeps.grid import parse_spec  # noqa: E402


@pytest.fixture(scope="session")
def primary():
    return toy_chain.simulate_primary()


def make_spec(chain=toy_chain.CHAIN, **overrides):
    raw = {
        "algorithm": "toy_coastdown",
        "base_case": "low",
        "chain": "toy_chain:CHAIN",
        "factors": toy_chain.FACTORS,
        "loss_params": {"reference": "low"},
        "executor": {"kind": "processes", "workers": 1},
        "max_task_configs": 40,
    }
    raw.update(overrides)
    return parse_spec("toy", raw, chain)


@pytest.fixture
def spec():
    return make_spec()


@pytest.fixture(autouse=True)
def _importable_toy_chain(monkeypatch):
    """Spawned workers (process pool, Dask nannies) must import toy_chain too."""
    import os

    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
