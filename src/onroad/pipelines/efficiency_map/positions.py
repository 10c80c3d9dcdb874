"""Where a sample sits in the operating plane (stage ``normalise_operating_points``).

The loss power ``U*I - P_aux - T*w`` of a sample is computed with the logged torque ``T``, and
the same logged torque places the sample in the (speed, torque) plane. The torque signal's noise
(a CAN torque estimate scatters by about 0.5 N m from one 10 Hz sample to the next) therefore
moves a sample to a higher torque *and* lowers its loss by ``w`` times the same error: within a
grid cell the loss then falls with the logged torque by ``w sigma^2 / var(T)`` (errors in
variables; on the sample campaigns -15 ... -100 W per N m near 8000 1/min, where the true slope
is +4 ... +10 W per N m). A plane through the loss carries that slope to every node its samples
do not centre on, the low-torque edge of the data first, where an error of 100 W is one or two
efficiency points.

``neighbours`` places each sample at the mean operating point of the samples ``lag`` before and
after it in its segment: their noise is independent of the sample's own (beyond the reach of the
time-domain smoothing), while their mean follows the smooth true operating point. The sample's
loss stays its own. Plain numerics on a table, no Kedro.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

POSITIONS = ("sample", "neighbours")
PLANE_COLUMNS = {"motor_speed_rpm": "plane_speed_rpm", "motor_torque_nm": "plane_torque_nm"}
"""The operating-point column -> the column holding its place in the plane."""


def neighbour_positions(samples: pd.DataFrame, columns: tuple[str, ...],
                        lag_samples: int) -> dict[str, np.ndarray]:
    """Per sample the mean of ``columns`` at ``lag_samples`` before and after it within its
    ``segment``: one side at a segment's end, the sample's own value where neither neighbour
    exists (a neighbour counts when its ``time_s`` is within half a sample period of the lag;
    the period is the median step of ``time_s``, s)."""
    n = len(samples)
    if n == 0:
        return {c: samples[c].to_numpy(dtype=float) for c in columns}
    t = samples["time_s"].to_numpy(dtype=float)
    seg = samples["segment"].to_numpy() if "segment" in samples else np.zeros(n)
    steps = np.diff(t)
    period_s = float(np.median(steps[steps > 0])) if np.any(steps > 0) else 0.1
    idx = np.arange(n)
    sides = []
    for k in (-lag_samples, lag_samples):
        j = np.clip(idx + k, 0, n - 1)
        ok = (j != idx) & (seg[j] == seg) & (np.abs(t[j] - t - k * period_s) <= 0.5 * period_s)
        sides.append((j, ok))
    count = sum(ok.astype(float) for _, ok in sides)
    out = {}
    for col in columns:
        x = samples[col].to_numpy(dtype=float)
        total = sum(np.where(ok, x[j], 0.0) for j, ok in sides)
        out[col] = np.where(count > 0, total / np.maximum(count, 1.0), x)
    return out


def plane_positions(samples: pd.DataFrame, how: str, lag_samples: int) -> pd.DataFrame:
    """``samples`` with ``plane_speed_rpm`` and ``plane_torque_nm`` (:data:`PLANE_COLUMNS`):
    the logged operating point (``how = "sample"``) or its neighbours' (``"neighbours"``)."""
    cols = tuple(PLANE_COLUMNS)
    if how == "sample":
        values = {c: samples[c].to_numpy(dtype=float) for c in cols}
    else:
        values = neighbour_positions(samples, cols, lag_samples)
    return samples.assign(**{PLANE_COLUMNS[c]: values[c] for c in cols})
