"""Plotly figures of the gear-strategy estimation (seed Appendix A.2, Figures 5.22 and 5.23).

Every builder takes the chain's final ``model`` dict (see ``onroad.pipelines.gear_strategy.
nodes``) and returns a ``plotly.graph_objects.Figure``; a mode that was not fitted (holds one
gear, single-speed vehicle, no data) gets a figure that says so instead of an empty plot.
Axes: vehicle speed in km/h on x; torque (N m), accelerator pedal (%) or mechanical power (kW)
on y.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

SPEED = "vehicle_speed_kmh"
PANELS = (
    ("motor_torque_nm", "motor torque (N m)", 1.0),
    ("accelerator_pedal_pct", "accelerator pedal (%)", 1.0),
    ("mechanical_power_w", "mechanical power (kW)", 1e-3),
)
"""(column, axis title, factor from the column's unit to the axis unit)."""

KIND_COLOURS = {"upshift": "#1f77b4", "free_deceleration": "#2ca02c", "braking": "#d62728",
                "kick_down": "#9467bd", "part_load": "#ff7f0e"}


def _not_fitted(model: dict[str, Any], title: str) -> go.Figure | None:
    status = model.get("status")
    if status == "fitted":
        return None
    text = {
        "holds_gear": f"drive mode {model['drive_mode']} holds gear {model.get('holds_gear')}: "
                      "no shift strategy to fit",
        "single_speed": "single-speed vehicle: no shift strategy",
        "no_data": f"no samples recorded in drive mode {model['drive_mode']}",
    }.get(str(status), f"status {status}")
    fig = go.Figure()
    fig.add_annotation(text=text, x=0.5, y=0.5, xref="paper", yref="paper", showarrow=False,
                       font={"size": 16})
    fig.update_layout(title=title, xaxis={"visible": False}, yaxis={"visible": False})
    return fig


def _panels(title: str) -> go.Figure:
    fig = make_subplots(rows=1, cols=3, subplot_titles=[p[1] for p in PANELS],
                        horizontal_spacing=0.07)
    for c, (_, label, _) in enumerate(PANELS, start=1):
        fig.update_xaxes(title_text="vehicle speed (km/h)", row=1, col=c)
        fig.update_yaxes(title_text=label, row=1, col=c)
    fig.update_layout(title=title, height=480, width=1500, legend={"orientation": "h", "y": -0.18})
    return fig


def _scatter(fig, frame, name, colour, symbol="circle", size=7, legend=True, hover=None, opacity=0.85):
    for c, (col, _, k) in enumerate(PANELS, start=1):
        if col not in frame:
            continue
        fig.add_trace(go.Scatter(
            x=frame[SPEED], y=frame[col] * k, mode="markers", name=name, legendgroup=name,
            showlegend=legend and c == 1, opacity=opacity, text=hover,
            marker={"color": colour, "symbol": symbol, "size": size},
        ), row=1, col=c)


def raw_events_figure(model: dict[str, Any]) -> go.Figure:
    """Figure A.19: every gear change in the three domains, by kind; excluded ones as grey x."""
    title = f"Gear changes, drive mode {model['drive_mode']} (raw, state before the change)"
    fig = _not_fitted(model, title)
    if fig is not None:
        return fig
    fig = _panels(title)
    ev = model["events"]
    used = ev[ev["excluded_reason"] == ""]
    for kind, colour in KIND_COLOURS.items():
        part = used[used["kind"] == kind]
        if len(part):
            _scatter(fig, part, f"{kind} ({len(part)})", colour,
                     hover=part["drive"].astype(str) + " t=" + part["time_s"].round(1).astype(str))
    excl = ev[ev["excluded_reason"] != ""]
    if len(excl):
        _scatter(fig, excl, f"excluded ({len(excl)})", "#999999", "x", hover=excl["excluded_reason"])
    return fig


def outliers_figure(model: dict[str, Any]) -> go.Figure:
    """Figure A.20/A.22: upshift inliers and DBSCAN outliers (red)."""
    title = f"Upshift outliers (DBSCAN in the normalised space), drive mode {model['drive_mode']}"
    fig = _not_fitted(model, title)
    if fig is not None:
        return fig
    fig = _panels(title)
    ev = model["events"]
    up = ev[(ev["direction"] == "up") & (ev["excluded_reason"] == "")]
    _scatter(fig, up[~up["outlier"]], f"inliers ({int((~up['outlier']).sum())})", "#1f77b4")
    _scatter(fig, up[up["outlier"]], f"outliers ({int(up['outlier'].sum())})", "#d62728", "x", 9)
    return fig


def merged_figure(model: dict[str, Any]) -> go.Figure:
    """Figure A.21: the merged upshift points (marker size ~ events merged) and the medoids."""
    title = f"Merged upshift points and k-means medoids, drive mode {model['drive_mode']}"
    fig = _not_fitted(model, title)
    if fig is not None:
        return fig
    fig = _panels(title)
    m = model["merged"]
    size = 6 + 3 * np.sqrt(m["weight"].to_numpy())
    for c, (col, _, k) in enumerate(PANELS, start=1):
        if col in m:
            fig.add_trace(go.Scatter(x=m[SPEED], y=m[col] * k, mode="markers", name="merged points",
                                     legendgroup="merged", showlegend=c == 1,
                                     marker={"size": size, "color": "#1f77b4", "opacity": 0.6},
                                     text=m["weight"].map(lambda w: f"{w:g} event(s)")), row=1, col=c)
    _add_medoids(fig, model)
    return fig


def _add_medoids(fig: go.Figure, model: dict[str, Any]) -> None:
    for c, (col, _, k) in enumerate(PANELS, start=1):
        med = model.get("medoids", {}).get(col)
        if med is not None:
            fig.add_trace(go.Scatter(x=med[SPEED], y=med[col] * k, mode="markers", name="medoids",
                                     legendgroup="medoids", showlegend=c == 1,
                                     marker={"size": 12, "color": "#ff7f0e", "symbol": "diamond",
                                             "line": {"width": 1, "color": "black"}}), row=1, col=c)


def _reference(campaign_reference: dict | None, mode: str, direction: str) -> pd.DataFrame | None:
    ref = (campaign_reference or {}).get("shift_strategy")
    if ref is None or len(ref) == 0:
        return None
    sel = ref[(ref["drive_mode"].astype(str) == mode) & (ref["direction"].astype(str) == direction)]
    return sel if len(sel) else None


def boundary_figure(model: dict[str, Any], campaign_reference: dict | None) -> go.Figure:
    """Figure 5.22/A.23: the fitted upshift boundary in each domain, with points, medoids,
    the reference lines (speed–torque only) and the estimated downshift speeds."""
    mode = model["drive_mode"]
    title = f"Upshift boundary, drive mode {mode}: estimated vs reference"
    fig = _not_fitted(model, title)
    if fig is not None:
        return fig
    fig = _panels(title)
    m = model["merged"]
    _scatter(fig, m, "merged points", "#aec7e8", size=6, opacity=0.7)
    _add_medoids(fig, model)
    for c, (col, _, k) in enumerate(PANELS, start=1):
        b = model["boundaries"].get(col)
        if b is not None:
            fig.add_trace(go.Scatter(x=b[SPEED], y=b[col] * k, mode="lines", name="estimated upshift",
                                     legendgroup="est", showlegend=c == 1,
                                     line={"color": "#1f77b4", "width": 3}), row=1, col=c)
    for direction, dash in (("up", "solid"), ("down", "dot")):
        ref = _reference(campaign_reference, mode, direction)
        if ref is not None:
            fig.add_trace(go.Scatter(x=ref[SPEED], y=ref["motor_torque_nm"], mode="lines",
                                     name=f"reference {direction}shift",
                                     line={"color": "#2ca02c", "width": 3, "dash": dash}), row=1, col=1)
    rule = model.get("downshift", {})
    for key, colour in (("free_deceleration_speed_kmh", "#2ca02c"), ("braking_speed_kmh", "#d62728")):
        v = rule.get(key)
        if v is not None and np.isfinite(v):
            for c in range(1, 4):
                fig.add_vline(x=v, line={"color": colour, "dash": "dash", "width": 1.5}, row=1, col=c)
            fig.add_annotation(x=v, y=1.02, xref="x", yref="paper", showarrow=False,
                               text=f"downshift {key.split('_speed')[0].replace('_', ' ')} {v:.1f} km/h",
                               font={"color": colour, "size": 11})
    return fig


def gear_domains_figure(
    domains: pd.DataFrame, model: dict[str, Any], campaign_reference: dict | None
) -> go.Figure:
    """Figure 5.23: the cells of the speed–torque plane by dominant gear, with the estimated
    upshift boundary and downshift speed (and the reference lines when given)."""
    mode = model["drive_mode"]
    title = f"Gear domains, drive mode {mode}"
    fig = go.Figure()
    if domains is None or domains.empty:
        return _not_fitted(model, title) or fig.update_layout(title=title + " (no moving samples)")
    dom = domains[domains["dominant"]]
    palette = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
    for g, part in dom.groupby("gear"):
        fig.add_trace(go.Scatter(
            x=part[SPEED], y=part["motor_torque_nm"], mode="markers", name=f"gear {g}",
            marker={"symbol": "square", "size": 9, "color": palette[(int(g) - 1) % len(palette)],
                    "opacity": (0.25 + 0.6 * part["share"]).clip(0, 1).tolist()},
            text=part["share"].map(lambda s: f"share {s:.0%}"),
        ))
    if model.get("status") == "fitted":
        b = model["boundaries"]["motor_torque_nm"]
        fig.add_trace(go.Scatter(x=b[SPEED], y=b["motor_torque_nm"], mode="lines",
                                 name="estimated upshift", line={"color": "black", "width": 3}))
        v = model["downshift"]["free_deceleration_speed_kmh"]
        if v is not None and np.isfinite(v):
            fig.add_vline(x=v, line={"color": "black", "dash": "dash"},
                          annotation_text=f"downshift {v:.1f} km/h")
    ref = _reference(campaign_reference, mode, "up")
    if ref is not None:
        fig.add_trace(go.Scatter(x=ref[SPEED], y=ref["motor_torque_nm"], mode="lines",
                                 name="reference upshift", line={"color": "#2ca02c", "width": 3}))
    if model.get("status") == "holds_gear":
        title += f" (holds gear {model.get('holds_gear')})"
    fig.update_layout(title=title, xaxis_title="vehicle speed (km/h)",
                      yaxis_title="motor torque (N m)", height=600, width=900)
    return fig
