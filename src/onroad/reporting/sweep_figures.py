"""Plotly figures of a parameter sweep (seed chapter 4).

* :func:`anova_figure` — share of the loss variance per factor with F and p (Figures 4.1, 4.6,
  4.10, 4.17);
* :func:`boxplot_figure` — loss per level of every factor, median and IQR (Figures 4.2-4.9),
  drawn from precomputed quartiles so the HTML stays small for 300k configurations;
* :func:`pair_heatmap_figure` — mean loss over two factors' levels (Figures 4.4, 4.11);
* :func:`sobol_figure` — first-order and total Sobol indices.

Pure builders: tables in, ``plotly.graph_objects.Figure`` out; the catalog saves them as HTML.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import plotly.graph_objects as go
from plotly.subplots import make_subplots


def anova_figure(anova: pd.DataFrame, title: str, loss_name: str = "loss", alpha: float = 0.05) -> go.Figure:
    """Horizontal bars of each factor's share of the total sum of squares, coloured by p."""
    fac = anova[anova["factor"] != "Residual"].iloc[::-1]
    colours = ["#1f77b4" if p < alpha else "#bbbbbb" for p in fac["p_value"].fillna(1.0)]
    text = [f"F={F:.4g}, p={p:.2g}" for F, p in zip(fac["F"], fac["p_value"])]
    fig = make_subplots(rows=1, cols=2, column_widths=[0.45, 0.55], specs=[[{"type": "bar"}, {"type": "table"}]])
    fig.add_trace(
        go.Bar(x=fac["share"], y=fac["factor"], orientation="h", marker_color=colours, text=text,
               hovertemplate="%{y}<br>share of variance %{x:.3f}<br>%{text}<extra></extra>"),
        row=1, col=1,
    )
    fig.add_trace(
        go.Table(
            header={"values": ["factor", "sum_sq", "df", "F", "p_value", "share"]},
            cells={"values": [anova["factor"], anova["sum_sq"].map("{:.4g}".format), anova["df"].map("{:.0f}".format),
                              anova["F"].map(lambda v: "" if pd.isna(v) else f"{v:.4g}"),
                              anova["p_value"].map(lambda v: "" if pd.isna(v) else f"{v:.2g}"),
                              anova["share"].map("{:.3f}".format)]},
        ),
        row=1, col=2,
    )
    fig.update_xaxes(title_text=f"share of the {loss_name} variance (type II SS / total SS)", row=1, col=1)
    fig.update_layout(title=f"{title}: ANOVA of the {loss_name} (grey: p >= {alpha})", showlegend=False,
                      height=max(350, 60 * len(fac) + 150))
    return fig


def boxplot_figure(level_stats: pd.DataFrame, title: str, loss_name: str = "loss") -> go.Figure:
    """One panel per factor: a box per level (median, quartiles, Tukey whiskers, mean)."""
    factors = list(dict.fromkeys(level_stats["factor"]))
    ncols = 2 if len(factors) > 1 else 1
    nrows = max(math.ceil(len(factors) / ncols), 1)
    fig = make_subplots(rows=nrows, cols=ncols, subplot_titles=factors, vertical_spacing=0.35 / max(nrows, 1))
    for k, f in enumerate(factors):
        s = level_stats[(level_stats["factor"] == f) & (level_stats["n"] > 0)]
        r, c = k // ncols + 1, k % ncols + 1
        fig.add_trace(
            go.Box(
                x=s["level"].astype(str), q1=s["q1"], median=s["median"], q3=s["q3"], lowerfence=s["whisker_low"],
                upperfence=s["whisker_high"], mean=s["mean"], name=f, marker_color="#1f77b4", showlegend=False,
                hovertext=[f"n={n}, IQR={i:.4g}" for n, i in zip(s["n"], s["iqr"])],
            ),
            row=r, col=c,
        )
        fig.update_yaxes(title_text=loss_name, row=r, col=c)
    fig.update_layout(title=f"{title}: {loss_name} per factor level (median, IQR)", height=320 * nrows + 120)
    return fig


def pair_heatmap_figure(pairs: pd.DataFrame, title: str, loss_name: str = "loss",
                        order: dict[str, list[str]] | None = None) -> go.Figure:
    """One heatmap of the mean loss per pair of factors."""
    keys = list(dict.fromkeys(zip(pairs["factor_a"], pairs["factor_b"])))
    ncols = min(3, max(len(keys), 1))
    nrows = max(math.ceil(len(keys) / ncols), 1)
    fig = make_subplots(rows=nrows, cols=ncols, subplot_titles=[f"{a} × {b}" for a, b in keys],
                        horizontal_spacing=0.12, vertical_spacing=0.4 / max(nrows, 1))
    zmin = float(pairs["mean_loss"].min()) if len(pairs) else 0.0
    zmax = float(pairs["mean_loss"].max()) if len(pairs) else 1.0
    for k, (a, b) in enumerate(keys):
        s = pairs[(pairs["factor_a"] == a) & (pairs["factor_b"] == b)]
        m = s.pivot(index="level_b", columns="level_a", values="mean_loss")
        if order:
            m = m.reindex(index=[x for x in order.get(b, m.index) if x in m.index],
                          columns=[x for x in order.get(a, m.columns) if x in m.columns])
        fig.add_trace(
            go.Heatmap(z=m.to_numpy(), x=[str(x) for x in m.columns], y=[str(y) for y in m.index], zmin=zmin, zmax=zmax,
                       coloraxis="coloraxis"),
            row=k // ncols + 1, col=k % ncols + 1,
        )
    fig.update_layout(title=f"{title}: mean {loss_name} over factor pairs", coloraxis={"colorscale": "Viridis",
                      "colorbar": {"title": f"mean {loss_name}"}}, height=330 * nrows + 120)
    return fig


def sobol_figure(sobol: pd.DataFrame, title: str) -> go.Figure:
    """Grouped bars of first-order and total Sobol indices per factor."""
    fig = go.Figure()
    fig.add_trace(go.Bar(x=sobol["factor"], y=sobol["first_order"], name="first order S_i"))
    fig.add_trace(go.Bar(x=sobol["factor"], y=sobol["total"], name="total S_Ti"))
    note = "" if bool(np.all(sobol["complete"])) else " (grid incomplete: estimates)"
    fig.update_layout(title=f"{title}: variance-based Sobol indices{note}", barmode="group",
                      yaxis={"title": "share of the loss variance", "range": [0, 1.05]})
    return fig
