"""Plotly figure of the ingestion report: what each drive contributed and what went wrong."""

from __future__ import annotations

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from onroad.schema import CAN_SIGNALS, IMU_SIGNALS

_TABLE_COLUMNS = ("drive", "source", "status", "duration_s", "distance_km", "n_frames",
                  "imu_offset_s", "imu_correlation", "n_duplicate_timestamps", "n_gaps",
                  "imu_status", "unit_status", "problem", "unit_problem")
"""Columns of the report's table (``unit_problem`` also holds the unit checks' warnings on
drives they keep, which ``problem`` leaves out)."""


def _fmt(v: object) -> str:
    if v is None or (isinstance(v, float) and np.isnan(v)) or v is pd.NA:
        return ""
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 100 else f"{v:.0f}"
    return str(v)


def _presence(report: pd.DataFrame) -> tuple[np.ndarray, list[str]]:
    """Per drive and canonical signal: 1 logged, 0.5 derived or from drives.yml, 0 missing."""
    signals = [*CAN_SIGNALS, *IMU_SIGNALS]
    z = np.zeros((len(report), len(signals)))
    for i, row in enumerate(report.itertuples(index=False)):
        present = set(str(row.signals_present or "").split(";"))
        derived = set(str(row.signals_derived or "").split(";"))
        derived |= set(str(row.signals_filled_from_drives_yml or "").split(";"))
        for j, s in enumerate(signals):
            z[i, j] = 1.0 if s in present else (0.5 if s in derived else 0.0)
    return z, signals


def ingestion_report_figure(report: pd.DataFrame) -> go.Figure:
    """Table of the report, signal coverage heatmap, duration/gaps per drive and the IMU
    clock offsets with their correlation."""
    drives = report["drive"].astype(str).tolist()
    fig = make_subplots(
        rows=3, cols=2,
        specs=[[{"type": "table", "colspan": 2}, None], [{"colspan": 2}, None], [{}, {}]],
        row_heights=[0.34, 0.36, 0.30], vertical_spacing=0.07,
        subplot_titles=("Ingestion report", "Signals per drive (logged / derived or drives.yml / "
                        "missing)", "Duration and gaps per drive", "IMU clock offset (IMU - CAN)"),
    )
    cols = [c for c in _TABLE_COLUMNS if c in report.columns]
    fig.add_trace(go.Table(
        header={"values": cols, "align": "left"},
        cells={"values": [[_fmt(v) for v in report[c]] for c in cols], "align": "left"},
    ), row=1, col=1)
    z, signals = _presence(report)
    fig.add_trace(go.Heatmap(
        z=z, x=signals, y=drives, zmin=0, zmax=1, showscale=False,
        colorscale=[[0.0, "#d62728"], [0.5, "#ffbf00"], [1.0, "#2ca02c"]],
        hovertemplate="%{y}: %{x} = %{z}<extra></extra>",
    ), row=2, col=1)
    fig.add_trace(go.Bar(x=drives, y=report["duration_s"] / 60.0, name="duration (min)"),
                  row=3, col=1)
    fig.add_trace(go.Bar(x=drives, y=pd.to_numeric(report["n_gaps"], errors="coerce"),
                         name="gaps (count)"), row=3, col=1)
    fig.add_trace(go.Bar(x=drives, y=pd.to_numeric(report["n_duplicate_timestamps"],
                                                    errors="coerce"),
                         name="duplicate timestamps (count)"), row=3, col=1)
    has = report["imu_offset_s"].notna()
    fig.add_trace(go.Scatter(
        x=report.loc[has, "drive"].astype(str), y=report.loc[has, "imu_offset_s"],
        mode="markers", name="offset (s)",
        marker={"size": 11, "color": report.loc[has, "imu_correlation"], "colorscale": "Viridis",
                "cmin": 0.9, "cmax": 1.0, "colorbar": {"title": "r", "len": 0.28, "y": 0.14}},
        hovertemplate="%{x}: %{y:.3f} s, r = %{marker.color:.4f}<extra></extra>",
    ), row=3, col=2)
    fig.update_yaxes(title_text="min / count", row=3, col=1)
    fig.update_yaxes(title_text="offset (s)", row=3, col=2)
    fig.update_layout(height=1100, barmode="group", title="Ingestion of the campaign",
                      legend={"orientation": "h", "y": -0.05})
    return fig
