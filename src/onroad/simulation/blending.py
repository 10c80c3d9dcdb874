"""Regenerative braking as the campaign drives it: brake blending and lift-off recuperation.

A battery-electric vehicle does not regenerate every braking force. Two things decide it:

* **Brake blending.** With the brake pedal pressed, the brake controller shares the braking force
  between the motor (regeneration) and the friction brakes: typically everything at moderate
  decelerations, less at high decelerations (stability, the motor's limits) and nothing at
  walking speed. The *regenerated share* ``s(b, v)`` of the braking demand, with ``b`` the
  braking deceleration the brakes and motor together must provide (``-F_trac / (m + m_rot)``,
  m/s^2) and ``v`` the vehicle speed (km/h), is estimated from the campaign: over the braking
  intervals (logged brake signal) of the drives used for the fit, the logged motor torque against
  the motor torque the simulation asks for, as a ratio of regenerated energies per cell of a
  ``(b, v)`` grid (:func:`estimate_blend`).
* **Lift-off recuperation.** Without the brake pedal the motor regenerates at most the drive's
  lift-off recuperation (a driver's switch: off, low, high, ...). It is read from the drive's own
  data as the most negative wheel force the logged motor torque shows without the brake pedal
  (:func:`liftoff_force_n`); a logged recuperation signal would say the same directly.

The simulation (:func:`regen_torque_nm`) regenerates ``s(b, v)`` of the braking torque on braking
intervals (cycles: every interval with a negative traction force, the driver brakes with the
pedal), at most the lift-off recuperation on replayed intervals without the brake pedal, and
within the motor's torque and power limits. Plain numerics.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

DECEL_EDGES_MPS2 = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0)
"""Default cell edges of the braking deceleration, m/s^2."""
SPEED_EDGES_KMH = (0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 30.0, 45.0, 60.0, 80.0, 100.0, 130.0, 160.0,
                   250.0)
"""Default cell edges of the vehicle speed, km/h (finer at low speed, where regeneration fades)."""
BLEND_COLUMNS = ("decel_mps2", "speed_kmh", "logged_torque_nm", "demand_torque_nm",
                 "motor_speed_radps", "dt_s")
"""Columns of the rows :func:`estimate_blend` reads (one row per braking interval)."""
BLEND_TABLE_COLUMNS = ("decel_mps2", "speed_kmh", "regen_share", "n_intervals", "filled",
                       "source")
"""Columns of the published blending table (``cycle_simulation.regen_blending``)."""


class BlendError(ValueError):
    """A blending table or option that cannot be used."""


@dataclass(frozen=True)
class RegenBlend:
    """Regenerated share of the braking demand on a grid of braking deceleration and speed.

    Attributes:
        decel_mps2: grid nodes (cell centres) of the braking deceleration, m/s^2, increasing.
        speed_kmh: grid nodes (cell centres) of the vehicle speed, km/h, increasing.
        share: regenerated share at the nodes, 0..1, shape ``(len(decel), len(speed))``.
        n_intervals: braking intervals behind each node (0 = filled from a neighbour).
        source: where the table comes from (``estimated from N drives``, ...).
    """

    decel_mps2: np.ndarray
    speed_kmh: np.ndarray
    share: np.ndarray
    n_intervals: np.ndarray = field(default=None)  # type: ignore[assignment]
    source: str = "estimated"

    def __post_init__(self) -> None:
        s = np.asarray(self.share, dtype=float)
        if s.shape != (len(self.decel_mps2), len(self.speed_kmh)):
            raise BlendError(f"regen blend: share has shape {s.shape}, expected "
                             f"({len(self.decel_mps2)}, {len(self.speed_kmh)})")
        if not np.all(np.isfinite(s)) or s.min() < 0.0 or s.max() > 1.0:
            raise BlendError("regen blend: every share must be finite and within 0..1")

    def share_at(self, decel_mps2: np.ndarray, speed_kmh: np.ndarray) -> np.ndarray:
        """Regenerated share at braking decelerations (m/s^2) and speeds (km/h), 0..1: bilinear
        between the nodes, the edge value beyond them."""
        b = np.clip(np.asarray(decel_mps2, dtype=float), self.decel_mps2[0], self.decel_mps2[-1])
        v = np.clip(np.asarray(speed_kmh, dtype=float), self.speed_kmh[0], self.speed_kmh[-1])
        return _bilinear(np.asarray(self.decel_mps2, float), np.asarray(self.speed_kmh, float),
                         np.asarray(self.share, float), np.nan_to_num(b), np.nan_to_num(v))

    def to_frame(self) -> pd.DataFrame:
        """The table in long form (:data:`BLEND_TABLE_COLUMNS`)."""
        bb, vv = np.meshgrid(self.decel_mps2, self.speed_kmh, indexing="ij")
        n = (np.zeros_like(bb) if self.n_intervals is None
             else np.asarray(self.n_intervals, dtype=float))
        return pd.DataFrame({
            "decel_mps2": bb.ravel(), "speed_kmh": vv.ravel(),
            "regen_share": np.asarray(self.share, float).ravel(), "n_intervals": n.ravel(),
            "filled": n.ravel() == 0, "source": self.source,
        })

    @classmethod
    def from_frame(cls, table: pd.DataFrame) -> "RegenBlend | None":
        """The inverse of :meth:`to_frame`; None for an empty table."""
        if table is None or len(table) == 0:
            return None
        missing = [c for c in ("decel_mps2", "speed_kmh", "regen_share") if c not in table]
        if missing:
            raise BlendError(f"regen blending table lacks the columns {missing}")
        piv = table.pivot_table(index="decel_mps2", columns="speed_kmh", values="regen_share")
        cnt = table.pivot_table(index="decel_mps2", columns="speed_kmh",
                                values="n_intervals") if "n_intervals" in table else None
        if piv.isna().any().any():
            raise BlendError("regen blending table is not a full grid of decel_mps2 x speed_kmh")
        src = str(table["source"].iloc[0]) if "source" in table else "table"
        return cls(piv.index.to_numpy(float), piv.columns.to_numpy(float), piv.to_numpy(float),
                   None if cnt is None else cnt.to_numpy(float), src)


def _bilinear(x: np.ndarray, y: np.ndarray, z: np.ndarray, xq: np.ndarray,
              yq: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of the grid ``z(x, y)`` at points inside the grid's range."""
    if x.size == 1 and y.size == 1:
        return np.full(xq.shape, float(z[0, 0]))
    i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, max(x.size - 2, 0))
    j = np.clip(np.searchsorted(y, yq, side="right") - 1, 0, max(y.size - 2, 0))
    if x.size == 1:
        wx, i1 = np.zeros_like(xq), i
    else:
        wx, i1 = (xq - x[i]) / (x[i + 1] - x[i]), i + 1
    if y.size == 1:
        wy, j1 = np.zeros_like(yq), j
    else:
        wy, j1 = (yq - y[j]) / (y[j + 1] - y[j]), j + 1
    return ((1 - wx) * (1 - wy) * z[i, j] + wx * (1 - wy) * z[i1, j]
            + (1 - wx) * wy * z[i, j1] + wx * wy * z[i1, j1])


