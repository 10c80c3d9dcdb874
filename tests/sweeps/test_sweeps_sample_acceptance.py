"""Acceptance on the sample campaign: the coast-down sweep finds configurations that recover the
campaign's true road load (data/01_raw/sample_truth), and the engine equals the plain chain.

Uses the session fixture ``sample_primary`` (tests/conftest.py: the sample campaign ingested by
``kedro run --pipeline=ingestion``).
"""

from __future__ import annotations

import numpy as np
import pytest

from onroad.physics.road_load import RoadLoad, rmse_between_n
from onroad.project_config import PROJECT_ROOT, project_parameters
from onroad.sweeps.algorithms import resolve_algorithm
from onroad.sweeps.analysis import anova_table
from onroad.sweeps.grid import effective_params, expand_codes, parse_spec
from onroad.sweeps.run import SweepProblem, run_sweep
from onroad.sweeps.store import ResultStore

TRUTH = PROJECT_ROOT / "data" / "01_raw" / "sample_truth"
pytestmark = pytest.mark.slow
TRUTH_RMSE_N = 10.0
"""The best configuration's road load must be this close (RMSE in N over the overlap of 15-160
km/h with its range) to the campaign's true road load of the low level: the issue's coastdown
bound. The sweep ranks configurations against the laboratory reference, which deviates from the
truth itself (the sample's lab: sigma 3 % on f0), so the best by loss is not the best by truth
(measured 9.2 N)."""


@pytest.fixture(scope="module")
def inputs(sample_primary, ingested_catalog):
    primary, vehicle, reference, _ = sample_primary
    return {"drives_primary": primary, "vehicle": vehicle, "campaign_reference": reference,
            "drives_meta": ingested_catalog.load("drives_meta")}


def test_coastdown_sweep_block_recovers_the_true_road_load(inputs, tmp_path):
    from onroad.sample.truth import load_truth

    params = project_parameters()
    factors = {  # a slice of Table 4.1 around the seed's selection (Table 4.2): 64 configurations
        "select_coast_segments.max_steering_angle_deg": [1],
        "smooth.spec": [{"method": "ema", "alpha": 0.05}, {"method": "moving_average", "window": 50}],
        "choose_speed_signal.speed_signal": ["can_pitch_corrected", "gnss_pitch_corrected"],
        "trim_segments.trim_s": [5, 10],
        "filter_by_derivative.derivative_min_kmh_per_s": [-3.0],
        "filter_by_derivative.derivative_max_kmh_per_s": [0.0, 0.1],
        "bin_by_speed.bin_width_kmh": [6, 10],
        "fit_road_load.outlier_threshold_std": [None, 1.0],
    }
    block = {**params["sweeps"]["rlc_coastdown"], "factors": factors, "executor": {"kind": "processes", "workers": 1}}
    algo = resolve_algorithm("rlc_coastdown")
    spec = parse_spec("rlc_coastdown", block, algo.chain)
    base = params["rlc_coastdown"]["low"]
    extras = {name: inputs[name] for name in algo.extras}  # vehicle, drives_meta
    problem = SweepProblem(algo.chain, inputs["drives_primary"], base, extras, algo.loss,
                           inputs["campaign_reference"], algo.diagnostics)
    results = run_sweep(spec, problem, ResultStore(tmp_path), progress=False)
    assert len(results) == 64 and results["loss"].notna().mean() > 0.9
    # the engine equals the plain chain on a random subset
    codes = expand_codes(spec)
    for i in np.random.default_rng(0).choice(len(codes), 5, replace=False):
        p = effective_params(spec, base, codes[i], algo.chain)
        try:
            expected = algo.loss(algo.chain.run(inputs["drives_primary"], p, extras), inputs["campaign_reference"], spec.loss_params)
        except Exception:
            expected = np.nan
        assert np.isclose(results["loss"].iloc[i], expected, equal_nan=True, rtol=0, atol=1e-12)
    # the best configuration of the block is close to the campaign's true road load
    best = codes[int(results["loss"].idxmin())]
    model = algo.chain.run(inputs["drives_primary"], effective_params(spec, base, best, algo.chain), extras)
    # the chain's model is as driven (the sweep scores the chain, not the reference-conditions
    # step after it): compare it with the truth as driven
    t = load_truth(TRUTH)
    truth = (t.road_load_as_driven or t.road_load)["low"]
    truth = RoadLoad(truth.f0_n, truth.f1_n_per_kmh, truth.f2_n_per_kmh2, 15.0, 160.0)
    assert rmse_between_n(RoadLoad.from_mapping(model), truth) < TRUTH_RMSE_N
    anova = anova_table(results, spec.factor_paths)
    assert anova["factor"].iloc[0] != "Residual"
