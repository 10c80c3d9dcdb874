"""Power calibration of the efficiency map: the scale between the logged mechanical power and
the battery's, and the time lags of the logged torque and motor speed, from the data.

Why. The map relates the battery power to ``T*w`` of the *logged* torque and motor speed. The
CAN torque is the motor control's estimate (a gain error of a few per cent is normal); a motor
speed derived from the vehicle speed carries the wheel-speed bias (nominal vs true rolling
radius). Both enter the efficiency one to one (eq. 2.13: ``eta = T*w / P``): a gain error of
2 % moves every motoring cell by ~1.8 percentage points. And the torque, speed and current
messages come with different latencies: during an acceleration the logged ``T*w`` lags the
battery power by ``lag * d(T*w)/dt``, a loss of several hundred W that is not there.

How (assumption: the motor + inverter loss at an operating point ``(|T|, w)`` is the same when
motoring and when regenerating; nothing is assumed about its form). With ``k`` the ratio of the
logged to the true mechanical power::

    P_el = U*I - P_aux = T_log*w_log / k + L(|T|, w)        (both directions)

so the *odd* part of ``P_el`` in the torque is the mechanical power: a motoring and a
regenerating sample at the same ``(|T|, w)`` differ by ``2*T_log*w_log / k`` whatever the loss.
:func:`fit_power_calibration` fits ``P_el`` by least squares with a free loss surface in every
cell of the ``(w, |T|)`` plane (``1, u, v, uv, u^2`` in the cell's normalised coordinates,
shared by both directions) plus ``a*(T*w + d*T*dw/dt) + b*d(T*w)/dt``: ``k = 1/a`` and the
torque's lag behind the battery signals is ``b/a`` (first-order Taylor term); the speed lags the
torque by ``d`` (:mod:`.timing`: 0 for a logged motor speed, from the vehicle dynamics for one
derived from the vehicle speed). Cells with one direction only inform the lag. Iterated with the
worst residuals (beyond ``outlier_mad`` robust standard deviations: transients) left out.

When fewer than ``min_shared_cells`` cells are driven both ways (everyday driving without a
cruise or a test drive: regeneration at other torques than driving), ``fallback: loss_model``
replaces the free per-cell surfaces by one smooth loss model per gear, shared by both
directions: ``L = c0 + c1 w + c2 w^2 + c3 w^3 + c4 |T| + c5 T^2 + c6 |T| w`` (standby, iron,
friction and windage, conduction, copper, load-dependent iron; the terms of the simulation's
outside-map loss model). The assumption is stronger (the loss has that form), so the note says
which surface carried the scale; on the sample campaigns both surfaces give the same scale
within 0.11 % (seven campaigns).

:func:`apply_power_calibration` advances torque and speed by their lags within each drive
(linear interpolation) and divides the torque by ``k``: the map's torque axis is then the motor
shaft torque the logged torque stands for. A speed-scale part of ``k`` (a derived motor speed)
cannot be told from a torque gain and is put on the torque axis too (the speed axis stays as
logged): the efficiency is right either way, the torque coordinate then differs from the true
one by the speed bias (~1 %).

A current-sensor gain cancels in ``eta`` (``k`` absorbs it); offsets (torque, current) are even
in the torque and stay in the loss. Plain numerics: no Kedro.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.units import rpm_to_radps
from onroad.simulation.loss_model import TERMS, loss_basis
from onroad.pipelines.efficiency_map.selection import near_shift, rate_per_s
from onroad.pipelines.efficiency_map.state import EfficiencyMapError
from onroad.pipelines.efficiency_map.timing import (
    speed_is_derived,
    speed_lag_behind_torque_s,
    within_cells,
)

METHODS = ("estimate", "fixed", "none")
FALLBACKS = ("loss_model", "none")
"""``fallback`` with too few cells driven both ways: one smooth loss model per gear, or none."""
SAMPLE_COLUMNS = ("gear", "torque_nm", "speed_rpm", "mech_w", "torque_rate_w", "speed_rate_w",
                  "electrical_w")
DEFAULTS: dict[str, Any] = {
    "method": "estimate", "cell_speed_rpm": 500.0, "cell_torque_nm": 10.0,
    "min_abs_torque_nm": 5.0, "min_motor_speed_rpm": 300.0, "min_cell_samples": 20,
    "min_shared_cells": 5, "min_direction_samples": 200, "max_scale_deviation": 0.08,
    "max_abs_lag_s": 0.25, "estimate_lags": True, "outlier_mad": 4.0, "iterations": 4,
    "exclude_around_shift_s": 1.0, "power_scale": 1.0, "torque_lag_s": 0.0, "speed_lag_s": 0.0,
    "fallback": "loss_model",
}
"""Defaults of ``select_gear_samples.power_calibration`` (conf/base documents each)."""


@dataclass(frozen=True)
class PowerCalibration:
    """What :func:`apply_power_calibration` does to the logged torque and speed.

    Attributes:
        power_scale: ``k`` = logged ``T*w`` / true shaft power (dimensionless; 1 = none).
        torque_lag_s: the logged torque lags the battery power by this, s (it is advanced).
        speed_lag_s: the logged motor speed lags the battery power by this, s.
        status: ``estimated``, ``fixed`` (from the parameters), ``none`` or ``not_estimated``
            (``reason`` says why; nothing is applied).
        n_samples: samples of the fit (after the outlier rejection).
        n_shared_cells: cells driven in both directions (they carry ``power_scale``).
        power_scale_se: standard error of ``power_scale`` (least squares).
        speed_source: ``logged`` (the speed takes the torque's lag) or ``derived`` (from the
            vehicle speed; its lag behind the torque from the vehicle dynamics).
        reason: why it was not estimated.
        loss_surface: what carried the loss in the fit: ``cells`` (a free surface per cell)
            or ``model`` (the smooth loss model per gear, ``fallback: loss_model``).
    """

    power_scale: float = 1.0
    torque_lag_s: float = 0.0
    speed_lag_s: float = 0.0
    status: str = "none"
    n_samples: int = 0
    n_shared_cells: int = 0
    power_scale_se: float = float("nan")
    speed_source: str = "logged"
    reason: str = ""
    loss_surface: str = "cells"

    @property
    def applied(self) -> bool:
        return self.status in ("estimated", "fixed")

    def note(self) -> str:
        """One sentence for the case notes and the report."""
        if self.status == "estimated":
            where = (f"{self.n_shared_cells} cells driven in both directions"
                     if self.loss_surface == "cells" else
                     f"only {self.n_shared_cells} cells driven in both directions: one smooth "
                     "loss model per gear carried the loss")
            return (f"power calibration from {self.n_samples} samples ({where}): logged T*w = "
                    f"{self.power_scale:.4f} "
                    f"(+- {self.power_scale_se:.4f}) x shaft power; torque lag "
                    f"{1000 * self.torque_lag_s:+.0f} ms, {self.speed_source} motor speed lag "
                    f"{1000 * self.speed_lag_s:+.0f} ms behind the battery current, corrected "
                    "(assumes equal motor losses motoring and regenerating)")
        if self.status == "fixed":
            return (f"power calibration from the parameters: logged T*w = {self.power_scale:.4f}"
                    f" x shaft power, lags {1000 * self.torque_lag_s:+.0f} / "
                    f"{1000 * self.speed_lag_s:+.0f} ms")
        if self.status == "not_estimated":
            return (f"power calibration not estimated ({self.reason}): the logged torque and "
                    "speed are used as they are")
        return "power calibration off: the logged torque and speed are used as they are"


def calibration_params(params: Mapping[str, Any] | None) -> dict[str, Any]:
    """The ``power_calibration`` block with its defaults, checked."""
    p = {**DEFAULTS, **dict(params or {})}
    where = "efficiency_map.select_gear_samples.power_calibration"
    if p["method"] not in METHODS:
        raise EfficiencyMapError(f"{where}.method must be one of {METHODS}, got {p['method']!r}")
    if p["fallback"] not in FALLBACKS:
        raise EfficiencyMapError(
            f"{where}.fallback must be one of {FALLBACKS}, got {p['fallback']!r}")
    for key in ("cell_speed_rpm", "cell_torque_nm", "power_scale"):
        if not float(p[key]) > 0:
            raise EfficiencyMapError(f"{where}.{key} must be > 0, got {p[key]!r}")
    return p


def calibration_samples(primary: pd.DataFrame, gear: np.ndarray,
                        params: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """The in-gear samples of both directions the calibration fits, with the regressors.

    ``primary`` sorted by drive and time, ``gear`` its gear per row (NaN: unknown). Samples in
    neutral, in a dropout, within ``exclude_around_shift_s`` of a gear change, below
    ``min_abs_torque_nm`` or ``min_motor_speed_rpm`` are left out. Columns
    (:data:`SAMPLE_COLUMNS`): ``gear``, ``torque_nm``, ``speed_rpm`` (logged), ``mech_w`` = T*w (W),
    ``torque_rate_w`` = dT/dt * w, ``speed_rate_w`` = T * dw/dt (W/s, central differences
    over the neighbouring samples), ``electrical_w`` = U*I - P_aux (W).
    """
    p = calibration_params(params)
    if p["method"] != "estimate" or len(primary) == 0:
        return pd.DataFrame({c: pd.Series(dtype=float) for c in SAMPLE_COLUMNS})
    shifting = near_shift(primary, gear, float(p["exclude_around_shift_s"]))
    drive = primary["drive"].to_numpy()
    t = primary["time_s"].to_numpy(dtype=float)
    torque = primary["motor_torque_nm"].to_numpy(dtype=float)
    rpm = primary["motor_speed_rpm"].to_numpy(dtype=float)
    w = rpm_to_radps(rpm)
    aux = np.nan_to_num(primary["aux_power_w"].to_numpy(dtype=float))
    p_el = (primary["battery_voltage_v"].to_numpy(dtype=float)
            * primary["battery_current_a"].to_numpy(dtype=float) - aux)
    dtq = rate_per_s(torque, t, drive)
    dw = rate_per_s(w, t, drive)
    ok = np.isfinite(gear) & ~primary["neutral"].fillna(False).to_numpy(dtype=bool)
    ok &= ~primary["gap"].fillna(False).to_numpy(dtype=bool) & ~shifting
    ok &= np.abs(torque) >= float(p["min_abs_torque_nm"])
    ok &= rpm >= float(p["min_motor_speed_rpm"])
    for x in (p_el, dtq, dw, w, torque):
        ok &= np.isfinite(x)
    return pd.DataFrame({"gear": np.asarray(gear, dtype=float)[ok],
                         "torque_nm": torque[ok], "speed_rpm": rpm[ok],
                         "mech_w": (torque * w)[ok], "torque_rate_w": (dtq * w)[ok],
                         "speed_rate_w": (torque * dw)[ok], "electrical_w": p_el[ok]})


def _cells(samples: pd.DataFrame, p: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, int]:
    """Cell id per sample (-1: a cell with too few samples), the nuisance regressors, and the
    number of cells driven in both directions. Cells are per gear: nothing is assumed about how
    the loss of one gear relates to another's (a map per gear may hold gearbox losses)."""
    ds, dt = float(p["cell_speed_rpm"]), float(p["cell_torque_nm"])
    abs_t = samples["torque_nm"].abs().to_numpy()
    rpm = samples["speed_rpm"].to_numpy()
    fi, fj = rpm / ds, abs_t / dt
    gear = np.nan_to_num(samples["gear"].to_numpy(dtype=float), nan=0.0).astype(np.int64)
    key = (gear * 100_000 + np.floor(fi).astype(np.int64)) * 100_000 + np.floor(fj).astype(np.int64)
    pos = samples["torque_nm"].to_numpy() > 0
    counts = pd.DataFrame({"key": key, "pos": pos}).groupby("key")["pos"].agg(["sum", "size"])
    min_n = int(p["min_cell_samples"])
    shared = int(((counts["sum"] >= min_n) & (counts["size"] - counts["sum"] >= min_n)).sum())
    big = counts.index[counts["size"] >= min_n].to_numpy()
    cell = np.where(np.isin(key, big), np.searchsorted(big, key), -1)
    u, v = fj - np.floor(fj) - 0.5, fi - np.floor(fi) - 0.5
    z = np.column_stack((np.ones_like(u), u, v, u * v, u * u))
    return cell, z, shared


