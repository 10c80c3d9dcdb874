"""Grid expansion, configuration keys and the conf's grids (seed Tables 4.1, 4.3, 4.5, 4.7)."""

from __future__ import annotations

import numpy as np
import pytest
import toy_chain
from sweeps_testlib import make_spec

from onroad.project_config import project_parameters
from onroad.stages import Chain, Stage
from onroad.sweeps.algorithms import resolve_algorithm
from onroad.sweeps.grid import SweepConfigError, config_keys, expand_codes, level_label, parse_spec

SEED_TABLES = {  # sweep -> level counts per factor, in the seed's table order
    "rlc_coastdown": (293_760, [3, 17, 4, 4, 4, 6, 5, 3]),
    "rlc_constant_speed": (15_552, [4, 3, 4, 3, 9, 4, 3]),
    "efficiency_map": (2_160_000, [5, 5, 16, 3, 12, 6, 25]),
    "gear_strategy": (120_960, [7, 4, 3, 6, 4, 3, 4, 5]),
}


def _chain_for(block: dict) -> Chain:
    """The algorithm's chain; before it exists, a stand-in with the stage names of the grid."""
    try:
        return resolve_algorithm(block["algorithm"], block.get("chain")).chain
    except SweepConfigError:
        names = list(dict.fromkeys(k.split(".")[0] for k in block["factors"]))
        return Chain("standin", tuple(Stage(n, lambda d, p: d, n, "mining") for n in names))


@pytest.mark.parametrize("name", sorted(SEED_TABLES))
def test_conf_grids_are_the_seed_tables(name):
    block = project_parameters()["sweeps"][name]
    spec = parse_spec(name, block, _chain_for(block))
    n, counts = SEED_TABLES[name]
    assert spec.n_full == n
    assert [len(v) for v in block["factors"].values()] == counts
    assert spec.limit is None and spec.sample is None


def test_coastdown_derivative_limits_are_the_seed_values_in_kmh_per_second():
    """Seed Table 4.1: km/h per *sample* at 10 Hz; the algorithm reads km/h per *second*."""
    f = project_parameters()["sweeps"]["rlc_coastdown"]["factors"]
    per_sample_lo = [-0.5, -0.4, -0.3, -0.2]
    per_sample_hi = [-0.01, 0.0, 0.01, 0.02, 0.03, 0.04]
    np.testing.assert_allclose(f["filter_by_derivative.derivative_min_kmh_per_s"], np.multiply(per_sample_lo, 10.0))
    np.testing.assert_allclose(f["filter_by_derivative.derivative_max_kmh_per_s"], np.multiply(per_sample_hi, 10.0))


def test_full_factorial_is_lexicographic_in_stage_order():
    spec = make_spec()
    codes = expand_codes(spec)
    assert len(codes) == 288 and len({tuple(r) for r in codes.tolist()}) == 288
    assert [f.stage_index for f in spec.factors] == sorted(f.stage_index for f in spec.factors)
    assert (np.diff(codes[:, 0]) >= 0).all()  # the first stage's factor varies slowest


def test_limit_and_sample():
    assert len(expand_codes(make_spec(limit=10))) == 10
    s = expand_codes(make_spec(sample=25, seed=4))
    assert len(s) == 25 and (np.diff([int("".join(map(str, r))) for r in s.tolist()]) > 0).all()
    assert not np.array_equal(s, expand_codes(make_spec(sample=25, seed=5)))


def test_config_keys_depend_on_the_effective_parameters_only():
    spec = make_spec()
    base = toy_chain.BASE_PARAMS
    keys = config_keys(spec, base, expand_codes(spec), toy_chain.CHAIN)
    assert len(set(keys)) == len(keys)
    # reordering factors and levels gives the same set of keys
    rev = {k: list(reversed(v)) for k, v in reversed(list(toy_chain.FACTORS.items()))}
    spec2 = make_spec(factors=rev)
    assert set(config_keys(spec2, base, expand_codes(spec2), toy_chain.CHAIN)) == set(keys)
    # a factor moved into the base case keeps the keys of the configurations it fixes
    fewer = dict(toy_chain.FACTORS)
    fewer.pop("fit_road_load.outlier_std")
    spec3 = make_spec(factors=fewer)
    base3 = {**base, "fit_road_load": {**base["fit_road_load"], "outlier_std": None}}
    assert set(config_keys(spec3, base3, expand_codes(spec3), toy_chain.CHAIN)) < set(keys)
    # another loss is another configuration
    spec4 = make_spec(loss_params={"reference": "other"})
    assert not set(config_keys(spec4, base, expand_codes(spec4), toy_chain.CHAIN)) & set(keys)


def test_level_labels():
    assert level_label(None) == "none"
    assert level_label({"method": "ema", "alpha": 0.05}) == "ema alpha=0.05"
    assert level_label({"method": "savgol", "window": 25, "polyorder": 3}) == "savgol polyorder=3,window=25"
    assert level_label(0.5) == "0.5"


@pytest.mark.parametrize(
    "factors, match",
    [
        ({"no_such_stage.x": [1, 2]}, "no stage 'no_such_stage'"),
        ({"smooth": [1, 2]}, "must be '<stage>.<param>'"),
        ({"smooth.smoothing": []}, "non-empty list"),
        ({"trim_segments.trim_s": [1, 1]}, "duplicate levels"),
    ],
)
def test_bad_grids_give_a_specific_error(factors, match):
    with pytest.raises(SweepConfigError, match=match):
        make_spec(factors=factors)


def test_bad_executor_and_missing_keys():
    with pytest.raises(SweepConfigError, match="executor.kind"):
        make_spec(executor={"kind": "threads"})
    with pytest.raises(SweepConfigError, match="base_case is missing"):
        parse_spec("x", {"algorithm": "a", "factors": {"smooth.s": [1]}}, toy_chain.CHAIN)
    with pytest.raises(SweepConfigError, match="cannot import"):
        resolve_algorithm("does_not_exist")
