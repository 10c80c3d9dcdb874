"""Fixtures of the gear-strategy tests: a simulated campaign with a known shift strategy."""

from __future__ import annotations

import copy
import os
import sys
import warnings

import pytest

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("KEDRO_DISABLE_TELEMETRY", "true")

import gs_synthetic as syn  # noqa: E402


@pytest.fixture(scope="session")
def synthetic():
    """``(drives_primary, truth)`` of the simulated shift passes (normal, sport, range)."""
    return syn.make_primary(seed=0)


@pytest.fixture()
def vehicle():
    return copy.deepcopy(syn.VEHICLE)


@pytest.fixture(scope="session")
def gs_params():
    """The production parameters of every drive mode (conf/base/parameters_gear_strategy.yml)."""
    from onroad.project_config import project_parameters

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return project_parameters()["gear_strategy"]


@pytest.fixture()
def params(gs_params):
    """A deep copy of the production parameters (tests may change them)."""
    return copy.deepcopy(gs_params)


@pytest.fixture(scope="session")
def reference(synthetic):
    return {"road_load": {}, "efficiency": {}, "shift_strategy": synthetic[1].lines()}


@pytest.fixture(scope="session")
def models(synthetic, gs_params):
    """The chain's final model of each drive mode on the synthetic campaign."""
    from onroad.pipelines.gear_strategy.nodes import CHAIN

    return {m: CHAIN.run(synthetic[0], gs_params[m], {"vehicle": syn.VEHICLE})
            for m in ("normal", "sport", "range")}
