"""Comparison of an estimated upshift boundary with a reference polyline (the four metrics of
docs/gear_strategy.md), shared by the metrics node and the sweep loss."""

from __future__ import annotations

from typing import Any

import numpy as np

from onroad.fitting import curve_metrics as cm

SPEED = "vehicle_speed_kmh"


def reference_line(
    campaign_reference: dict[str, Any] | None, mode: str, direction: str = "up"
) -> np.ndarray | None:
    """The reference polyline ``[speed_kmh, torque_nm]`` of ``mode``/``direction``, or None."""
    ref = (campaign_reference or {}).get("shift_strategy")
    if ref is None or len(ref) == 0:
        return None
    sel = ref[(ref["drive_mode"].astype(str) == mode) & (ref["direction"].astype(str) == direction)]
    if len(sel) < 2:
        return None
    return cm.as_polyline(sel[SPEED].to_numpy(), sel["motor_torque_nm"].to_numpy(), f"reference {mode} {direction}")


def compare_boundary(
    model: dict[str, Any], reference: np.ndarray, n_points: int = 100, n_levels: int = 200,
    clip_to_common_range: bool = True, only: tuple[str, ...] | None = None,
) -> dict[str, float]:
    """All four curve metrics of the model's speed–torque upshift boundary vs ``reference``.

    With ``clip_to_common_range`` both curves are first cut to their common torque range, so
    that a reference drawn up to torques the campaign never reached (and cannot: the power
    limit) does not count as an error of the estimate; the horizontal deviation always uses
    the common range. ``only`` restricts the shape metrics computed (sweeps need one)."""
    b = model["boundaries"]["motor_torque_nm"]
    est = cm.orient_by(cm.as_polyline(b[SPEED].to_numpy(), b["motor_torque_nm"].to_numpy(), "estimate"))
    ref = cm.orient_by(reference)
    h = cm.horizontal_deviation_kmh(est, ref, n_levels)
    if clip_to_common_range:
        lo, hi = h["torque_min_nm"], h["torque_max_nm"]
        est, ref = cm.clip_to_range(est, lo, hi), cm.clip_to_range(ref, lo, hi)
    s = model["plane_scales"]
    k = np.array([1.0 / s["speed_kmh"], 1.0 / s["torque_nm"]])
    shape = {
        "hausdorff_normalised": lambda: cm.hausdorff_distance(est * k, ref * k, 2 * n_points),
        "frechet_normalised": lambda: cm.discrete_frechet_distance(est * k, ref * k, n_points),
        "parametric_rmse_kmh_nm": lambda: cm.parametric_rmse(est, ref, n_points),
        "parametric_rmse_normalised": lambda: cm.parametric_rmse(est * k, ref * k, n_points),
    }
    out = {
        "mean_horizontal_deviation_kmh": h["mean_kmh"],
        "max_horizontal_deviation_kmh": h["max_kmh"],
        "signed_mean_horizontal_deviation_kmh": h["signed_mean_kmh"],
        "common_torque_min_nm": h["torque_min_nm"],
        "common_torque_max_nm": h["torque_max_nm"],
    }
    out.update({name: f() for name, f in shape.items() if only is None or name in only})
    return out