def braking_decel_mps2(traction_force_n: np.ndarray, mass_kg: float,
                       rotating_mass_kg: float) -> np.ndarray:
    """The deceleration the brakes and the motor together provide, m/s^2 (>= 0):
    ``-F_trac / (m + m_rot)`` where the traction force is negative, else 0."""
    f = np.asarray(traction_force_n, dtype=float)
    return np.maximum(-f, 0.0) / (float(mass_kg) + float(rotating_mass_kg))


def estimate_blend(frames: Sequence[pd.DataFrame], options: Mapping[str, Any] | None = None,
                   source: str = "estimated") -> RegenBlend | None:
    """The regenerated share per ``(b, v)`` cell from braking intervals (:data:`BLEND_COLUMNS`).

    Per cell ``s = sum(T_logged w dt) / sum(T_demand w dt)`` over its intervals (the regenerated
    over the demanded braking energy at the motor, so the noise of single samples averages out),
    clipped to 0..1. Cells with fewer than ``min_intervals_per_cell`` intervals are filled
    (their ``n_intervals`` is 0, :func:`_fill_cells`): below a speed column's highest populated
    deceleration from the nearest populated cell; above it as ``above_observed_decel`` says;
    columns without any data from the nearest populated column. None when fewer than
    ``min_intervals`` braking intervals are given.

    ``above_observed_decel`` (above a speed column's hardest braking):

    * ``campaign_force`` (default) keeps that cell's share up to the largest regenerated
      deceleration (``s b``, the motor's braking force per mass) of any cell of the campaign,
      ``s(b) = min(s_max, max(s b) / b)``: the friction brakes take what is beyond the hardest
      regeneration the drives showed at any speed, as a series-blending controller does above
      its threshold, so the estimate claims no regeneration capacity it has not seen; and a
      town column whose drives only braked gently is not taken for the motor's limit (its
      force does not shrink with the speed; the power limit is applied apart, in the simulation).
    * ``row_force`` keeps that cell's share up to the largest regenerated deceleration seen at
      the same deceleration (any speed; beyond the hardest braking seen, that row's force):
      for a controller that hands ever more of a harder braking to the friction brakes.
    * ``constant_force`` keeps the regenerated force of the column's own hardest braking,
      ``s(b) = s_max b_max / b`` (the fill before; each speed on its own).
    * ``constant_share`` keeps the share (the regenerated force grows with the deceleration).

    Options (conf ``replay.blending``): ``decel_edges_mps2``, ``speed_edges_kmh`` (cell edges),
    ``min_intervals_per_cell`` (default 20), ``min_intervals`` (default 200),
    ``above_observed_decel``.
    """
    opts = dict(options or {})
    rows = [f for f in frames if f is not None and len(f)]
    if not rows:
        return None
    data = pd.concat(rows, ignore_index=True)
    data = data[(data["demand_torque_nm"] < 0.0) & np.isfinite(data["logged_torque_nm"])]
    if len(data) < int(opts.get("min_intervals", 200)):
        return None
    b_edges = np.asarray(opts.get("decel_edges_mps2") or DECEL_EDGES_MPS2, dtype=float)
    v_edges = np.asarray(opts.get("speed_edges_kmh") or SPEED_EDGES_KMH, dtype=float)
    if np.any(np.diff(b_edges) <= 0) or np.any(np.diff(v_edges) <= 0):
        raise BlendError("replay.blending: decel_edges_mps2 and speed_edges_kmh must increase")
    bi = np.clip(np.searchsorted(b_edges, data["decel_mps2"], side="right") - 1, 0,
                 b_edges.size - 2)
    vi = np.clip(np.searchsorted(v_edges, data["speed_kmh"], side="right") - 1, 0,
                 v_edges.size - 2)
    w = (data["motor_speed_radps"].abs() * data["dt_s"]).to_numpy(float)
    shape = (b_edges.size - 1, v_edges.size - 1)
    num, den, cnt = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    np.add.at(num, (bi, vi), data["logged_torque_nm"].to_numpy(float) * w)
    np.add.at(den, (bi, vi), data["demand_torque_nm"].to_numpy(float) * w)
    np.add.at(cnt, (bi, vi), 1.0)
    ok = (cnt >= int(opts.get("min_intervals_per_cell", 20))) & (den < 0.0)
    share = np.full(shape, np.nan)
    share[ok] = np.clip(num[ok] / den[ok], 0.0, 1.0)
    centres_b = 0.5 * (b_edges[1:] + b_edges[:-1])
    centres_v = 0.5 * (v_edges[1:] + v_edges[:-1])
    above = str(opts.get("above_observed_decel", "campaign_force"))
    if above not in ABOVE_OBSERVED:
        raise BlendError(f"replay.blending.above_observed_decel must be one of {ABOVE_OBSERVED}, "
                         f"got {above!r} (conf/base/parameters_cycle_simulation.yml)")
    share = _fill_cells(share, centres_b, above)
    n = np.where(ok, cnt, 0.0)
    return RegenBlend(centres_b, centres_v, share, n, source)


