"""A physical loss-power model of a drivetrain map, fitted to its covered cells, for the
operating points outside them.

A driving-data map covers only the cells the campaign drove long enough; urban cycles run
where it often does not: low motor speed with low torque (gear 1 crawling), light regeneration.
Carrying the nearest covered node's efficiency (or its loss power) there is not physical: the
loss of an electric drive is a smooth sum of terms in the motor speed ``w`` (rad/s) and the
torque magnitude ``|T|`` (N m),

    P_loss = c0                 standby of inverter and control               (term ``const``)
           + c_w   * w          hysteresis iron loss, bearing friction          (``w``)
           + c_ww  * w^2        eddy-current iron loss                          (``ww``)
           + c_www * w^3        windage                                          (``www``)
           + c_t   * |T|        inverter conduction / switching (current ~ |T|) (``t``)
           + c_tt  * T^2        copper loss (I^2 R, current ~ |T|)              (``tt``)
           + c_tw  * |T| * w    torque-dependent iron loss (flux with load)     (``tw``)

with every coefficient >= 0 (each is a loss), fitted by non-negative least squares to the loss
power of the covered nodes, ``L = |T w| (1/eta - 1)`` motoring and ``|T w| (1 - eta)``
regenerating. Which terms, how the nodes are weighted and whether the motoring and regenerating
nodes of a gear are fitted together are settings (``simulation.outside_map_loss_model``).

Holes *inside* the covered nodes' hull (``hole_fill: model``): the model plus its residual
interpolated linearly from the covered nodes around the hole (the model carries the curvature
of the loss, copper ~ T^2, which a linear fill of the loss between distant nodes overstates;
the residual keeps the covered nodes exact). Outside the covered cells the simulation uses
``P_loss(w, T)`` of the model, plus (``residual: nearest``) the model's residual at the
nearest covered node (continuous at the coverage edge, but it carries one noisy node's error)
or not (``none``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.interpolate import LinearNDInterpolator
from scipy.optimize import nnls
from scipy.spatial import QhullError

from onroad.physics.efficiency_lookup import EfficiencyLookup
from onroad.physics.units import rpm_to_radps

TERMS = ("const", "w", "ww", "www", "t", "tt", "tw")
"""Basis terms of the loss model (module doc)."""
WEIGHTINGS = ("relative", "uniform")
POOLS = ("gear", "direction")
RESIDUALS = ("nearest", "none")
HOLE_FILLS = ("model", "linear")

DEFAULTS: dict[str, Any] = {
    "terms": list(TERMS), "pool": "gear", "weighting": "relative", "relative_floor_w": 100.0,
    "residual": "none", "hole_fill": "model", "min_nodes": 12,
}
"""Settings when the conf block leaves a key out (the conf documents each)."""


class LossModelError(ValueError):
    """Bad loss-model settings (unknown term, weighting, pool or residual)."""


def loss_basis(terms: Sequence[str], omega: np.ndarray, torque_abs: np.ndarray) -> np.ndarray:
    """The loss model's regressors (:data:`TERMS`) at motor speeds ``omega`` and torque
    magnitudes ``torque_abs``, one column per term (in the units the arguments come in)."""
    cols = {
        "const": np.ones_like(omega), "w": omega, "ww": omega ** 2, "www": omega ** 3,
        "t": torque_abs, "tt": torque_abs ** 2, "tw": torque_abs * omega,
    }
    return np.column_stack([cols[t] for t in terms])


def node_loss_w(lookup: EfficiencyLookup) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Speed (1/min), torque (N m, signed), loss power (W) and samples (NaN if unknown) of
    the covered nodes of a map."""
    s, t = np.meshgrid(lookup.speed_axis_rpm, lookup.torque_axis_nm, indexing="ij")
    cov = lookup.covered
    eta = lookup.efficiency_grid[cov]
    m = np.abs(s[cov] * rpm_to_radps(1.0) * t[cov])
    loss = m * (1.0 - eta) if lookup.direction == "regen" else m * (1.0 / eta - 1.0)
    return s[cov], t[cov], loss, lookup.n_samples_grid[cov]


@dataclass(frozen=True)
class LossModel:
    """Fitted loss power ``P_loss(w, |T|) = sum_k c_k * basis_k`` (module doc).

    Attributes:
        terms: basis term names (:data:`TERMS`).
        coefficients: one per term, >= 0, in W per the term's unit (rad/s, N m).
        n_nodes: covered nodes it was fitted to.
        rms_relative: weighted RMS of the relative residual on those nodes (0.05 = 5 %).
        source: what it was fitted on (e.g. ``gear 1 motoring+regen``).
    """

    terms: tuple[str, ...]
    coefficients: tuple[float, ...]
    n_nodes: int
    rms_relative: float
    source: str = ""

    def loss_power_w(self, motor_speed_rpm: np.ndarray, motor_torque_nm: np.ndarray) -> np.ndarray:
        """Model loss power, W, at the operating points (torque sign ignored)."""
        w = rpm_to_radps(np.abs(np.asarray(motor_speed_rpm, dtype=float)))
        tq = np.abs(np.asarray(motor_torque_nm, dtype=float))
        w, tq = np.broadcast_arrays(w, tq)
        return loss_basis(self.terms, w.ravel(), tq.ravel()) @ np.asarray(self.coefficients)


