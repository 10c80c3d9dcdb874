"""The campaign's power calibration as one shared record (dataset ``power_calibration``).

The torque signal's gain is a property of the logger, not of a map case: it is estimated once
per campaign, at the default selection (:func:`campaign_power_calibration`), and every consumer
of the logged torque reads that record:

- the map cases (:func:`shared_calibration`): a case whose ``power_calibration`` and
  ``sign_check`` blocks are the ones the record was estimated with takes it as it is; a case
  (or a sweep configuration) that overrides either block estimates its own;
- the constant-speed wheel force and the drive replay
  (:func:`onroad.simulation.shaft_torque.power_scale_of`).

The record is JSON (:func:`calibration_record`); ``estimated_with`` holds the two parameter
blocks it rests on, with the calibration's defaults filled in, so that equal parameters compare
equal however conf spells them. Plain numerics: no Kedro, no I/O.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from onroad.pipelines.efficiency_map.calibration import (
    PowerCalibration,
    calibration_params,
    estimate_power_calibration,
)
from onroad.pipelines.efficiency_map.selection import (
    check_battery_sign,
    gear_of,
    sorted_by_drive_time,
)
from onroad.pipelines.efficiency_map.state import EfficiencyMapError

log = logging.getLogger(__name__)

CALIBRATION_COLUMNS = ("drive", "time_s", "motor_torque_nm", "motor_speed_rpm",
                       "battery_current_a", "battery_voltage_v")
"""Columns of ``drives_primary`` the campaign's calibration needs (else: not estimated)."""


def calibration_block(params: Mapping[str, Any]) -> Mapping[str, Any]:
    """The ``power_calibration`` block of a ``select_gear_samples`` block (none: ``method:
    none``)."""
    return params.get("power_calibration") or {"method": "none"}


def without_flipped_drives(primary: pd.DataFrame, params: Mapping[str, Any]
                           ) -> tuple[pd.DataFrame, list[str]]:
    """``primary`` without the drives whose battery current has the wrong sign
    (:func:`check_battery_sign` with the ``sign_check`` block of ``params``), and those drives."""
    flipped = check_battery_sign(primary, params.get("sign_check") or {})
    return primary[~primary["drive"].astype(str).isin(set(flipped))], flipped


def estimated_with(params: Mapping[str, Any]) -> dict[str, Any]:
    """The parameters a calibration rests on (of a ``select_gear_samples`` block): its
    ``power_calibration`` block with the defaults filled in and the ``sign_check`` block, as
    plain JSON values. Raises :class:`EfficiencyMapError` for an invalid block."""
    blocks = {"power_calibration": calibration_params(calibration_block(params)),
              "sign_check": dict(params.get("sign_check") or {})}
    return json.loads(json.dumps(blocks, sort_keys=True, default=str))


def calibration_record(cal: PowerCalibration, with_params: Mapping[str, Any] | None = None
                       ) -> dict[str, Any]:
    """A calibration as a JSON-ready dict (dataset ``power_calibration``). NaN becomes None.
    The status is ``calibration_status``: a record with ``status: not_estimated`` would read
    as a case that was not estimated and skip its consumers
    (:func:`onroad.estimation.as_not_estimated`). ``with_params``: the parameters it was
    estimated with (:func:`estimated_with`; None: no case can take the record as its own)."""
    se = float(cal.power_scale_se)
    record = {"calibration_status": cal.status, "applied": cal.applied,
              "power_scale": float(cal.power_scale),
              "power_scale_se": se if np.isfinite(se) else None,
              "torque_lag_s": float(cal.torque_lag_s), "speed_lag_s": float(cal.speed_lag_s),
              "speed_source": cal.speed_source, "loss_surface": cal.loss_surface,
              "n_samples": int(cal.n_samples), "n_shared_cells": int(cal.n_shared_cells),
              "reason": cal.reason, "note": cal.note()}
    if with_params is not None:
        record["estimated_with"] = dict(with_params)
    return record


def shared_calibration(record: Mapping[str, Any] | None, params: Mapping[str, Any]
                       ) -> PowerCalibration | None:
    """The campaign's calibration for a map case with the ``select_gear_samples`` block
    ``params``, or None when the case has to estimate its own: no record, a record without
    ``estimated_with`` (the catalog's default before any run wrote one), or a case that overrides
    ``power_calibration`` or ``sign_check``."""
    if not isinstance(record, Mapping) or "estimated_with" not in record:
        return None
    if record["estimated_with"] != estimated_with(params):
        return None
    se = record.get("power_scale_se")
    return PowerCalibration(
        power_scale=float(record["power_scale"]), torque_lag_s=float(record["torque_lag_s"]),
        speed_lag_s=float(record["speed_lag_s"]), status=str(record["calibration_status"]),
        n_samples=int(record.get("n_samples", 0)),
        n_shared_cells=int(record.get("n_shared_cells", 0)),
        power_scale_se=float("nan") if se is None else float(se),
        speed_source=str(record.get("speed_source", "logged")),
        reason=str(record.get("reason", "")),
        loss_surface=str(record.get("loss_surface", "cells")))


def campaign_power_calibration(primary: pd.DataFrame, vehicle: dict[str, Any],
                               params: dict[str, Any]) -> dict[str, Any]:
    """The campaign's power calibration at the default selection (``params``: the
    ``select_gear_samples`` defaults), as a record (:func:`calibration_record`): what every map
    case applies unless it overrides ``power_calibration``, and what the consumers of the
    logged torque outside the maps use (the constant-speed road load, the replay). Drives with a
    flipped battery sign are left out, as in the maps. Never fails the run: without the signals,
    or when nothing is left, the record says *not estimated* and why, and the consumers use the
    logged torque as it is."""
    missing = [c for c in CALIBRATION_COLUMNS if c not in primary.columns]
    if missing:
        calibration = PowerCalibration(status="not_estimated",
                                       reason=f"drives_primary has no {', '.join(missing)}")
    else:
        try:
            primary = sorted_by_drive_time(without_flipped_drives(primary, params)[0])
            calibration = estimate_power_calibration(
                primary, vehicle, gear_of(primary, vehicle), calibration_block(params))
        except EfficiencyMapError as exc:  # e.g. every drive's battery sign flipped
            calibration = PowerCalibration(status="not_estimated", reason=str(exc))
    log.info("power calibration of the campaign: %s", calibration.note())
    try:
        with_params = estimated_with(params)
    except EfficiencyMapError:  # invalid block: the map cases say so; none takes this record
        with_params = None
    return calibration_record(calibration, with_params)
