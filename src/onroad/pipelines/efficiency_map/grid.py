"""The high-fidelity grid stage of the efficiency-map chain (seed Table 3.6 ids 8-9)."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.fitting.surface import cell_estimates
from onroad.physics.units import rpm_to_radps
from onroad.pipelines.efficiency_map.positions import PLANE_COLUMNS
from onroad.pipelines.efficiency_map.state import (
    MAP_COLUMNS,
    EfficiencyMapError,
    MapState,
    NoSamplesError,
    require,
)

logger = logging.getLogger(__name__)

NODE_ESTIMATES = ("loss", "plane", "mean")


def efficiency_from_loss(speed_rpm: np.ndarray, torque_nm: np.ndarray, loss_w: np.ndarray,
                         direction: str) -> np.ndarray:
    """Efficiency (eq. 2.13) at an operating point from its loss power ``loss_w`` (W): motoring
    ``M / (M + L)``, regenerating ``(|M| - L) / |M|`` with ``M = T*w`` (W). NaN where ``M = 0``;
    may be <= 0 at a regen point whose loss exceeds the mechanical power."""
    m = np.abs(np.asarray(torque_nm, dtype=float) * rpm_to_radps(speed_rpm))
    loss = np.asarray(loss_w, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        eta = m / (m + loss) if direction == "motoring" else (m - loss) / m
    return np.where(m > 0, eta, np.nan)


def _axis(values: np.ndarray, step: float, bounds: Any, name: str) -> np.ndarray:
    if not step > 0:
        raise EfficiencyMapError(
            f"efficiency_map.build_high_fidelity_grid.{name}: step must be > 0"
        )
    if bounds is None:
        lo, hi = np.floor(values.min() / step) * step, np.ceil(values.max() / step) * step
    else:
        lo, hi = float(bounds[0]), float(bounds[1])
        if hi <= lo:
            raise EfficiencyMapError(
                f"efficiency_map.build_high_fidelity_grid.{name}: range {bounds} is empty"
            )
    return lo + step * np.arange(int(np.floor((hi - lo) / step + 1e-9)) + 1)


def efficiency_standard_error(speed_rpm: np.ndarray, torque_nm: np.ndarray, loss_node_w: np.ndarray,
                              group: np.ndarray, dx: np.ndarray, dy: np.ndarray,
                              loss_w: np.ndarray, weights: np.ndarray, n_cells: int,
                              direction: str, leverage: np.ndarray | float = 0.0) -> np.ndarray:
    """Standard error of each node's efficiency (fraction) from the spread of its samples'
    loss power: ``se_L = sd_L * sqrt((1 + leverage) / n_eff)`` with the tent weights' effective
    sample count ``n_eff = (sum w)^2 / sum w^2`` and the plane's leverage at the node
    (:func:`~onroad.fitting.surface.cell_estimates`), times ``|d eta / d L|`` at the node
    (motoring ``M / (M + L)^2``, regenerating ``1 / |M|``). Infinite where nothing is known.
    The samples are taken as independent (10 Hz sensor noise); errors that persist along a
    trajectory are not in it."""
    keep = (group >= 0) & (weights > 0)
    g, w = group[keep], weights[keep]
    _, _, sd = cell_estimates(group, dx, dy, loss_w, n_cells, method="mean", weights=weights)
    sw = np.bincount(g, weights=w, minlength=n_cells)
    sw2 = np.bincount(g, weights=w * w, minlength=n_cells)
    with np.errstate(invalid="ignore", divide="ignore"):
        n_eff = sw * sw / sw2
        m = np.abs(np.asarray(torque_nm, dtype=float) * rpm_to_radps(speed_rpm))
        slope = m / (m + loss_node_w) ** 2 if direction == "motoring" else 1.0 / m
        se = np.abs(slope) * sd * np.sqrt((1.0 + leverage) / n_eff)
    return np.where(np.isfinite(se), se, np.inf)


@dataclass(frozen=True)
class _Neighbourhood:
    """Every sample four times, once for each grid node of its cell (flattened node index).

    ``group``: node index ``i * n_torque + j`` (-1 off the grid); ``dx``, ``dy``: sample minus
    node in grid steps (-1..1); ``weight``: the bilinear tent ``(1 - |dx|)(1 - |dy|)``.
    """

    group: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    weight: np.ndarray
    n_cells: int

    def tiled(self, samples: pd.DataFrame, column: str) -> np.ndarray:
        """``samples[column]`` repeated once per neighbour node (aligned with ``group``)."""
        return np.tile(samples[column].to_numpy(dtype=float), 4)


def _node_axes(speed_rpm: np.ndarray, torque_nm: np.ndarray,
               params: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The speed (1/min) and torque (N m) axes of the grid nodes."""
    ds, dt = float(params["speed_step_rpm"]), float(params["torque_step_nm"])
    sa = _axis(speed_rpm, ds, params.get("speed_range_rpm"), "speed_range_rpm")
    ta = _axis(torque_nm, dt, params.get("torque_range_nm"), "torque_range_nm")
    return sa, ta


