"""Figure builders: lab vs drive share one colour scale; differences are centred on zero."""

from __future__ import annotations

import numpy as np
import pandas as pd
import synthetic as syn

from onroad.reporting.efficiency_figures import (
    contour_comparison_figure,
    coverage_figure,
    difference_figure,
    points_figure,
)


def test_contours_share_scale_and_lab_is_limited_to_compared_points():
    lab = syn.lab_grid(1)
    grid = lab.assign(efficiency=lab.efficiency - 0.01, n_samples=10, std=0.01)
    compared = lab.iloc[:40]
    fig = contour_comparison_figure(grid, lab, "t", compared=compared)
    contours = [t for t in fig.data if t.type == "contour"]
    assert len(contours) == 2
    assert contours[0].zmin == contours[1].zmin and contours[0].zmax == contours[1].zmax
    lab_z = np.asarray(contours[0].z, dtype=float)
    assert np.isfinite(lab_z).sum() == 40  # only the compared lab points
    assert 100 * grid.efficiency.max() <= contours[1].zmax + 1e-9


def test_difference_scale_is_symmetric_and_other_figures_build():
    pts = pd.DataFrame({"motor_speed_rpm": [1000.0, 2000.0], "motor_torque_nm": [50.0, 50.0],
                        "efficiency_lab": [0.9, 0.9], "efficiency_drive": [0.93, 0.89],
                        "difference_pct_points": [3.0, -1.0], "n_samples": [20, 30]})
    marker = difference_figure(pts, "d").data[0].marker
    assert marker.cmin == -3.0 and marker.cmax == 3.0
    samples = pd.DataFrame({"motor_speed_rpm": np.arange(100.0), "motor_torque_nm": 1.0,
                            "efficiency": 0.9})
    assert len(points_figure(samples, "p", max_points=10).data[0].x) == 10
    cov = pd.DataFrame({"motor_speed_rpm": [250.0, 750.0], "motor_torque_nm": [10.0, 10.0],
                        "n_samples": [0, 100], "std": [np.nan, 0.02],
                        "reachable": [True, True], "covered": [False, True]})
    fig = coverage_figure(cov, "c")
    assert [t.name for t in fig.data][-1].startswith("under-covered")
