"""The scale of the CAN vehicle speed against the GNSS speed, for the drive replay.

The CAN vehicle speed comes from the wheel speeds and a nominal rolling radius, so it is off
by the radius error: ±1-3 % is usual (a speedometer must not under-read). A replay driven by
that speed scales every term with it: the kinetic energy by (1+b)², the aerodynamic work by
about (1+b)³, the distance by (1+b); a −1 % bias made the replays of a campaign 2-4 % low on the
sample campaigns. The GNSS speed of the IMU/GNSS export (``speed_gnss_kmh``) has no such bias,
so the campaign's scale ``s = median(v_CAN / v_GNSS)`` over moving samples is estimated once
and the CAN speed is divided by it on every drive (the tyres, and so the bias, are the
campaign's; drives without a GNSS speed get the same scale). Plain numerics: no Kedro.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

SPEED_SCALE_DEFAULTS = {"method": "gnss", "min_speed_kmh": 20.0, "min_samples": 600,
                        "max_deviation": 0.05}
"""``replay.can_speed_scale`` defaults: ``method`` (``gnss`` | ``none``), the speed above which
samples count (km/h), the fewest samples for an estimate, and the largest |s − 1| taken as a
scale (beyond it: a unit or mapping error, named in the note, and nothing is applied)."""


def can_speed_scale(primary: pd.DataFrame, params: Mapping[str, Any] | None = None
                    ) -> tuple[float, str]:
    """``(s, note)``: the CAN speed's scale against the GNSS speed (dimensionless; 1 with a
    note saying why when none is estimated or applied). ``primary``: ``drives_primary``
    (``vehicle_speed_kmh``, ``speed_gnss_kmh`` in km/h, ``gap``)."""
    scale, note = estimate_can_speed_scale(primary, params)
    return (1.0 if scale is None else scale), note


def estimate_can_speed_scale(primary: pd.DataFrame, params: Mapping[str, Any] | None = None
                             ) -> tuple[float | None, str]:
    """:func:`can_speed_scale`, with None (instead of 1) when no scale is estimated."""
    p = {**SPEED_SCALE_DEFAULTS, **dict(params or {})}
    if p["method"] == "none":
        return None, "CAN speed used as logged (replay.can_speed_scale.method: none)"
    if p["method"] != "gnss":
        raise ValueError(f"replay.can_speed_scale.method must be gnss or none, got "
                         f"{p['method']!r} (conf/base/parameters_cycle_simulation.yml)")
    if "speed_gnss_kmh" not in primary or "vehicle_speed_kmh" not in primary:
        return None, "CAN speed used as logged: no GNSS speed in drives_primary to scale it by"
    can = primary["vehicle_speed_kmh"].to_numpy(float)
    gnss = primary["speed_gnss_kmh"].to_numpy(float)
    ok = np.isfinite(can) & np.isfinite(gnss) & (gnss >= float(p["min_speed_kmh"]))
    if "gap" in primary:
        ok &= ~primary["gap"].fillna(False).to_numpy(bool)
    n = int(ok.sum())
    if n < int(p["min_samples"]):
        return None, (f"CAN speed used as logged: {n} samples with a GNSS speed above "
                      f"{p['min_speed_kmh']:g} km/h (need {p['min_samples']})")
    scale = float(np.median(can[ok] / gnss[ok]))
    if abs(scale - 1.0) > float(p["max_deviation"]):
        return None, (f"CAN speed used as logged: it reads {100 * (scale - 1):+.1f} % against the "
                      f"GNSS speed, beyond max_deviation {100 * float(p['max_deviation']):g} % "
                      "(a unit or signal-mapping error? check vehicle_speed and the IMU export)")
    return scale, (f"CAN speed divided by {scale:.4f}: its median ratio to the GNSS speed over "
                   f"{n} samples above {p['min_speed_kmh']:g} km/h (the wheel-speed bias)")
