"""The ``single_speed`` run environment narrows the cases; it must not drift from base conf.

Environments replace whole top-level keys, so ``conf/single_speed`` repeats the base blocks of
the cases it keeps. This test fails when a base default changes without the env following.
"""

from pathlib import Path

import pytest
from kedro.config import OmegaConfigLoader

CONF = Path(__file__).resolve().parents[2] / "conf"


def _params(env: str) -> dict:
    return dict(OmegaConfigLoader(str(CONF), base_env="base", default_run_env=env)["parameters"])


@pytest.fixture(scope="module")
def base_and_env():
    return _params("local"), _params("single_speed")


def test_env_keeps_one_gear_and_one_mode(base_and_env):
    _, env = base_and_env
    assert [k for k in env["efficiency_map"] if not k.startswith("_")] == ["gear1_motoring",
                                                                           "gear1_regen"]
    assert [k for k in env["gear_strategy"] if not k.startswith("_")] == ["normal"]
    assert list(env["cycle_simulation"]["runs"]) == ["normal"]


@pytest.mark.parametrize("section", ["rlc_coastdown", "efficiency_map", "gear_strategy"])
def test_kept_cases_equal_their_base_blocks(base_and_env, section):
    base, env = base_and_env
    for case, block in env[section].items():
        assert block == base[section][case], f"{section}.{case} drifted from conf/base"


def test_cycle_simulation_differs_only_in_runs_and_replay_mapping(base_and_env):
    base, env = base_and_env
    b, e = dict(base["cycle_simulation"]), dict(env["cycle_simulation"])
    for key in ("runs", "replay"):
        b.pop(key), e.pop(key)
    assert b == e
