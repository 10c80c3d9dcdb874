"""Stages of the ``efficiency_map`` pipeline (seed study 3.3.2, Figure 3.6) and its sweep loss.

One :class:`~onroad.stages.Chain` per case (gear x direction): select the gear's samples in an
SOC window -> time-domain smoothing -> momentary efficiency (eq. 2.13) -> efficiency limits ->
normalised operating plane -> 2-D smoothing -> high-fidelity grid. Every stage is
``func(data, params, *extras) -> data`` with ``data`` a :class:`MapState`; a case without material
raises an :class:`~onroad.estimation.InsufficientDataError` and finishes as *not estimated*
(:mod:`onroad.estimation`). The comparison with the dynamometer
grid, the coverage map and the figures are nodes after the chain (:mod:`.evaluation`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.fitting.surface import smooth_surface
from onroad.physics.units import rpm_to_radps
from onroad.pipelines.efficiency_map.evaluation import compare_points, comparison_metrics
from onroad.pipelines.efficiency_map.gear_selection import (
    COLUMN_GROUPS,
    calibrated,
    operating_mask,
    segment_samples,
    selection_case,
    soc_window,
    without_flipped_drives_noted,
)
from onroad.pipelines.efficiency_map.grid import build_high_fidelity_grid
from onroad.pipelines.efficiency_map.positions import POSITIONS, plane_positions
from onroad.pipelines.efficiency_map.state import (
    EfficiencyMapError,
    MapState,
    NoSamplesError,
    empty_map_table,
    require,
)
from onroad.signals.filters import normalise_spec
from onroad.signals.segment_smoothing import smooth_by_segment
from onroad.stages import Chain, Stage

logger = logging.getLogger(__name__)

PLANE_QUANTITIES = {"efficiency": ("efficiency", "efficiency_smoothed"),
                    "loss": ("loss_power_w", "loss_smoothed")}
"""What the 2-D smoothing smooths: the momentary efficiency or the loss power (W)."""


# ------------------------------------------------------------------------------ selection
def select_gear_samples(
    primary: pd.DataFrame, params: dict[str, Any], vehicle: dict[str, Any],
    power_calibration: Mapping[str, Any] | None = None,
) -> MapState:
    """Selection (KDD 1): the samples of one gear and direction inside an SOC window.

    Keeps samples in ``gear``, not in neutral, not inside a dropout, with motor speed
    ``>= min_motor_speed_rpm`` (1/min), torque ``>= min_torque_nm`` (motoring) or
    ``<= -min_torque_nm`` (regen; N m), ``soc_min_pct <= SOC <= soc_max_pct`` (seed Table 3.6,
    ids 1-2) and more than ``exclude_around_shift_s`` seconds from a gear change (torque
    interruption). Contiguous runs of at least ``min_segment_samples`` samples become
    ``segment`` s, the unit of the time-domain smoothing. Checks the battery sign first.
    ``power_calibration``: the campaign's record (dataset ``power_calibration``), applied when
    the case's ``power_calibration`` and ``sign_check`` blocks are the ones it was estimated
    with; otherwise (or None) the case estimates its own.

    Steps (:mod:`.gear_selection`): :func:`selection_case` (parameters, gears, columns) ->
    :func:`without_flipped_drives_noted` -> :func:`calibrated` (order, gear, power calibration)
    -> :func:`operating_mask` -> :func:`soc_window` -> :func:`segment_samples`.
    """
    case = selection_case(primary, params, vehicle)
    primary, notes = without_flipped_drives_noted(primary, params, case)
    primary, gear, calibration = calibrated(primary, params, vehicle, case, power_calibration)
    notes = (*notes, calibration.note())
    ok = operating_mask(primary, gear, params, case)
    in_soc, soc_notes = soc_window(primary, ok, params, case)
    notes = (*notes, *soc_notes)
    samples = segment_samples(primary, gear, in_soc, params, case)
    return MapState(case.gear, case.direction, pd.DataFrame(), notes=notes,
                    calibration=calibration).evolve(
        "select_gear_samples", samples=samples
    )


# ------------------------------------------------------------------------------ preprocessing
def smooth(state: MapState, params: dict[str, Any]) -> MapState:
    """Time-domain smoothing (seed 2.6.1; Table 3.6 ids 3-4) of a column group, per segment.

    ``spec``: a smoothing spec of :mod:`onroad.signals.filters` (windows in 10 Hz samples);
    ``columns``: ``all``, ``mechanical`` (motor speed, torque) or ``electrical`` (battery
    current, voltage, auxiliary power).
    """
    spec = normalise_spec(params.get("spec"))
    group = params.get("columns", "all")
    if group not in COLUMN_GROUPS:
        raise EfficiencyMapError(
            f"efficiency_map.smooth.columns must be one of {sorted(COLUMN_GROUPS)}, got {group!r}"
        )
    samples = smooth_by_segment(state.samples, list(COLUMN_GROUPS[group]), spec, by="segment")
    return state.evolve("smooth", samples=samples)


def compute_efficiency(state: MapState, params: dict[str, Any]) -> MapState:
    """Momentary drivetrain efficiency (seed eq. 2.13), 0..1.

    ``P_mech = T*w`` (W, w in rad/s), ``P_el = U*I - P_aux`` (W). Motoring:
    ``eta = P_mech / P_el``; regen (both powers negative): ``eta = P_el / P_mech``. Samples with
    a non-positive ratio are kept as such (the limits remove them). ``aux_power_missing``:
    ``zero`` (a NaN auxiliary power counts as 0 W) or ``drop``.
    """
    s = state.samples.copy()
    aux = s["aux_power_w"].to_numpy(dtype=float)
    if params.get("aux_power_missing", "zero") == "zero":
        aux = np.nan_to_num(aux)
    p_mech = s["motor_torque_nm"].to_numpy(dtype=float) * rpm_to_radps(
        s["motor_speed_rpm"].to_numpy(dtype=float)
    )
    p_el = s["battery_voltage_v"].to_numpy(dtype=float) * s["battery_current_a"].to_numpy(
        dtype=float
    ) - aux
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = p_mech / p_el if state.direction == "motoring" else p_el / p_mech
    s["mechanical_power_w"], s["electrical_power_w"], s["efficiency"] = p_mech, p_el, eta
    s["loss_power_w"] = p_el - p_mech  # motor + inverter loss, W (> 0 in both directions)
    s = s[np.isfinite(eta)].reset_index(drop=True)
    return state.evolve("compute_efficiency", samples=s)


def limit_efficiency(state: MapState, params: dict[str, Any]) -> MapState:
    """Keep ``eta_min <= eta <= eta_max`` (seed Table 3.6 ids 5-6; 0..1, not percent).

    ``null`` for a limit: no limit on that side. A map estimated from the loss power
    (``node_estimate: loss``) needs none: a cut on the momentary efficiency truncates the noise
    of the low-load samples on one side (at 5 N m the momentary regen efficiency scatters from
    below 0 to above 1) and biases those cells by several points.
    """
    require(params, ("eta_min", "eta_max"), "limit_efficiency")
    if params["eta_min"] is None and params["eta_max"] is None:
        return state.evolve("limit_efficiency", samples=state.samples)
    lo = -np.inf if params["eta_min"] is None else float(params["eta_min"])
    hi = np.inf if params["eta_max"] is None else float(params["eta_max"])
    if not (lo < hi and all(np.isinf(x) or 0.0 <= x <= 1.5 for x in (lo, hi))):
        raise EfficiencyMapError(
            f"efficiency_map.limit_efficiency: need 0 <= eta_min < eta_max (fractions 0..1, not "
            f"percent), got eta_min={lo}, eta_max={hi}"
        )
    eta = state.samples["efficiency"].to_numpy()
    keep = (eta >= lo) & (eta <= hi)
    if not keep.any():
        q = np.nanpercentile(eta, [5, 50, 95]) if eta.size else [np.nan] * 3
        raise NoSamplesError(
            f"case {state.case}: the efficiency limits {lo}..{hi} remove all {eta.size} samples "
            f"(their 5/50/95 % quantiles: {q[0]:.3f}/{q[1]:.3f}/{q[2]:.3f})"
        )
    return state.evolve("limit_efficiency", samples=state.samples[keep].reset_index(drop=True))


def normalise_operating_points(
    state: MapState, params: dict[str, Any], vehicle: dict[str, Any]
) -> MapState:
    """Place the samples in the plane and normalise speed and torque (seed 3.3.2: divide by
    their maxima) for the 2-D steps.

    ``positions``: ``sample`` (the seed: where each sample was logged) or ``neighbours`` (the
    mean operating point of the samples ``position_lag_samples`` before and after it; the
    logged torque's noise is in the sample's loss power too, see :mod:`.positions`); the place
    is in ``plane_speed_rpm`` / ``plane_torque_nm``. ``scale: vehicle`` divides by
    ``max_motor_speed_rpm`` and ``max_motor_torque_nm`` of vehicle.yml (the same plane for
    every configuration); ``scale: data`` by the selection's largest ``|speed|`` and
    ``|torque|``. Regen torques stay negative.
    """
    how = params.get("scale", "vehicle")
    where = params.get("positions", "sample")
    if where not in POSITIONS:
        raise EfficiencyMapError(
            f"efficiency_map.normalise_operating_points.positions must be one of {POSITIONS}, "
            f"got {where!r}")
    lag = params.get("position_lag_samples", 2)
    if isinstance(lag, bool) or not isinstance(lag, int) or lag < 1:
        raise EfficiencyMapError(
            "efficiency_map.normalise_operating_points.position_lag_samples must be an integer "
            f">= 1 (10 Hz samples), got {lag!r}")
    s = plane_positions(state.samples, where, lag)
    if how == "vehicle":
        ss, ts = float(vehicle["max_motor_speed_rpm"]), float(vehicle["max_motor_torque_nm"])
    elif how == "data":
        ss = float(s["motor_speed_rpm"].abs().max())
        ts = float(s["motor_torque_nm"].abs().max())
    else:
        raise EfficiencyMapError(
            f"efficiency_map.normalise_operating_points.scale must be 'vehicle' or 'data', "
            f"got {how!r}"
        )
    s["speed_norm"] = s["plane_speed_rpm"].to_numpy(dtype=float) / ss
    s["torque_norm"] = s["plane_torque_nm"].to_numpy(dtype=float) / ts
    return state.evolve(
        "normalise_operating_points", samples=s, speed_scale_rpm=ss, torque_scale_nm=ts
    )


# ------------------------------------------------------------------------------ mining
def smooth_operating_plane(state: MapState, params: dict[str, Any]) -> MapState:
    """2-D smoothing / regression on the normalised plane (seed 2.6.1/2.6.2; Table 3.6 id 7).

    ``spec``: a spec of :mod:`onroad.fitting.surface` (none, gaussian, grid, idw,
    random_forest). Adds ``efficiency_smoothed`` at every sample.
    """
    s = state.samples.copy()
    quantity = params.get("quantity", "efficiency")
    if quantity not in PLANE_QUANTITIES:
        raise EfficiencyMapError(
            f"efficiency_map.smooth_operating_plane.quantity must be one of {PLANE_QUANTITIES}, "
            f"got {quantity!r}")
    column, out = PLANE_QUANTITIES[quantity]
    s[out] = smooth_surface(s["speed_norm"].to_numpy(), s["torque_norm"].to_numpy(),
                            s[column].to_numpy(), params.get("spec"))
    if out != "efficiency_smoothed":  # the comparison with the lab aggregates this column
        s["efficiency_smoothed"] = s["efficiency"]
    return state.evolve("smooth_operating_plane", samples=s)


CHAIN = Chain(
    "efficiency_map",
    (
        Stage("select_gear_samples", select_gear_samples, "gear_samples", "selection",
              ("vehicle", "power_calibration")),
        Stage("smooth", smooth, "smoothed_samples", "preprocessing"),
        Stage("compute_efficiency", compute_efficiency, "efficiency_samples", "preprocessing"),
        Stage("limit_efficiency", limit_efficiency, "limited_samples", "preprocessing"),
        Stage("normalise_operating_points", normalise_operating_points, "normalised_samples",
              "transformation", ("vehicle",)),
        Stage("smooth_operating_plane", smooth_operating_plane, "plane_samples", "mining"),
        Stage("build_high_fidelity_grid", build_high_fidelity_grid, "map_model", "mining"),
    ),
    description="Drivetrain efficiency map of one gear and direction (seed 3.3.2).",
)


def map_table(state: MapState) -> pd.DataFrame:
    """The final map (results contract ``06_models/efficiency_map/<case>.csv``)."""
    return empty_map_table() if state.grid is None else state.grid.copy()


def sweep_loss(model: MapState, campaign_reference: dict, loss_params: dict) -> float:
    """RMSE in percentage points of the chain's result against the dynamometer grid.

    The lab grid is ``campaign_reference["efficiency"][gear]`` (motoring; for a regen model its
    torques are mirrored to negative unless ``loss_params["mirror_regen"]`` is false).
    ``loss_params`` may set ``max_distance_norm``, ``min_samples``, ``aggregate`` (see
    :func:`~onroad.pipelines.efficiency_map.evaluation.compare_points`). NaN when there is no
    reference for the gear or no lab point is covered.
    """
    lab = (campaign_reference or {}).get("efficiency", {}).get(model.gear)
    if lab is None or len(lab) == 0:
        return float("nan")
    points = compare_points(model, lab, loss_params or {})
    return float(comparison_metrics(points)["rmse_pct_points"])
