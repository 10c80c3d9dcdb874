"""Helpers of the sweep tests (import as ``from sweeps_testlib import ...``; test modules must
not import ``conftest``: several test folders have one)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import toy_chain  # noqa: E402

from onroad.sweeps.grid import parse_spec  # noqa: E402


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