def fit_power_calibration(samples: pd.DataFrame, params: Mapping[str, Any] | None = None,
                          speed_lag_behind_torque_s: float = 0.0,
                          speed_source: str = "logged") -> PowerCalibration:
    """Least-squares power scale and lags from :func:`calibration_samples` (module doc).

    ``speed_lag_behind_torque_s``: the speed's lag minus the torque's, s (:mod:`.timing`).
    Not estimated (with the reason) when a direction has fewer than ``min_direction_samples``
    samples, fewer than ``min_shared_cells`` cells are driven in both directions, or the scale
    is more than ``max_scale_deviation`` from 1 (a scaling error to fix, not to calibrate).
    """
    p = calibration_params(params)
    if p["method"] == "none":
        return PowerCalibration(status="none")
    if p["method"] == "fixed":
        return PowerCalibration(float(p["power_scale"]), float(p["torque_lag_s"]),
                                float(p["speed_lag_s"]), status="fixed")
    n_pos = int((samples["torque_nm"] > 0).sum())
    n_neg = int((samples["torque_nm"] < 0).sum())
    need = int(p["min_direction_samples"])
    if min(n_pos, n_neg) < need:
        return PowerCalibration(status="not_estimated", reason=(
            f"{n_pos} motoring and {n_neg} regenerating samples, at least {need} of each needed"))
    cell, z, shared = _cells(samples, p)
    surface = "cells"
    if shared < int(p["min_shared_cells"]):
        if p["fallback"] != "loss_model":
            return PowerCalibration(status="not_estimated", reason=(
                f"{shared} cells of {p['cell_speed_rpm']:g} 1/min x {p['cell_torque_nm']:g} N m "
                f"driven in both directions (>= {p['min_cell_samples']} samples each), "
                f"{p['min_shared_cells']} needed"))
        surface, cell = "model", np.zeros(len(samples), dtype=np.int64)
        z = loss_model_terms(samples)
    use = cell >= 0
    s = samples[use]
    d = float(speed_lag_behind_torque_s) if p["estimate_lags"] else 0.0
    mech = s["mech_w"].to_numpy() + d * s["speed_rate_w"].to_numpy()
    cols = [mech]
    if p["estimate_lags"]:  # d(T*w)/dt
        cols.append(s["torque_rate_w"].to_numpy() + s["speed_rate_w"].to_numpy())
    cols = np.column_stack((*cols, s["electrical_w"].to_numpy()))
    cell, z = cell[use], z[use]
    keep = np.ones(len(s), dtype=bool)
    for _ in range(max(1, int(p["iterations"]))):
        res = within_cells(z, cell, cols, keep)
        coef = np.linalg.lstsq(res[keep, :-1], res[keep, -1], rcond=None)[0]
        resid = res[:, -1] - res[:, :-1] @ coef
        scale = 1.4826 * np.median(np.abs(resid[keep]))
        new = np.abs(resid) <= float(p["outlier_mad"]) * max(scale, 1e-9)
        if np.array_equal(new, keep):
            break
        keep = new
    x, y = res[keep, :-1], res[keep, -1]
    a = float(coef[0])
    if not a > 0:
        return PowerCalibration(status="not_estimated", reason=(
            f"the fit gave a non-positive power coefficient ({a:.3g})"))
    r_fit = y - x @ coef
    dof = max(r_fit.size - x.shape[1] - z.shape[1] * (int(cell.max()) + 1), 1)
    cov = np.linalg.pinv(x.T @ x) * float(r_fit @ r_fit) / dof
    k, k_se = 1.0 / a, float(np.sqrt(max(cov[0, 0], 0.0))) / a**2
    if abs(k - 1.0) > float(p["max_scale_deviation"]):
        return PowerCalibration(status="not_estimated", power_scale_se=k_se, reason=(
            f"the estimated scale {k:.3f} is more than max_scale_deviation="
            f"{p['max_scale_deviation']} from 1: check the scaling of hv_battery_current, "
            "hv_battery_voltage and the motor torque"))
    max_lag = float(p["max_abs_lag_s"])
    lag_t = float(np.clip(coef[1] / a, -max_lag, max_lag)) if p["estimate_lags"] else 0.0
    lag_w = float(np.clip(lag_t + d, -max_lag, max_lag))
    return PowerCalibration(k, lag_t, lag_w, status="estimated", n_samples=int(keep.sum()),
                            n_shared_cells=shared, power_scale_se=k_se, speed_source=speed_source,
                            loss_surface=surface)