ABOVE_OBSERVED = ("campaign_force", "row_force", "constant_force", "constant_share")
"""``replay.blending.above_observed_decel``: the regenerated share at decelerations harder than
any the drives showed at that speed (see :func:`estimate_blend`)."""


def _fill_cells(share: np.ndarray, decel_mps2: np.ndarray, above: str) -> np.ndarray:
    """Empty cells (NaN) of the share grid (rows: deceleration cells centred at ``decel_mps2``,
    m/s^2; columns: speed cells). Per speed column: the nearest populated cell along the
    deceleration axis; above the column's highest populated cell as ``above`` says
    (:data:`ABOVE_OBSERVED`): ``constant_force`` that cell's regenerated force
    (``s_max b_max / b``), ``campaign_force`` that cell's share up to the largest regenerated
    deceleration of any populated cell (``min(s_max, max(s b) / b)``), ``row_force`` the same
    with the largest of the cell's own deceleration row (:func:`_row_force`),
    ``constant_share`` that cell's share. Then columns without any data from the nearest
    populated column."""
    out = share.copy()
    regen_decel = share * decel_mps2[:, None]  # the regenerated deceleration per cell, m/s^2
    cap = float(np.nanmax(regen_decel)) if np.isfinite(regen_decel).any() else 0.0
    row_force = _row_force(regen_decel, cap) if above == "row_force" else None
    for j in range(out.shape[1]):
        col = out[:, j]
        have = np.flatnonzero(np.isfinite(col))
        if have.size:
            idx = have[np.abs(np.arange(col.size)[:, None] - have[None, :]).argmin(axis=1)]
            filled = col[idx]
            top = have[-1]
            if above == "constant_force":
                filled[top + 1:] = col[top] * decel_mps2[top] / decel_mps2[top + 1:]
            elif above == "campaign_force":
                filled[top + 1:] = np.minimum(col[top], cap / decel_mps2[top + 1:])
            elif above == "row_force":
                filled[top + 1:] = np.minimum(col[top], row_force[top + 1:] / decel_mps2[top + 1:])
            out[:, j] = filled
    have = np.flatnonzero(np.isfinite(out[0]))
    if have.size == 0:
        raise BlendError("regen blend: no cell has enough braking intervals")
    for j in range(out.shape[1]):
        if not np.isfinite(out[0, j]):
            out[:, j] = out[:, have[np.abs(have - j).argmin()]]
    return out


