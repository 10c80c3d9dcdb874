"""Plotly figures of the road-load pipelines (seed Figures 5.1, 5.2, 5.3, 5.12-5.15).

Builders take plain tables/dicts and return ``plotly.graph_objects.Figure``; the pipelines save
them as HTML through the catalog (``plotly.HTMLDataset`` under ``data/08_reporting``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from onroad.physics.road_load import RoadLoad

_MAX_POINTS_PER_PANEL = 60_000


def _segment_lines(samples: pd.DataFrame, speed_col: str) -> tuple[list, list]:
    """Time since segment start (s) and speed (km/h) of all segments, separated by None."""
    if samples.empty:
        return [], []
    step = max(1, len(samples) // _MAX_POINTS_PER_PANEL)
    xs: list = []
    ys: list = []
    for _, g in samples.groupby("segment", sort=False):
        t = g["time_s"].to_numpy(float)[::step]
        v = g[speed_col].to_numpy(float)[::step]
        xs += [*(t - t[0]).tolist(), None]
        ys += [*v.tolist(), None]
    return xs, ys


def segments_figure(raw: Any, processed: Any, title: str = "") -> go.Figure:
    """Raw vs processed segments, speed over time since segment start (Figure 5.1/5.12)."""
    fig = make_subplots(rows=1, cols=2, shared_yaxes=True, subplot_titles=(
        f"raw: {raw.samples['segment'].nunique()} segments, {len(raw.samples)} samples",
        f"processed: {processed.samples['segment'].nunique()} segments, "
        f"{len(processed.samples)} samples"))
    for col, (data, speed) in enumerate(((raw, "speed_can_kmh"), (processed, "speed_kmh")), 1):
        x, y = _segment_lines(data.samples, speed if speed in data.samples else "speed_can_kmh")
        fig.add_trace(go.Scattergl(x=x, y=y, mode="lines", line={"width": 1},
                                   name="raw" if col == 1 else "processed"), row=1, col=col)
        fig.update_xaxes(title_text="time since segment start / s", row=1, col=col)
    fig.update_yaxes(title_text="vehicle speed / km/h", row=1, col=1)
    fig.update_layout(title=title or f"{raw.method} {raw.case}: segments", template="plotly_white")
    return fig


def _curve(model: Mapping[str, Any], name: str, dash: str | None = None, width: float = 2.0,
           color: str | None = None) -> go.Scatter:
    rl = RoadLoad.from_mapping(dict(model))
    v = np.linspace(rl.v_min_kmh, rl.v_max_kmh, 200)
    return go.Scatter(x=v, y=rl.force_n(v), mode="lines", name=name,
                      line={"dash": dash, "width": width, "color": color})


def force_figure(points: pd.DataFrame, model: Mapping[str, Any],
                 campaign_reference: Mapping[str, Any] | None = None) -> go.Figure:
    """Force over speed with the spread band and the fit (Figure 5.2/5.13), with the reference
    models for comparison (dotted)."""
    p = points.sort_values("speed_kmh")
    v, f, sd = (p[c].to_numpy(float) for c in ("speed_kmh", "force_n", "force_std_n"))
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=np.concatenate((v, v[::-1])), y=np.concatenate((f + sd, (f - sd)[::-1])),
                             fill="toself", line={"width": 0}, fillcolor="rgba(31,119,180,0.2)",
                             name="±1 std across segments", hoverinfo="skip"))
    mode = "lines+markers" if model.get("method") == "coastdown" else "markers"
    fig.add_trace(go.Scatter(x=v, y=f, mode=mode, name="mean force", marker={"size": 6},
                             customdata=p["n_segments"], hovertemplate=(
                                 "%{x:.1f} km/h: %{y:.1f} N (%{customdata:.0f} segments)")))
    ci = model.get("ci90") or {}
    label = (f"fit: {model['f0_n']:.1f} + {model['f1_n_per_kmh']:.4f} v + "
             f"{model['f2_n_per_kmh2']:.5f} v²")
    if ci:
        label += " (90% CI in JSON)"
    fig.add_trace(_curve(model, label, color="crimson", width=3))
    for name, ref in sorted(((campaign_reference or {}).get("road_load") or {}).items()):
        fig.add_trace(_curve(ref, f"reference {name}", dash="dot", width=1.5))
    fig.update_layout(title=f"{model['method']} {model['case']}: resistive force over speed",
                      xaxis_title="vehicle speed / km/h", yaxis_title="resistive force / N",
                      template="plotly_white")
    return fig


def pitch_figure(effect: pd.DataFrame, title: str = "") -> go.Figure:
    """Force over speed with vs without pitch correction, with spread bands (Figure 5.3)."""
    fig = go.Figure()
    colors = {"uncorrected": "rgba(127,127,127,{a})", "pitch_corrected": "rgba(31,119,180,{a})"}
    for variant, g in effect.groupby("variant", sort=False):
        g = g.sort_values("speed_kmh")
        v, f, sd = (g[c].to_numpy(float) for c in ("speed_kmh", "force_n", "force_std_n"))
        c = colors.get(str(variant), "rgba(44,160,44,{a})")
        fig.add_trace(go.Scatter(x=np.concatenate((v, v[::-1])),
                                 y=np.concatenate((f + sd, (f - sd)[::-1])), fill="toself",
                                 line={"width": 0}, fillcolor=c.format(a=0.15),
                                 showlegend=False, hoverinfo="skip"))
        fig.add_trace(go.Scatter(x=v, y=f, mode="lines+markers", line={"color": c.format(a=1)},
                                 name=f"{variant} (mean spread {np.nanmean(sd):.1f} N)"))
    fig.update_layout(title=title or "coastdown: with vs without pitch correction",
                      xaxis_title="vehicle speed / km/h", yaxis_title="resistive force / N",
                      template="plotly_white")
    return fig


def models_figure(models: Sequence[Mapping[str, Any]],
                  campaign_reference: Mapping[str, Any] | None = None) -> go.Figure:
    """All estimated models and all reference models together (Figures 5.14/5.15)."""
    fig = go.Figure()
    for m in models:
        fig.add_trace(_curve(m, f"{m['method']} {m['case']}"))
    for name, ref in sorted(((campaign_reference or {}).get("road_load") or {}).items()):
        fig.add_trace(_curve(ref, f"reference {name}", dash="dot", width=1.5))
    fig.update_layout(title="road-load models: estimated (solid) and references (dotted)",
                      xaxis_title="vehicle speed / km/h", yaxis_title="resistive force / N",
                      template="plotly_white")
    return fig