def _neighbourhood(speed_rpm: np.ndarray, torque_nm: np.ndarray, speed_axis_rpm: np.ndarray,
                   torque_axis_nm: np.ndarray, params: dict[str, Any]) -> _Neighbourhood:
    """Assign every sample to the four nodes around it, with its tent weight for each."""
    sa, ta = speed_axis_rpm, torque_axis_nm
    ds, dt = float(params["speed_step_rpm"]), float(params["torque_step_nm"])
    fi, fj = (speed_rpm - sa[0]) / ds, (torque_nm - ta[0]) / dt
    i0, j0 = np.floor(fi).astype(np.int64), np.floor(fj).astype(np.int64)
    groups, dxs, dys, ws = [], [], [], []
    for di in (0, 1):
        for dj in (0, 1):
            i, j = i0 + di, j0 + dj
            dx, dy = fi - i, fj - j  # sample minus node, in steps (-1..1)
            inside = (i >= 0) & (i < sa.size) & (j >= 0) & (j < ta.size)
            groups.append(np.where(inside, i * ta.size + j, -1))
            dxs.append(dx)
            dys.append(dy)
            ws.append((1.0 - np.abs(dx)) * (1.0 - np.abs(dy)))
    group, dx, dy, w = (np.concatenate(v) for v in (groups, dxs, dys, ws))
    return _Neighbourhood(group, dx, dy, w, sa.size * ta.size)


def _plane_settings(params: dict[str, Any]) -> tuple[float, str]:
    """``(plane_min_spread_steps, node_estimate)``, validated."""
    min_spread = float(params["plane_min_spread_steps"])
    if not min_spread >= 0:
        raise EfficiencyMapError(
            "efficiency_map.build_high_fidelity_grid.plane_min_spread_steps must be >= 0 "
            f"(grid steps), got {params['plane_min_spread_steps']!r}"
        )
    method = params.get("node_estimate", "plane")
    if method not in NODE_ESTIMATES:
        raise EfficiencyMapError(
            f"efficiency_map.build_high_fidelity_grid.node_estimate must be one of "
            f"{NODE_ESTIMATES}, got {method!r}")
    return min_spread, method