def loss_model_terms(samples: pd.DataFrame) -> np.ndarray:
    """The smooth loss model's regressors per sample (module doc): the simulation's loss-model
    terms (:func:`onroad.simulation.loss_model.loss_basis`) with ``w`` in 1000 rad/s and ``T``
    in 100 N m (scaled so the columns are of one order), one block per gear, zero outside the
    sample's gear."""
    w = rpm_to_radps(samples["speed_rpm"].to_numpy(dtype=float)) / 1000.0
    t = np.abs(samples["torque_nm"].to_numpy(dtype=float)) / 100.0
    terms = loss_basis(TERMS, w, t)
    gear = np.nan_to_num(samples["gear"].to_numpy(dtype=float), nan=0.0)
    blocks = [terms * (gear == g)[:, None] for g in np.unique(gear)]
    return np.column_stack(blocks) if blocks else terms


def estimate_power_calibration(primary: pd.DataFrame, vehicle: Mapping[str, Any],
                               gear: np.ndarray, params: Mapping[str, Any] | None
                               ) -> PowerCalibration:
    """The calibration of a campaign (``primary`` sorted by drive and time; ``gear`` per row)."""
    p = calibration_params(params)
    if p["method"] != "estimate":
        return fit_power_calibration(pd.DataFrame(), p)
    derived = speed_is_derived(primary, vehicle, gear)
    offset = 0.0
    if derived and p["estimate_lags"]:
        offset, _ = speed_lag_behind_torque_s(primary, gear, {
            k: p[k] for k in ("exclude_around_shift_s", "min_motor_speed_rpm", "outlier_mad",
                              "iterations")})
    return fit_power_calibration(calibration_samples(primary, gear, p), p, offset,
                                 "derived" if derived else "logged")