def _row_force(regen_decel: np.ndarray, cap: float) -> np.ndarray:
    """Per deceleration row, the regenerated deceleration (m/s^2) the campaign showed there:
    the largest of the row's speed cells with data (at the speeds where neither the fade nor
    the power limit held it back); a row without data takes the hardest row with data below it
    (the force of the hardest braking seen, held beyond it); ``cap`` (the campaign's largest)
    when there is none."""
    row_max = np.full(regen_decel.shape[0], np.nan)
    with_data = np.isfinite(regen_decel).any(axis=1)
    row_max[with_data] = np.nanmax(regen_decel[with_data], axis=1)
    held = pd.Series(row_max).ffill().to_numpy()
    return np.where(np.isfinite(held), held, cap)


def liftoff_force_n(logged_wheel_force_n: np.ndarray, eligible: np.ndarray,
                    options: Mapping[str, Any] | None = None) -> float:
    """A drive's lift-off recuperation force at the wheels, N (>= 0; 0 = recuperation off).

    The motor regenerates at most the lift-off recuperation while the brake pedal is not
    pressed, so the most negative wheel force the logged motor torque shows then is that
    setting. ``logged_wheel_force_n = T_logged * j / r`` per interval; ``eligible``: in gear,
    brake not pressed, moving above ``liftoff_min_speed_kmh`` (where regeneration has not yet
    faded; the caller applies it). Returns ``-quantile(F, liftoff_quantile)`` (default 1 %, robust
    to single spikes), 0 when that is positive, NaN with fewer than ``liftoff_min_intervals``
    (default 50) eligible intervals.
    """
    opts = dict(options or {})
    f = np.asarray(logged_wheel_force_n, dtype=float)[np.asarray(eligible, dtype=bool)]
    f = f[np.isfinite(f)]
    if f.size < int(opts.get("liftoff_min_intervals", 50)):
        return float("nan")
    return float(max(0.0, -np.quantile(f, float(opts.get("liftoff_quantile", 0.01)))))


def recuperation_label(force_n: float, off_below_n: float) -> str:
    """``off`` (force below ``off_below_n``), ``on`` or ``unknown`` (NaN)."""
    if not np.isfinite(force_n):
        return "unknown"
    return "off" if force_n < off_below_n else "on"


def regen_torque_nm(
    torque_nm: np.ndarray,
    omega_radps: np.ndarray,
    speed_kmh: np.ndarray,
    decel_mps2: np.ndarray,
    braking: np.ndarray,
    *,
    max_torque_nm: float,
    max_power_w: float,
    min_speed_kmh: float,
    blend: RegenBlend | None,
    liftoff_cap_nm: np.ndarray | None = None,
) -> np.ndarray:
    """Regenerative motor torque per interval, N m (<= 0), where the motor torque is negative.

    With a ``blend``: on braking intervals ``s(b, v) * T`` (the blend holds the low-speed fade,
    so ``min_speed_kmh`` is not applied); elsewhere (replay, brake pedal not pressed) all of
    ``T`` but at most ``liftoff_cap_nm`` in magnitude (the drive's lift-off recuperation at the
    motor; None = no cap). Without a blend: all of ``T`` above ``min_speed_kmh`` (the former
    rule). Then limited by ``max_torque_nm`` and ``max_power_w / omega``.
    """
    t = np.minimum(np.asarray(torque_nm, dtype=float), 0.0)
    v = np.asarray(speed_kmh, dtype=float)
    brk = np.asarray(braking, dtype=bool)
    if blend is not None:
        demand = np.where(brk, t * blend.share_at(decel_mps2, v), t)
        if liftoff_cap_nm is not None:
            cap = np.asarray(liftoff_cap_nm, dtype=float)
            demand = np.where(~brk & np.isfinite(cap), np.maximum(demand, -np.abs(cap)), demand)
    else:
        demand = np.where(v >= min_speed_kmh, t, 0.0)
    omega = np.asarray(omega_radps, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_pow = np.where(omega > 0, -max_power_w / omega, -np.inf)
    return np.where(t < 0.0, np.maximum(np.maximum(demand, -max_torque_nm), t_pow), 0.0)
