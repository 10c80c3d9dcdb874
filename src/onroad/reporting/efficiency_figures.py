"""Plotly figures of the efficiency maps (seed Figures 5.16-5.19, Appendix A.1).

Plain functions from tables to ``plotly.graph_objects.Figure``; the pipeline saves them as
HTML through the catalog. Efficiencies are shown in percent, speeds in 1/min, torques in N m.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

_SPEED = "motor speed / (1/min)"
_TORQUE = "motor torque / (N m)"


def _pivot(table: pd.DataFrame, value: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speed axis, torque axis and the value grid (torque rows x speed columns; NaN gaps)."""
    p = table.pivot_table(
        index="motor_torque_nm", columns="motor_speed_rpm", values=value, aggfunc="mean"
    )
    return p.columns.to_numpy(float), p.index.to_numpy(float), p.to_numpy(float)


def contour_comparison_figure(
    grid: pd.DataFrame, lab: pd.DataFrame | None, title: str, compared: pd.DataFrame | None = None
) -> go.Figure:
    """Lab vs driving-data contour maps side by side on one colour scale (Figures 5.16/5.18).

    ``grid``: the high-fidelity map; ``lab``: the dynamometer grid or None; ``compared``: the
    lab points inside the covered range. As in the seed, the lab map is limited to the domain
    the driving data covers (the compared points) when they are given.
    """
    if lab is not None and compared is not None and len(compared):
        key = ["motor_speed_rpm", "motor_torque_nm"]
        lab = lab.merge(compared[key].drop_duplicates(), on=key, how="inner")
    has_lab = lab is not None and len(lab) > 0
    titles = ("dynamometer", "driving data") if has_lab else ("driving data",)
    fig = make_subplots(rows=1, cols=len(titles), subplot_titles=titles, shared_yaxes=True)
    values = [100 * grid["efficiency"].to_numpy(float)] if len(grid) else [np.array([0.0, 100.0])]
    if has_lab:
        values.append(100 * lab["efficiency"].to_numpy(float))
    zmin = float(np.nanpercentile(np.concatenate(values), 1)) if len(grid) else 0.0
    zmax = float(np.nanmax(np.concatenate(values))) if len(grid) else 100.0
    contour = dict(zmin=zmin, zmax=zmax, colorscale="Viridis", contours_coloring="heatmap",
                   line_width=0.5, connectgaps=False)
    col = 1
    if has_lab:
        x, y, z = _pivot(lab, "efficiency")
        fig.add_trace(go.Contour(x=x, y=y, z=100 * z, showscale=False, name="lab", **contour), 1, 1)
        if compared is not None and len(compared):
            fig.add_trace(
                go.Scatter(x=compared["motor_speed_rpm"], y=compared["motor_torque_nm"],
                           mode="markers", marker=dict(size=4, color="white"),
                           name="compared lab points"), 1, 1)
        col = 2
    if len(grid):
        x, y, z = _pivot(grid, "efficiency")
        fig.add_trace(
            go.Contour(x=x, y=y, z=100 * z, name="driving data",
                       colorbar=dict(title="efficiency / %"), **contour), 1, col)
    fig.update_xaxes(title_text=_SPEED)
    fig.update_yaxes(title_text=_TORQUE, col=1)
    fig.update_layout(title=title)
    return fig


def difference_figure(points: pd.DataFrame, title: str) -> go.Figure:
    """Driving-data minus lab efficiency at the compared lab points, percentage points (5.17)."""
    fig = go.Figure()
    if len(points):
        lim = float(max(np.nanmax(np.abs(points["difference_pct_points"])), 1.0))
        fig.add_trace(
            go.Scatter(
                x=points["motor_speed_rpm"], y=points["motor_torque_nm"], mode="markers",
                marker=dict(size=14, symbol="square", color=points["difference_pct_points"],
                            colorscale="RdBu_r", cmin=-lim, cmax=lim,
                            colorbar=dict(title="difference / %-points")),
                text=[f"lab {a:.1%}, drive {b:.1%}, n={n}" for a, b, n in zip(
                    points["efficiency_lab"], points["efficiency_drive"], points["n_samples"])],
                name="drive - lab",
            )
        )
    fig.update_layout(title=title, xaxis_title=_SPEED, yaxis_title=_TORQUE)
    return fig


def points_figure(
    samples: pd.DataFrame, title: str, max_points: int = 20000, seed: int = 0
) -> go.Figure:
    """Individual momentary efficiencies on the operating plane (Figure A.1), subsampled."""
    if len(samples) > max_points:
        samples = samples.sample(n=max_points, random_state=seed)
    fig = go.Figure()
    if len(samples):
        fig.add_trace(
            go.Scattergl(
                x=samples["motor_speed_rpm"], y=samples["motor_torque_nm"], mode="markers",
                marker=dict(size=3, color=100 * samples["efficiency"], colorscale="Viridis",
                            colorbar=dict(title="efficiency / %")),
                name="samples",
            )
        )
    fig.update_layout(title=title, xaxis_title=_SPEED, yaxis_title=_TORQUE)
    return fig


def coverage_figure(coverage: pd.DataFrame, title: str) -> go.Figure:
    """Samples per cell and spread per cell (Figures A.4/A.5); under-covered cells marked."""
    fig = make_subplots(rows=1, cols=2, shared_yaxes=True,
                        subplot_titles=("samples per cell", "spread (std) / %-points"))
    if len(coverage):
        x, y, n = _pivot(coverage, "n_samples")
        fig.add_trace(go.Heatmap(x=x, y=y, z=np.log10(np.where(n > 0, n, np.nan)),
                                 colorscale="Blues", colorbar=dict(title="log10 n", x=0.45),
                                 name="samples"), 1, 1)
        x, y, s = _pivot(coverage, "std")
        fig.add_trace(go.Heatmap(x=x, y=y, z=100 * s, colorscale="Magma",
                                 colorbar=dict(title="std / %-points"), name="spread"), 1, 2)
        under = coverage[coverage["reachable"] & ~coverage["covered"]]
        if len(under):
            fig.add_trace(go.Scatter(x=under["motor_speed_rpm"], y=under["motor_torque_nm"],
                                     mode="markers", marker=dict(symbol="x", color="red", size=7),
                                     name="under-covered (drive here next)"), 1, 1)
    fig.update_xaxes(title_text=_SPEED)
    fig.update_yaxes(title_text=_TORQUE, col=1)
    fig.update_layout(title=title)
    return fig