def _shifted(x: np.ndarray, t: np.ndarray, codes: np.ndarray, lag_s: float) -> np.ndarray:
    """``x`` read ``lag_s`` seconds later within each drive (linear interpolation; NaN beyond
    a drive's ends). ``codes``: drive number per row, rows sorted by drive and time."""
    if lag_s == 0.0 or x.size == 0:
        return x
    span = np.nanmax(t) - np.nanmin(t) + 10.0 + 2.0 * abs(lag_s)
    tg = t + codes * span  # one monotone clock over all drives
    out = np.interp(tg + lag_s, tg, x)
    c = codes.astype(np.int64)
    first = np.full(c.max() + 1, np.inf)
    last = np.full(c.max() + 1, -np.inf)
    np.minimum.at(first, c, tg)
    np.maximum.at(last, c, tg)
    out[(tg + lag_s < first[c]) | (tg + lag_s > last[c])] = np.nan  # never across drives
    return out


def apply_power_calibration(primary: pd.DataFrame, cal: PowerCalibration) -> pd.DataFrame:
    """Torque and speed advanced by their lags and the torque divided by the power scale (a
    copy; the table sorted by drive and time). The table itself unless ``cal.applied``."""
    if not cal.applied:
        return primary
    out = primary.copy()
    codes = pd.factorize(out["drive"])[0].astype(float)
    t = out["time_s"].to_numpy(dtype=float)
    torque = _shifted(out["motor_torque_nm"].to_numpy(dtype=float), t, codes, cal.torque_lag_s)
    out["motor_torque_nm"] = torque / cal.power_scale
    out["motor_speed_rpm"] = _shifted(out["motor_speed_rpm"].to_numpy(dtype=float), t, codes,
                                      cal.speed_lag_s)
    return out
