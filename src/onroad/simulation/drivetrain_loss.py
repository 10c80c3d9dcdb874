"""Drivetrain loss between the wheels and the logged motor torque, estimated from the campaign.

The coastdown road load is measured in neutral (wheel level) and the efficiency maps of equation
2.13 relate the battery to the *logged* motor torque; neither sees what lies between the two in
gear: the gearbox and final-drive losses (a mesh efficiency and a drag torque), the motor rotor's
inertia, and any gain of the torque signal. A replay that ignores them underestimates the motor
torque in every driving interval. Per interval of the in-gear driving of the drives used for the
fit (moving, no brake, no shift nearby, grade known; the rows: :mod:`onroad.simulation.loss_rows`),
with ``T`` the motor torque the estimated road load and inertia ask for and ``T_logged`` the
logged one:

    T_logged - T = (a_pos - 1) T+ + (a_neg - 1) T- + J j a / r + drag(n) + e(case, v) r / j

* ``a_pos = g / eta`` and ``a_neg = g * eta`` (driving and regenerating slopes) give the mesh
  efficiency ``eta`` and the torque-signal gain ``g`` (found from the load variation at a given
  speed, so independent of any road-load error). ``regressor: logged`` (default) fits them
  with the *logged* torque as the regressor, ``T - T_logged = (1/a - 1) T_logged+- - ...``:
  the errors of the demand ``T`` (grade, acceleration from a noisy speed, cornering) are then
  in the fitted quantity, not in the regressor. With the demand as the regressor
  (``regressor: model``, the form above) they bias the slopes (errors in variables): a drive
  coasting at zero torque with its recuperation off, or lift-off regeneration at an almost
  constant torque, pulled ``a_neg`` 10-30 % low on the sample campaigns;
* ``J`` the rotor inertia (from the acceleration variation);
* ``drag(n) = d0 + d1 n + d2 n^2`` (n in 1000 1/min) the in-gear drag at the motor;
* ``e(case, v)`` a free wheel-force offset per road-load case and speed cell: a *nuisance*
  term that takes up whatever error the estimated road load has on the drives of the fit, so
  the loss parameters do not absorb it (the replay then detects a road-load error instead of
  hiding it in the loss).

A drag torque is a function of the motor speed, a road-load error one of the vehicle speed: with
two or more gears they differ through the gear ratios, and drag and nuisance are fitted together
(``drag_source: separated``). With one gear (or without speeds driven in two gears) they cannot
be told apart: the drag is then vehicle.yml's ``gearbox_drag_nm`` where given, else fitted without
the nuisance term, so with the estimated road load (``drag_source: with road load``, said so in
the results: a road-load error of the drag's shape is absorbed there). Where the two gears'
rows at a speed come from few drives, the separation follows those drives' road-load errors: a
separated drag whose jackknife over drives varies by more than ``max_drag_std_nm`` is not
trusted and fitted with the road load too (``drag_source`` says so). The fit is robust
(soft-L1). For the replay a drive's loss is fitted on drives of *other* folds (k-fold by drive).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd
from scipy.optimize import least_squares

from onroad.simulation.loss_rows import LOSS_COLUMNS
from onroad.simulation.vehicle_setup import VehicleSetup

REGRESSORS = ("logged", "model")
"""``drivetrain_loss_fit.regressor``: what the slopes are fitted against (the logged torque, or
the demand of the speed trace and the estimated road load)."""
DRAG_SEPARATED = "separated from the road load (speeds driven in two gears)"
DRAG_VEHICLE = "vehicle.yml gearbox_drag_nm"
DRAG_WITH_ROAD_LOAD = ("fitted with the estimated road load (one gear: drag and road-load "
                       "error cannot be told apart; a road-load error of that shape is absorbed)")
DRAG_UNDETERMINED = ("fitted with the estimated road load (drag and road-load error not told "
                     "apart by this campaign: the separated drag's jackknife std over drives is above "
                     "max_drag_std_nm; a road-load error of the drag's shape is absorbed)")


@dataclass(frozen=True)
class DrivetrainLoss:
    """Estimated loss model.

    Attributes: ``gearbox_efficiency`` (-), ``torque_gain`` (logged / true torque, -),
    ``gearbox_drag_nm`` (N m), ``gearbox_drag_nm_per_krpm`` (N m per 1000 1/min),
    ``gearbox_drag_nm_per_krpm2`` (N m per (1000 1/min)^2), ``rotor_inertia_kgm2`` (kg m^2),
    ``n_intervals`` used, ``n_drives`` used, ``drag_source`` (how the drag was found) and
    ``notes``.
    """

    gearbox_efficiency: float = 1.0
    torque_gain: float = 1.0
    gearbox_drag_nm: float = 0.0
    gearbox_drag_nm_per_krpm: float = 0.0
    gearbox_drag_nm_per_krpm2: float = 0.0
    rotor_inertia_kgm2: float = 0.0
    n_intervals: int = 0
    n_drives: int = 0
    drag_source: str = "none"
    notes: tuple[str, ...] = ()

    def apply(self, setup: VehicleSetup) -> VehicleSetup:
        """``setup`` with this loss model."""
        return replace(
            setup,
            gearbox_efficiency=self.gearbox_efficiency,
            torque_gain=self.torque_gain,
            gearbox_drag_nm=self.gearbox_drag_nm,
            gearbox_drag_nm_per_krpm=self.gearbox_drag_nm_per_krpm,
            gearbox_drag_nm_per_krpm2=self.gearbox_drag_nm_per_krpm2,
            rotor_inertia_kgm2=self.rotor_inertia_kgm2,
        )

    def as_dict(self) -> dict[str, Any]:
        return {
            "gearbox_efficiency": self.gearbox_efficiency,
            "torque_gain": self.torque_gain,
            "gearbox_drag_nm": self.gearbox_drag_nm,
            "gearbox_drag_nm_per_krpm": self.gearbox_drag_nm_per_krpm,
            "gearbox_drag_nm_per_krpm2": self.gearbox_drag_nm_per_krpm2,
            "rotor_inertia_kgm2": self.rotor_inertia_kgm2,
            "loss_fit_intervals": float(self.n_intervals),
            "loss_fit_drives": float(self.n_drives),
            "drag_source": self.drag_source,
        }


def _cells(data: pd.DataFrame, step_kmh: float) -> np.ndarray:
    """Nuisance cell label per row: road-load case and speed cell."""
    vbin = np.floor(data["speed_kmh"].to_numpy(float) / step_kmh).astype(np.int64)
    return np.array([f"{c}|{b}" for c, b in zip(data["case"].astype(str), vbin)], dtype=object)


def drag_separable(data: pd.DataFrame, cells: np.ndarray, min_rows: int) -> bool:
    """True when at least two nuisance cells hold ``min_rows`` rows in each of two gears (a
    drag at the motor and a wheel-force offset then differ through the gear ratio)."""
    if data["gear"].nunique() < 2:
        return False
    counts = pd.crosstab(cells, data["gear"].to_numpy())
    return int(((counts >= min_rows).sum(axis=1) >= 2).sum()) >= 2


def fit_drivetrain_loss(
    frames: Sequence[pd.DataFrame],
    options: Mapping[str, Any],
    fixed: Mapping[str, float | None] | None = None,
) -> DrivetrainLoss:
    """Robust fit of the loss model over the rows of ``frames`` (see the module docstring).

    Options (conf ``replay.drivetrain_loss_fit``): ``f_scale_nm`` (soft-L1 scale, N m),
    ``min_intervals`` (fewer rows: no loss, an all-zero model), ``max_slope_change`` (bound on
    ``|a - 1|``, default 0.15), ``nuisance_speed_step_kmh`` (speed cell of the road-load
    nuisance, default 10), ``min_cell_intervals`` (rows per cell and gear for the drag to count
    as separable, default 20), ``max_drag_std_nm`` (the separated drag's jackknife standard
    deviation over drives must not exceed this, N m, default 0.5; else, or with fewer than three
    drives, the drag is fitted with the road load, :func:`_separated_drag_std_nm`),
    ``min_regen_intervals`` (rows with a regenerating torque beyond
    ``min_regen_torque_nm``, default 10 N m, needed to fit ``a_neg``; fewer: ``eta = 1``
    assumed and one slope fitted for both signs, default 200). ``fixed``: vehicle.yml values
    (``gearbox_efficiency``, ``gearbox_drag_nm``) used instead of fitting them where given.

    Steps: the drives' rows pooled (too few: an all-zero model), the drag model chosen
    (:func:`_drag_model`), the design matrix with its bounds built (:func:`_loss_design`),
    the robust fit (:func:`_robust_fit`) and its slopes turned into the mesh efficiency and the
    torque gain (:func:`_efficiency_and_gain`).
    """
    fixed = {k: v for k, v in dict(fixed or {}).items() if v is not None}
    rows = [f for f in frames if len(f)]
    data = (pd.concat([f.assign(_drive=i) for i, f in enumerate(rows)], ignore_index=True)
            if rows else pd.DataFrame(columns=[*LOSS_COLUMNS, "_drive"]))
    n_drives = len(rows)
    if len(data) < int(options.get("min_intervals", 200)):
        return DrivetrainLoss(n_intervals=len(data), n_drives=n_drives,
                              notes=("too few in-gear intervals with a known grade: no loss model",))
    notes: list[str] = []
    cells = _cells(data, float(options.get("nuisance_speed_step_kmh", 10.0)))
    separable = drag_separable(data, cells, int(options.get("min_cell_intervals", 20)))
    regressor = str(options.get("regressor", "logged"))
    if regressor not in REGRESSORS:
        raise ValueError(f"replay.drivetrain_loss_fit.regressor must be one of {REGRESSORS}, "
                         f"got {regressor!r} (conf/base/parameters_cycle_simulation.yml)")
    min_regen_nm = float(options.get("min_regen_torque_nm", 10.0))
    regen_nm = data["logged_nm" if regressor == "logged" else "t_neg_nm"].to_numpy(float)
    n_regen = int((regen_nm < -min_regen_nm).sum())
    fit_neg = n_regen >= int(options.get("min_regen_intervals", 200))
    if not fit_neg:
        notes.append("too little regeneration without the brake to fit the mesh efficiency "
                     "separately: eta = 1 assumed, the torque gain holds the mesh loss")
    drag = _drag_model(fixed, str(options.get("drag", "separate")), separable)
    slope_bound, f_scale = float(options.get("max_slope_change", 0.15)), float(options.get("f_scale_nm", 2.0))
    x, y, lo, hi, names = _loss_design(data, cells, drag, fixed, fit_neg, slope_bound, regressor)
    coef = _robust_fit(x, y, lo, hi, f_scale)
    if drag.mode == "fit" and drag.nuisance:
        std_nm, limit_nm = _separated_drag_std_nm(data, x, y, lo, hi, names, coef, f_scale), float(
            options.get("max_drag_std_nm", 0.5))
        if not std_nm <= limit_nm:  # NaN (one drive) too: the separation is not checked
            spread = (f"varies by {std_nm:.2f} N m (jackknife over the {n_drives} drives) > "
                      f"max_drag_std_nm {limit_nm:g}" if np.isfinite(std_nm)
                      else f"cannot be checked on {n_drives} drive(s) (three needed)")
            notes.append(f"the drag apart from the road load {spread}: not determined by this "
                         "campaign, fitted with the road load instead")
            drag = _DragModel("fit", DRAG_UNDETERMINED, False)
            x, y, lo, hi, names = _loss_design(data, cells, drag, fixed, fit_neg, slope_bound, regressor)
            coef = _robust_fit(x, y, lo, hi, f_scale)
    c = dict(zip(names, coef))
    c = _as_slopes(c, regressor)
    eta, gain = _efficiency_and_gain(c, fixed.get("gearbox_efficiency"), fit_neg, notes)
    d = ((float(fixed["gearbox_drag_nm"]), 0.0, 0.0) if drag.mode == "fixed"
         else (0.0, 0.0, 0.0) if drag.mode == "none" else (c["d0"], c["d1"], c["d2"]))
    if drag.mode == "fit" and not drag.nuisance:
        notes.append("drag " + drag.source)
    return DrivetrainLoss(eta, float(gain), *(float(v) for v in d), float(c["rotor"]),
                          int(y.size), n_drives, drag.source, tuple(notes))


def _separated_drag_std_nm(data: pd.DataFrame, x: np.ndarray, y: np.ndarray, lo: np.ndarray,
                           hi: np.ndarray, names: tuple[str, ...], coef: np.ndarray,
                           f_scale_nm: float) -> float:
    """Jackknife standard deviation over drives (N m) of the separated drag ``d0 + d1 n + d2 n^2``
    at the rows' median motor speed ``n`` (1000 1/min): the fit repeated without each drive in
    turn. The drag is told apart from the road-load nuisance only through the gear ratios, at
    the speeds driven in both gears; with few such rows it follows the noise of a few drives.
    NaN with fewer than three drives."""
    drives = data["_drive"].to_numpy()
    ids = np.unique(drives)
    if ids.size < 3:
        return float("nan")
    n_mid = float(np.median(data["n_krpm"].to_numpy(float)))
    at = np.array([1.0, n_mid, n_mid * n_mid])
    k = [names.index(n) for n in ("d0", "d1", "d2")]
    values = []
    for d in ids:
        keep = drives != d
        used = np.abs(x[keep]).sum(axis=0) > 0  # nuisance cells only that drive had: out
        sub = np.zeros_like(coef)
        sub[used] = _robust_fit(x[keep][:, used], y[keep], lo[used], hi[used], f_scale_nm)
        values.append(float(sub[k] @ at))
    v = np.asarray(values)
    return float(np.sqrt((v.size - 1) / v.size * np.sum((v - v.mean()) ** 2)))


@dataclass(frozen=True)
class _DragModel:
    """How the in-gear drag enters the fit: ``mode`` ``fixed`` (vehicle.yml), ``none`` or
    ``fit``; ``source`` the results' ``drag_source``; ``nuisance``: whether the road-load
    nuisance offsets are fitted too."""

    mode: str
    source: str
    nuisance: bool


def _drag_model(fixed: Mapping[str, float], how: str, separable: bool) -> _DragModel:
    """The drag model from vehicle.yml's ``gearbox_drag_nm`` (in ``fixed``), the conf's ``drag``
    (``separate``, ``with_road_load`` or ``none``) and whether drag and road-load error can be
    told apart (:func:`drag_separable`)."""
    if "gearbox_drag_nm" in fixed:
        mode, source = "fixed", DRAG_VEHICLE
    elif how == "none":
        mode, source = "none", "none"
    elif separable and how == "separate":
        mode, source = "fit", DRAG_SEPARATED
    else:
        mode, source = "fit", DRAG_WITH_ROAD_LOAD
    nuisance = mode in ("fixed", "none") or (separable and how == "separate")
    return _DragModel(mode, source, nuisance)


def _loss_design(
    data: pd.DataFrame,
    cells: np.ndarray,
    drag: _DragModel,
    fixed: Mapping[str, float],
    fit_neg: bool,
    max_slope_change: float,
    regressor: str = "logged",
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple[str, ...]]:
    """The linear model ``x @ c = y``: design matrix, target (the torque residual, N m, less
    the known parts: a fixed drag and, with a fixed efficiency, its slopes), lower and upper
    bounds of ``c`` and the names of the named columns (slopes, ``rotor``, drag ``d0`` ...
    ``d2``; the nuisance offsets per cell follow unnamed). The slopes' regressor is the logged
    torque (``regressor: logged``; their coefficients are then ``1/a - 1``, see
    :func:`_as_slopes`) or the demand (``model``; coefficients ``a - 1``)."""
    y = data["residual_nm"].to_numpy(float)
    if regressor == "logged":  # residual = -(1/a - 1) T_logged: same algebra with -T_logged
        logged = data["logged_nm"].to_numpy(float)
        t_pos, t_neg = -np.maximum(logged, 0.0), -np.minimum(logged, 0.0)
    else:
        t_pos, t_neg = data["t_pos_nm"].to_numpy(float), data["t_neg_nm"].to_numpy(float)
    n_k = data["n_krpm"].to_numpy(float)
    if drag.mode == "fixed":
        y = y - float(fixed["gearbox_drag_nm"])
    eta_fixed = fixed.get("gearbox_efficiency")
    m = max_slope_change
    # named columns with their bounds: slopes, rotor inertia, drag, nuisance offsets
    cols: dict[str, tuple[np.ndarray, float, float]] = {}
    if eta_fixed is not None:  # a_pos = g / eta, a_neg = g eta: one unknown, the gain g
        eta = float(eta_fixed)  # (regressor logged: 1/a_pos = eta / g, 1/a_neg = 1 / (g eta))
        e_pos, e_neg = (eta, 1.0 / eta) if regressor == "logged" else (1.0 / eta, eta)
        y = y - (t_pos * (e_pos - 1.0) + t_neg * (e_neg - 1.0))
        cols["slope"] = (t_pos * e_pos + t_neg * e_neg, -m, m)
    elif fit_neg:
        cols["slope_pos"] = (t_pos, -m, m)
        cols["slope_neg"] = (t_neg, -m, m)
    else:
        cols["slope"] = (t_pos + t_neg, -m, m)
    cols["rotor"] = (data["rotor_accel"].to_numpy(float), 0.0, np.inf)
    if drag.mode == "fit":
        cols["d0"] = (np.ones_like(y), 0.0, np.inf)
        cols["d1"] = (n_k, 0.0, np.inf)
        cols["d2"] = (n_k * n_k, 0.0, np.inf)
    blocks = [v[0] for v in cols.values()]
    lo = [v[1] for v in cols.values()]
    hi = [v[2] for v in cols.values()]
    if drag.nuisance:
        labels, inv = np.unique(cells, return_inverse=True)
        one_hot = np.zeros((y.size, labels.size))
        one_hot[np.arange(y.size), inv] = data["wheel_to_motor_m"].to_numpy(float)
        blocks.append(one_hot)
        lo += [-np.inf] * labels.size
        hi += [np.inf] * labels.size
    return np.column_stack(blocks), y, np.asarray(lo, float), np.asarray(hi, float), tuple(cols)


def _as_slopes(c: dict[str, float], regressor: str) -> dict[str, float]:
    """The fitted coefficients with the slopes as ``a - 1``: with the logged torque as the
    regressor they were fitted as ``1/a - 1``."""
    if regressor != "logged":
        return c
    return {k: (1.0 / (1.0 + v) - 1.0 if k.startswith("slope") else v) for k, v in c.items()}


def _robust_fit(x: np.ndarray, y: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                f_scale_nm: float) -> np.ndarray:
    """Soft-L1 fit of ``x @ c = y`` within the bounds ``lo`` … ``hi``, started from the linear
    least-squares solution moved just inside the bounds; ``f_scale_nm`` the soft-L1 scale, N m."""
    start = np.clip(np.linalg.lstsq(x, y, rcond=None)[0], lo, hi)
    start = np.where(np.isfinite(lo) & (start <= lo), lo + 1e-9, start)
    start = np.where(np.isfinite(hi) & (start >= hi), hi - 1e-9, start)
    fit = least_squares(lambda c: x @ c - y, start, jac=lambda c: x, bounds=(lo, hi),
                        loss="soft_l1", f_scale=f_scale_nm)
    return fit.x


def _efficiency_and_gain(c: Mapping[str, float], eta_fixed: float | None, fit_neg: bool,
                         notes: list[str]) -> tuple[float, float]:
    """Mesh efficiency ``eta`` and torque gain ``g`` (both -) from the fitted slopes ``c``:
    ``a_pos = g / eta`` and ``a_neg = g eta``; ``eta = 1`` taken (and noted) when the
    regenerating slope is above the driving one."""
    if eta_fixed is not None:
        return float(eta_fixed), 1.0 + c["slope"]
    if not fit_neg:
        return 1.0, 1.0 + c["slope"]
    a_pos, a_neg = 1.0 + c["slope_pos"], 1.0 + c["slope_neg"]
    gain, eta = float(np.sqrt(a_pos * a_neg)), float(np.sqrt(a_neg / a_pos))
    if eta > 1.0:
        notes.append(f"regenerating slope {a_neg:.4f} above the driving one {a_pos:.4f}: "
                     "eta = 1 taken")
        eta, gain = 1.0, a_pos
    return eta, gain


def folds_by_drive(drives: Sequence[str], k: int) -> dict[str, int]:
    """Fold number per drive for k-fold cross-validation by drive: the drives sorted by name and
    dealt round-robin into ``min(k, n)`` folds (``k <= 1``: one fold per drive, i.e.
    leave-one-drive-out). Deterministic, so a run can be repeated."""
    names = sorted(str(d) for d in drives)
    k = len(names) if k <= 1 else min(int(k), len(names))
    return {d: i % max(k, 1) for i, d in enumerate(names)}
