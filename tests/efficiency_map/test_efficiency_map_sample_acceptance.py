"""Acceptance on the default sample campaign against its true efficiency function (issue 4).

Per gear (motoring): MAE <= 1.5 and RMSE <= 2.5 percentage points over the lab grid points
inside the covered range, both for the seed's comparison (driving samples aggregated at each
lab point) and for the map itself (the lookup the cycle simulation uses); regen: MAE <= 2.5.
"""

from __future__ import annotations

import numpy as np
import pytest

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.pipelines.efficiency_map.evaluation import compare_points
from onroad.pipelines.efficiency_map.nodes import CHAIN, sweep_loss

NO_RECORD = {"power_calibration": None}  # no campaign record: each case estimates its own

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def maps(em_sample_primary, em_params):
    primary, vehicle, _, _ = em_sample_primary
    out = {}
    for gear in range(1, int(vehicle["n_gears"]) + 1):
        for direction in ("motoring", "regen"):
            case = f"gear{gear}_{direction}"
            out[case] = CHAIN.run(primary, em_params[case], NO_RECORD | {"vehicle": vehicle})
    return out


def _truth_points(state, reference, truth):
    lab = reference["efficiency"][state.gear].copy()
    if state.direction == "regen":
        lab["motor_torque_nm"] = -lab["motor_torque_nm"]
    lab["efficiency"] = truth.efficiency(state.gear, lab["motor_speed_rpm"].to_numpy(),
                                         lab["motor_torque_nm"].to_numpy(), state.direction)
    return lab[np.isfinite(lab["efficiency"])].reset_index(drop=True)


def _metrics(diff_pct):
    return float(np.mean(np.abs(diff_pct))), float(np.sqrt(np.mean(diff_pct**2)))


@pytest.mark.parametrize("direction", ["motoring", "regen"])
@pytest.mark.parametrize("gear", [1, 2])
def test_map_matches_truth(maps, em_sample_primary, em_params, gear, direction):
    _, vehicle, reference, truth = em_sample_primary
    if gear > vehicle["n_gears"]:
        pytest.skip("single-speed vehicle")
    case = f"gear{gear}_{direction}"
    state = maps[case]
    lab = _truth_points(state, reference, truth)
    points = compare_points(state, lab, em_params[case]["compare_with_reference"])
    assert len(points) >= 20
    mae, rmse = _metrics(points["difference_pct_points"].to_numpy())
    lut = EfficiencyLookup.from_table(state.grid)
    eta, outside = lut.efficiency(points["motor_speed_rpm"].to_numpy(),
                                  points["motor_torque_nm"].to_numpy())
    assert outside.mean() < 0.2  # the map covers what the comparison covers
    lut_mae, lut_rmse = _metrics(100 * (eta - points["efficiency_lab"].to_numpy())[~outside])
    print(f"{case}: comparison MAE {mae:.2f} RMSE {rmse:.2f} (n={len(points)}); "
          f"map MAE {lut_mae:.2f} RMSE {lut_rmse:.2f} (n={int((~outside).sum())})")
    if direction == "motoring":
        assert mae <= 1.5 and rmse <= 2.5, (mae, rmse)
        assert lut_mae <= 1.5 and lut_rmse <= 2.5, (lut_mae, lut_rmse)
    else:
        assert mae <= 2.5 and lut_mae <= 2.5, (mae, lut_mae)


@pytest.mark.parametrize("gear", [1, 2])
def test_against_the_campaign_dyno_grid(maps, em_sample_primary, em_params, gear):
    """The pipeline's own comparison (noisy lab grid) is close to the truth comparison."""
    _, vehicle, reference, _ = em_sample_primary
    if gear > vehicle["n_gears"]:
        pytest.skip("single-speed vehicle")
    case = f"gear{gear}_motoring"
    loss = sweep_loss(maps[case], reference, em_params[case]["compare_with_reference"])
    assert np.isfinite(loss) and loss <= 3.0


@pytest.fixture(scope="module")
def single_speed_project(tmp_path_factory):
    """The single-speed preset generated, ingested and mapped with ``kedro run`` in a copy of
    the project's conf (no change to conf or code)."""
    import os
    import shutil

    from kedro.framework.session import KedroSession
    from kedro.framework.startup import bootstrap_project

    from onroad.project_config import PROJECT_ROOT
    from onroad.sample import generate_campaign

    root = tmp_path_factory.mktemp("em_single_speed")
    generate_campaign("compact_bev_1gear", root / "campaign", root / "truth", seed=0,
                      scale=1.0, progress=False)
    proj = root / "project"
    (proj / "conf" / "local").mkdir(parents=True)
    shutil.copy(PROJECT_ROOT / "pyproject.toml", proj / "pyproject.toml")
    shutil.copytree(PROJECT_ROOT / "conf" / "base", proj / "conf" / "base")
    (proj / "src").mkdir()
    os.environ["KEDRO_DISABLE_TELEMETRY"] = "true"
    bootstrap_project(proj)
    for name in ("ingestion", "efficiency_map"):
        with KedroSession.create(project_path=proj,
                                 runtime_params={"raw_dir": str(root / "campaign")}) as session:
            session.run(pipeline_names=[name])
    return proj


def _newest_csv(path):
    import pandas as pd

    return pd.read_csv(sorted(path.iterdir())[-1] / path.name)


def test_single_speed_preset_yields_one_map_per_direction(single_speed_project):
    models = single_speed_project / "data/06_models/efficiency_map"
    for direction in ("motoring", "regen"):
        assert len(_newest_csv(models / f"gear1_{direction}.csv")) > 50
        assert not (models / f"gear2_{direction}.csv").exists()  # vehicle.yml: one gear
    comp = _newest_csv(single_speed_project / "data/08_reporting/efficiency_map_comparison.csv")
    assert comp[["gear", "direction"]].values.tolist() == [[1, "motoring"]]