def settings(block: Mapping[str, Any] | None) -> dict[str, Any]:
    """The loss-model settings with defaults filled in, validated."""
    out = {**DEFAULTS, **dict(block or {})}
    bad = [t for t in out["terms"] if t not in TERMS]
    if bad or not out["terms"]:
        raise LossModelError(f"outside_map_loss_model.terms: unknown {bad}; choose from {TERMS}")
    for key, allowed in (("weighting", WEIGHTINGS), ("pool", POOLS), ("residual", RESIDUALS),
                         ("hole_fill", HOLE_FILLS)):
        if out[key] not in allowed:
            raise LossModelError(f"outside_map_loss_model.{key} must be one of {allowed}, "
                                 f"got {out[key]!r}")
    return out


def fit_loss_model(lookups: Sequence[EfficiencyLookup], block: Mapping[str, Any] | None = None,
                   source: str = "") -> LossModel | None:
    """Fit the loss model to the covered nodes of ``lookups`` (one map, or a gear's motoring
    and regen maps pooled). ``weighting: relative`` divides each node's residual by its loss
    plus ``relative_floor_w`` (W), so the small losses of the low-load nodes, which the
    extrapolation serves, count as much as the kW of full load; ``uniform`` does not. Returns
    None with fewer than ``min_nodes`` usable nodes (the caller falls back)."""
    cfg = settings(block)
    parts = [node_loss_w(lk) for lk in lookups if lk is not None and lk.covered.any()]
    if not parts:
        return None
    s, t, loss, _ = (np.concatenate(p) for p in zip(*parts))
    ok = np.isfinite(loss) & (np.abs(t) > 0) & (s > 0)
    s, t, loss = s[ok], t[ok], loss[ok]
    if s.size < max(int(cfg["min_nodes"]), len(cfg["terms"]) + 1):
        return None
    terms = tuple(cfg["terms"])
    a = loss_basis(terms, rpm_to_radps(s), np.abs(t))
    w = (1.0 / (np.abs(loss) + float(cfg["relative_floor_w"]))
         if cfg["weighting"] == "relative" else np.ones_like(loss))
    scale = np.abs(a).max(axis=0)
    scale[scale == 0] = 1.0
    coef, _ = nnls((a / scale) * w[:, None], loss * w)
    coef = coef / scale
    rel = (a @ coef - loss) / (np.abs(loss) + float(cfg["relative_floor_w"]))
    return LossModel(terms, tuple(float(c) for c in coef), int(s.size),
                     float(np.sqrt(np.mean(rel ** 2))), source)


def fit_gear_models(motoring: Sequence[EfficiencyLookup],
                    regen: Sequence[EfficiencyLookup | None],
                    block: Mapping[str, Any] | None = None
                    ) -> tuple[tuple[LossModel | None, ...], tuple[LossModel | None, ...]]:
    """Loss models per gear for the motoring and the regen maps: one model per gear fitted to
    both directions' nodes (``pool: gear``: the motor + inverter loss at (|T|, w) is taken as
    the same motoring and regenerating, the power calibration's assumption) or one per map
    (``pool: direction``)."""
    cfg = settings(block)
    mot, reg = [], []
    for g, m in enumerate(motoring):
        r = regen[g] if g < len(regen) else None
        if cfg["pool"] == "gear":
            model = fit_loss_model([m, r], cfg, f"gear {g + 1} motoring+regen")
            mot.append(model)
            reg.append(model if r is not None else None)
        else:
            mot.append(fit_loss_model([m], cfg, f"gear {g + 1} motoring"))
            reg.append(fit_loss_model([r], cfg, f"gear {g + 1} regen") if r is not None else None)
    return tuple(mot), tuple(reg)


def with_model_holes(lookup: EfficiencyLookup, model: LossModel | None) -> EfficiencyLookup:
    """The lookup with the holes inside its covered hull filled as ``model + residual``, the
    residual ``L_node - model`` interpolated linearly (normalised plane, as the lookup's own
    fill) from the covered nodes; covered nodes and nodes beyond the hull are unchanged. Without
    a model, or without a hull, the lookup as it is."""
    cov = lookup.covered
    if model is None or cov.all() or cov.sum() < 3:
        return lookup
    s, t = np.meshgrid(lookup.speed_axis_rpm, lookup.torque_axis_nm, indexing="ij")
    base = lookup.loss_grid_w
    hole = ~cov & np.isfinite(base)
    if not hole.any():
        return lookup
    span_s, span_t = lookup._spans()
    resid = base[cov] - model.loss_power_w(s[cov], t[cov])
    pts = np.column_stack((s[cov] / span_s, t[cov] / span_t))
    try:
        r = LinearNDInterpolator(pts, resid)(s[hole] / span_s, t[hole] / span_t)
    except (QhullError, ValueError):
        return lookup
    grid = base.copy()
    grid[hole] = np.maximum(model.loss_power_w(s[hole], t[hole]) + np.nan_to_num(r), 0.0)
    return replace(lookup, loss_grid_w=grid)
