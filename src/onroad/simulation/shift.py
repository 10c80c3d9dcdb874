"""Gear selection with hysteresis from an estimated or reference shift strategy.

Seed study sections 3.3.3 and 5.3: the upshift (gear 1 -> 2) is a boundary polyline in the
vehicle-speed / motor-torque plane (the gear-1 domain lies on its low-speed side); the downshift
follows its own rule, mainly the vehicle speed: when decelerating freely the vehicle shifts down
at ``free_deceleration_speed_kmh``, with the brake applied at ``braking_speed_kmh`` (the seed:
54 km/h, delayed by braking). A ``down`` polyline (the results contract and the reference write
the free-deceleration speed as a vertical ``down`` line) replaces the free-deceleration speed
where given: without brake, a point on its low-speed side shifts down. Between the upshift and
the downshift boundaries the gear is held: that is the hysteresis. A mode that holds one gear
(``hold_gear``, e.g. range mode in gear 2) never shifts.

A boundary is evaluated with the motor torque of the gear being left (gear 1 for an upshift,
gear 2 for a downshift), which is how shift events are recorded on the road. The polyline is
extended vertically beyond its lowest and highest torque, so every operating point (including
negative torque) has a side. Only one- and two-gear drivetrains are supported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd


class ShiftStrategyError(ValueError):
    """A shift strategy that cannot be used (missing boundary, too many gears, bad table)."""


_BIG_NM = 1.0e9


def left_of_polyline(speed_kmh, torque_nm, poly_speed_kmh, poly_torque_nm) -> np.ndarray:
    """True where the point (speed, torque) lies on the low-speed side of the boundary polyline.

    Ray casting along +speed: an odd number of crossings means the point is left of the curve.
    The polyline is extended vertically from its lowest-torque end down and its highest-torque
    end up, so it separates the whole plane.
    """
    ps = np.asarray(poly_speed_kmh, dtype=float)
    pt = np.asarray(poly_torque_nm, dtype=float)
    if ps.size < 2:
        raise ShiftStrategyError(f"a boundary polyline needs at least two points, has {ps.size}")
    first, last = (-_BIG_NM, _BIG_NM) if pt[0] <= pt[-1] else (_BIG_NM, -_BIG_NM)
    ps = np.concatenate([[ps[0]], ps, [ps[-1]]])
    pt = np.concatenate([[first], pt, [last]])
    v = np.asarray(speed_kmh, dtype=float)[:, None]
    t = np.asarray(torque_nm, dtype=float)[:, None]
    t1, t2 = pt[:-1][None, :], pt[1:][None, :]
    s1, s2 = ps[:-1][None, :], ps[1:][None, :]
    straddle = (t1 <= t) & (t < t2) | (t2 <= t) & (t < t1)
    with np.errstate(divide="ignore", invalid="ignore"):
        vx = s1 + (t - t1) * (s2 - s1) / (t2 - t1)
    crossings = np.sum(straddle & (vx > v), axis=1)
    return (crossings % 2) == 1


@dataclass(frozen=True)
class ShiftStrategy:
    """Shift strategy of a two-gear drivetrain for one drive mode.

    Attributes:
        up_speed_kmh, up_torque_nm: upshift boundary polyline (km/h, N m), points in order.
        down_speed_kmh, down_torque_nm: optional kick-down boundary polyline, or empty.
        free_deceleration_speed_kmh: downshift speed without brake, km/h (None: not given).
        braking_speed_kmh: downshift speed with brake, km/h (None: same as free deceleration).
        fallback_hysteresis_kmh: used only when no downshift rule or polyline is given: shift
            down when the point is this far on the gear-1 side of the upshift boundary.
        source: where the strategy came from (for the outputs).
        hold_gear: a mode that never shifts (e.g. range mode in gear 2); boundaries ignored.
    """

    up_speed_kmh: np.ndarray
    up_torque_nm: np.ndarray
    down_speed_kmh: np.ndarray
    down_torque_nm: np.ndarray
    free_deceleration_speed_kmh: float | None = None
    braking_speed_kmh: float | None = None
    fallback_hysteresis_kmh: float = 5.0
    source: str = ""
    hold_gear: int | None = None

    @classmethod
    def holding(cls, gear: int, source: str = "") -> "ShiftStrategy":
        """A strategy that holds ``gear`` (1-based) all the time."""
        e = np.empty(0)
        return cls(e, e, e, e, hold_gear=int(gear), source=source)

    @classmethod
    def from_tables(
        cls,
        boundary: pd.DataFrame | None,
        downshift_rule: dict | None = None,
        drive_mode: str | None = None,
        fallback_hysteresis_kmh: float = 5.0,
        source: str = "",
    ) -> "ShiftStrategy":
        """From a boundary table (``direction`` up|down, ``vehicle_speed_kmh``,
        ``motor_torque_nm``; optionally ``drive_mode``, filtered to ``drive_mode``) and a
        downshift rule dict (``free_deceleration_speed_kmh``, ``braking_speed_kmh``)."""
        if boundary is None or len(boundary) == 0:
            raise ShiftStrategyError(
                f"shift strategy {source or drive_mode!r}: no boundary table; a two-gear "
                "vehicle needs at least the upshift polyline"
            )
        need = {"direction", "vehicle_speed_kmh", "motor_torque_nm"}
        missing = need - set(boundary.columns)
        if missing:
            raise ShiftStrategyError(
                f"shift strategy {source!r}: boundary table lacks columns {sorted(missing)} "
                f"(has {list(boundary.columns)})"
            )
        b = boundary
        if drive_mode is not None and "drive_mode" in b.columns:
            b = b[b["drive_mode"].astype(str) == str(drive_mode)]
        direction = b["direction"].astype(str).str.lower()
        up, down = b[direction == "up"], b[direction == "down"]
        if len(up) < 2:
            raise ShiftStrategyError(
                f"shift strategy {source!r} (mode {drive_mode!r}): the upshift polyline needs at "
                f"least two points, has {len(up)}"
            )
        rule = dict(downshift_rule or {})

        def _f(key: str) -> float | None:
            val = rule.get(key)
            return None if val is None or not np.isfinite(float(val)) else float(val)

        free = _f("free_deceleration_speed_kmh")
        braking = _f("braking_speed_kmh")
        return cls(
            up["vehicle_speed_kmh"].to_numpy(float),
            up["motor_torque_nm"].to_numpy(float),
            down["vehicle_speed_kmh"].to_numpy(float) if len(down) >= 2 else np.empty(0),
            down["motor_torque_nm"].to_numpy(float) if len(down) >= 2 else np.empty(0),
            free,
            braking if braking is not None else free,
            float(fallback_hysteresis_kmh),
            source,
        )

    @property
    def has_downshift_rule(self) -> bool:
        return self.free_deceleration_speed_kmh is not None or self.down_speed_kmh.size >= 2


def select_gears(
    speed_kmh,
    torque_by_gear_nm: np.ndarray,
    motor_speed_by_gear_rpm: np.ndarray,
    braking,
    strategy: ShiftStrategy | None,
    max_motor_speed_rpm: float = np.inf,
    initial_gear: int = 1,
) -> np.ndarray:
    """Gear (1-based) per time step.

    Args:
        speed_kmh: vehicle speed per step, km/h.
        torque_by_gear_nm: motor torque per step if in gear g, shape (n_gears, n), N m.
        motor_speed_by_gear_rpm: motor speed per step if in gear g, shape (n_gears, n), 1/min.
        braking: bool per step, True while the brake is applied (downshift rule).
        strategy: the shift strategy; ignored (gear 1 always) for a single-speed drivetrain.
        max_motor_speed_rpm: gear 1 is left when its motor speed would exceed this, 1/min.
        initial_gear: gear at the first step.
    """
    torque = np.atleast_2d(np.asarray(torque_by_gear_nm, dtype=float))
    rpm = np.atleast_2d(np.asarray(motor_speed_by_gear_rpm, dtype=float))
    n_gears, n = torque.shape
    if n_gears == 1:
        return np.ones(n, dtype=np.int64)
    if n_gears > 2:
        raise ShiftStrategyError(
            f"{n_gears} gears: only one- and two-gear drivetrains are supported by the shift "
            "strategy model (a boundary per gear pair would be needed)"
        )
    if strategy is None:
        raise ShiftStrategyError("a two-gear vehicle needs a shift strategy; none was given")
    v = np.asarray(speed_kmh, dtype=float)
    brk = np.asarray(braking, dtype=bool)
    if strategy.hold_gear is not None:
        return np.full(n, min(max(int(strategy.hold_gear), 1), n_gears), dtype=np.int64)
    up_side = ~left_of_polyline(v, torque[0], strategy.up_speed_kmh, strategy.up_torque_nm)
    up_side |= rpm[0] > max_motor_speed_rpm
    if strategy.down_speed_kmh.size >= 2:
        free = left_of_polyline(v, torque[1], strategy.down_speed_kmh, strategy.down_torque_nm)
    elif strategy.free_deceleration_speed_kmh is not None:
        free = v < strategy.free_deceleration_speed_kmh
    else:  # no rule at all: a fixed band below the upshift boundary
        free = left_of_polyline(
            v + strategy.fallback_hysteresis_kmh,
            torque[0],
            strategy.up_speed_kmh,
            strategy.up_torque_nm,
        )
    if strategy.braking_speed_kmh is not None:
        down = np.where(brk, v < strategy.braking_speed_kmh, free)
    else:
        down = free
    down &= rpm[0] <= max_motor_speed_rpm
    gears = np.empty(n, dtype=np.int64)
    gear = int(initial_gear)
    for i in range(n):  # sequential by nature: the gear held depends on the history
        if gear == 1 and up_side[i]:
            gear = 2
        elif gear == 2 and down[i]:
            gear = 1
        gears[i] = gear
    return gears