def _node_efficiency(state: MapState, nb: _Neighbourhood, eta_s: np.ndarray, speed_rpm: np.ndarray,
                     torque_nm: np.ndarray, min_spread: float,
                     method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(efficiency, n_samples, standard error)`` at every node (flattened ``speed_rpm`` x
    ``torque_nm``): from the loss power's plane (``loss``; W, converted with eq. 2.13) or the
    smoothed efficiencies ``eta_s`` (``plane`` / ``mean``; standard error 0)."""
    s = state.samples
    if method == "loss":
        col = "loss_smoothed" if "loss_smoothed" in s else "loss_power_w"
        loss = nb.tiled(s, col)
        loss_node, n, _, leverage = cell_estimates(nb.group, nb.dx, nb.dy, loss, nb.n_cells,
                                                   method="plane", weights=nb.weight,
                                                   min_spread=min_spread, with_leverage=True)
        est = efficiency_from_loss(speed_rpm, torque_nm, loss_node, state.direction)
        se = efficiency_standard_error(speed_rpm, torque_nm, loss_node, nb.group, nb.dx, nb.dy,
                                       nb.tiled(s, "loss_power_w"), nb.weight,
                                       nb.n_cells, state.direction, leverage)
    else:
        est, n, _ = cell_estimates(nb.group, nb.dx, nb.dy, eta_s, nb.n_cells, method=method,
                                   weights=nb.weight, min_spread=min_spread)
        se = np.zeros(nb.n_cells)
    return est, n, se


def _enclosed(nb: _Neighbourhood) -> np.ndarray:
    """Per node: it lies inside its samples' range (+- half a step) in both axes."""
    used = (nb.group >= 0) & (nb.weight > 0)
    lo_x, hi_x, lo_y, hi_y = (np.full(nb.n_cells, v) for v in (np.inf, -np.inf, np.inf, -np.inf))
    np.minimum.at(lo_x, nb.group[used], nb.dx[used])
    np.maximum.at(hi_x, nb.group[used], nb.dx[used])
    np.minimum.at(lo_y, nb.group[used], nb.dy[used])
    np.maximum.at(hi_y, nb.group[used], nb.dy[used])
    return (lo_x <= 0.5) & (hi_x >= -0.5) & (lo_y <= 0.5) & (hi_y >= -0.5)


def _covered(nb: _Neighbourhood, est: np.ndarray, n: np.ndarray, se: np.ndarray,
             params: dict[str, Any]) -> np.ndarray:
    """Per node: enough samples, enclosed by them, a positive estimate, small enough error."""
    # a non-positive estimate is not a physical efficiency (possible with eta_min = 0): not covered
    covered = (n >= int(params["min_samples_per_cell"])) & _enclosed(nb) & np.isfinite(est) & (
        est > 0)
    max_se = params.get("max_efficiency_se")
    if max_se is not None:
        covered &= se <= float(max_se)
    return covered


def _grid_table(state: MapState, params: dict[str, Any], node_speed_rpm: np.ndarray,
                node_torque_nm: np.ndarray, est: np.ndarray, n: np.ndarray, spread: np.ndarray,
                covered: np.ndarray) -> pd.DataFrame:
    """The covered nodes as the map table (:data:`MAP_COLUMNS`); raises when there is none."""
    s = state.samples
    grid = pd.DataFrame(
        {
            "motor_speed_rpm": node_speed_rpm[covered],
            "motor_torque_nm": node_torque_nm[covered],
            "efficiency": np.clip(est[covered], 0.0, 1.0),
            "n_samples": n[covered],
            "std": spread[covered],
        },
        columns=list(MAP_COLUMNS),
    )
    if grid.empty:
        raise NoSamplesError(
            f"case {state.case}: no grid node has >= {params['min_samples_per_cell']} samples "
            f"within one step ({len(s)} samples); lower min_samples_per_cell or widen "
            "speed_step_rpm/torque_step_nm"
        )
    logger.info(
        "efficiency_map %s: %d samples -> %d covered nodes (%.0f x %.0f 1/min, %.0f x %.0f N m)",
        state.case, len(s), len(grid), grid.motor_speed_rpm.min(), grid.motor_speed_rpm.max(),
        grid.motor_torque_nm.min(), grid.motor_torque_nm.max(),
    )
    return grid


def build_high_fidelity_grid(state: MapState, params: dict[str, Any]) -> MapState:
    """High-fidelity grid over the covered range only (seed Table 3.6 ids 8-9).

    Nodes every ``speed_step_rpm`` (1/min) x ``torque_step_nm`` (N m) over ``speed_range_rpm``
    / ``torque_range_nm`` (``null``: the data's range). Each node is estimated from the samples
    of the four grid cells around it (within one step in each axis), weighted with the bilinear
    tent ``(1 - |dx|)(1 - |dy|)``: ``node_estimate: plane`` fits a weighted least-squares plane
    through their smoothed efficiencies and takes its value at the node (unbiased on a locally
    linear surface whatever the samples' centroid); ``mean`` the weighted mean. The plane takes
    a slope only along principal directions in which the samples spread by at least
    ``plane_min_spread_steps`` (weighted standard deviation, in grid steps): driving data
    reaches a node as one or a few trajectories (e.g. a deceleration at constant regen torque),
    i.e. samples on a line, whose slope *across* the line is noise; extrapolated to a node off
    the line it gave errors of 10 percentage points where the efficiency is steep (low torque).
    Across such a line the estimate is the line's value at the node's projection. A node is
    *covered* when at least ``min_samples_per_cell`` samples lie within one step and the node
    lies inside their range widened by half a step in each axis (no extrapolation beyond the
    data). ``n_samples``: samples within one step; ``std``: tent-weighted spread of the
    unsmoothed momentary efficiency there.

    Steps: :func:`_node_axes` -> :func:`_neighbourhood` (each sample's four nodes and tent
    weights) -> :func:`_plane_settings` -> :func:`_node_efficiency` -> spread of the momentary
    efficiency -> :func:`_covered` -> :func:`_grid_table`.
    """
    require(params, ("speed_step_rpm", "torque_step_nm", "min_samples_per_cell",
                     "plane_min_spread_steps"), "build_high_fidelity_grid")
    s = state.samples
    # the samples' places in the plane (normalise_operating_points; logged where not set)
    speed, torque = (s[PLANE_COLUMNS[c]] if PLANE_COLUMNS[c] in s else s[c]
                     for c in ("motor_speed_rpm", "motor_torque_nm"))
    speed, torque = speed.to_numpy(dtype=float), torque.to_numpy(dtype=float)
    sa, ta = _node_axes(speed, torque, params)
    nb = _neighbourhood(speed, torque, sa, ta, params)
    eta_s = nb.tiled(s, "efficiency_smoothed")
    min_spread, method = _plane_settings(params)
    gs, gt = (a.ravel() for a in np.meshgrid(sa, ta, indexing="ij"))
    est, n, se = _node_efficiency(state, nb, eta_s, gs, gt, min_spread, method)
    _, _, spread = cell_estimates(nb.group, nb.dx, nb.dy, nb.tiled(s, "efficiency"), nb.n_cells,
                                  method="mean", weights=nb.weight)
    covered = _covered(nb, est, n, se, params)
    grid = _grid_table(state, params, gs, gt, est, n, spread, covered)
    return state.evolve("build_high_fidelity_grid", grid=grid)
