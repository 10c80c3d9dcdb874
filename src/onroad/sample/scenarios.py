"""Scenario builders: the data-collection drives of the seed study (section 3.2, Table 3.3) as
lists of :class:`~onroad.sample.simulate.Phase`.

- ``coastdown``: accelerate, shift to neutral and coast in split runs (163 -> 90 km/h and
  102 -> 15 km/h), one pair per road direction, turning round between pairs; optional spoiled
  runs (a steering manoeuvre or a brake tap the pipelines must reject).
- ``cruise``: cruise-control constant-speed holds at each speed, out and back.
- ``mixed``: everyday driving in city / rural / highway bands with random pedal, hold and
  braking episodes and full-pedal launches, covering each gear's speed-torque range in
  motoring and regeneration.
- ``shift_passes``: steady accelerations at distinct pedal positions until the upshift, then
  steady decelerations with and without brake until the downshift.
"""

from __future__ import annotations

import numpy as np

from onroad.sample.errors import SampleError
from onroad.sample.sim_model import Phase


def _stop_and_turn(rng: np.random.Generator) -> list[Phase]:
    return [
        Phase("speed", target_kmh=0.0, decel_mps2=float(rng.uniform(1.5, 2.5)), label="brake"),
        Phase("standstill", duration_s=float(rng.uniform(8, 20)), label="standstill"),
        Phase("turn"),
    ]


def coastdown_phases(rng: np.random.Generator, pairs: int, spoil: list[str],
                     suspension: str, span: float = 1.0) -> list[Phase]:
    """``pairs`` direction pairs of split coastdowns (163 -> 90 and 102 -> 15 km/h), each pair
    one run set out and one back over the same stretch (so grade and wind largely cancel, as in
    SAE J2263), then one extra run per ``spoil`` event (``steering`` | ``brake``: a lane change
    or a brake tap in the middle of a 125 -> 45 km/h coast that the pipelines must reject)."""
    ph: list[Phase] = [Phase("standstill", duration_s=float(rng.uniform(10, 25)),
                             label="standstill")]
    for k in range(pairs):
        for _direction in (1, -1):
            for v_start, v_end in ((163.0, 90.0), (102.0, 15.0)):
                v_lo = v_start - span * (v_start - v_end)
                ph.append(Phase("speed", target_kmh=v_start,
                                accel_mps2=float(rng.uniform(1.2, 2.2)), label="accelerate"))
                ph.append(Phase("cruise", target_kmh=v_start, duration_s=float(rng.uniform(3, 6))))
                ph.append(Phase("coast", end_kmh=v_lo, label="coastdown",
                                meta={"suspension": suspension, "spoiled": None, "pair": k}))
            ph.extend(_stop_and_turn(rng))
    for event in spoil:
        ph.append(Phase("speed", target_kmh=125.0, accel_mps2=1.5, label="accelerate"))
        ph.append(Phase("cruise", target_kmh=125.0, duration_s=3.0))
        coast = Phase("coast", end_kmh=125.0 - span * 80.0, label="coastdown",
                      meta={"suspension": suspension, "spoiled": event, "pair": None})
        if event == "steering":  # a lane change: one steering sine of 1.5-3.5 m/s^2 peak
            coast.steer_at_s = float(rng.uniform(15, 40)) * span
            coast.steer_ay_mps2 = float(rng.uniform(1.5, 3.5))
        elif event == "brake":
            coast.brake_at_s = float(rng.uniform(15, 40)) * span
        else:
            raise SampleError(f"sample_data coastdown spoil event {event!r}: use steering or brake")
        ph.append(coast)
    ph.extend(_stop_and_turn(rng))
    return ph


def cruise_phases(rng: np.random.Generator, speeds_kmh: list[float], hold_s: float,
                  suspension: str, span: float = 1.0) -> list[Phase]:
    """Cruise-control holds at each speed, first out (ascending), then back (descending);
    ``span`` < 1 (small ``scale``) shortens the warm-up and the holds."""
    ph: list[Phase] = [Phase("standstill", duration_s=10.0, label="standstill"),
                       # warm-up (tyres, drivetrain) before the measurement, as test procedures ask
                       Phase("speed", target_kmh=100.0, accel_mps2=1.5, label="accelerate"),
                       Phase("cruise", target_kmh=100.0, duration_s=180.0 * span, label="warmup")]
    for seq in (sorted(speeds_kmh), sorted(speeds_kmh, reverse=True)):
        for v in seq:
            ph.append(Phase("speed", target_kmh=float(v), accel_mps2=1.0, decel_mps2=0.8,
                            label="accelerate"))
            ph.append(Phase("cruise", target_kmh=float(v),
                            duration_s=float(hold_s * span + rng.uniform(0, 5)),
                            label="cruise", meta={"suspension": suspension,
                                                  "set_speed_kmh": float(v)}))
        ph.extend(_stop_and_turn(rng))
    return ph


def mixed_phases(rng: np.random.Generator, duration_s: float, road: str) -> list[Phase]:
    """Everyday driving of about ``duration_s`` seconds (the phases are generated, the exact
    duration follows from the simulation)."""
    bands = [(0.0, 55.0), (35.0, 100.0), (80.0, 160.0 if road == "country" else 220.0)]
    ph: list[Phase] = [Phase("standstill", duration_s=5.0, label="standstill")]
    t_est = 0.0
    v = 0.0
    b = 0
    while t_est < duration_s:
        lo, hi = bands[b % len(bands)]
        b += 1
        t_band = float(rng.uniform(80, 140))
        t_end = t_est + t_band
        if lo == 0.0:  # a launch from standstill, sometimes at full pedal
            ph.append(Phase("pedal", pedal_pct=float(rng.choice([40, 70, 100])),
                            end_kmh=float(rng.uniform(35, 55)), label="mixed"))
            v = 45.0
        while t_est < t_end:
            u = rng.uniform()
            if (v < lo + 5 or (u < 0.4 and v < hi - 10)) and rng.uniform() < 0.4:
                tgt = float(min(hi, v + rng.uniform(15, 45)))  # a steady pedal position
                ph.append(Phase("pedal", pedal_pct=float(rng.uniform(20, 100)), end_kmh=tgt,
                                after_shift_s=float(rng.uniform(2, 6)), label="mixed"))
                t_est += (tgt - v) / 3.6 / 2.0 + 1.0
                v = tgt
            elif v < lo + 5 or (u < 0.4 and v < hi - 10):
                tgt = float(rng.uniform(max(v + 5, lo), hi))
                acc = float(rng.choice([0.5, 1.0, 1.8, 2.8, 4.0]))
                ph.append(Phase("speed", target_kmh=tgt, accel_mps2=acc, label="mixed"))
                t_est += (tgt - v) / 3.6 / acc + 1.0
                v = tgt
            elif u < 0.6:
                hold = float(rng.uniform(4, 15))
                ph.append(Phase("cruise", target_kmh=v, duration_s=hold, label="mixed"))
                t_est += hold
            else:
                tgt = float(rng.uniform(lo, max(lo + 1, v - 8)))
                if (lo == 0.0 and rng.uniform() < 0.35) or tgt < 8.0:
                    tgt = 0.0
                dec = float(rng.choice([0.4, 0.9, 1.6, 2.5, 3.5]))
                ph.append(Phase("speed", target_kmh=tgt, decel_mps2=dec, label="mixed"))
                t_est += (v - tgt) / 3.6 / dec + 1.0
                v = tgt
                if tgt == 0.0:
                    st = float(rng.uniform(3, 12))
                    ph.append(Phase("standstill", duration_s=st, label="standstill"))
                    ph.append(Phase("pedal", pedal_pct=float(rng.choice([25, 50, 80, 100])),
                                    end_kmh=float(rng.uniform(25, 50)), label="mixed"))
                    t_est += st + 6.0
                    v = 35.0
    ph.append(Phase("speed", target_kmh=0.0, decel_mps2=1.5, label="brake"))
    ph.append(Phase("standstill", duration_s=8.0, label="standstill"))
    return ph


def shift_pass_phases(rng: np.random.Generator, passes: int, max_speed_kmh: float) -> list[Phase]:
    """Gear-change test passes: steady acceleration at a pedal position (spread over 15-100 %)
    until the upshift (+2 s), then steady deceleration - alternately free (lift-off) and with the
    brake at 1-2.5 m/s^2 - until the downshift (+1.5 s)."""
    ph: list[Phase] = [Phase("standstill", duration_s=8.0, label="standstill"),
                       Phase("speed", target_kmh=30.0, accel_mps2=1.5, label="accelerate")]
    pedals = np.linspace(15.0, 100.0, passes)
    rng.shuffle(pedals)
    for k, p in enumerate(pedals):
        ph.append(Phase("pedal", pedal_pct=float(p), end_kmh=max_speed_kmh, after_shift_s=2.0,
                        label="shift_accel", meta={"pedal_pct": round(float(p), 1)}))
        braking = k % 2 == 1
        ph.append(Phase("decel", brake=braking,
                        decel_mps2=float(rng.uniform(1.0, 2.5)) if braking else 0.3,
                        end_kmh=float(rng.uniform(18, 32)), after_shift_s=1.5,
                        label="shift_decel", meta={"braking": braking}))
        if k % 6 == 5:
            ph.extend(_stop_and_turn(rng))
            ph.append(Phase("speed", target_kmh=30.0, accel_mps2=1.5, label="accelerate"))
    ph.append(Phase("speed", target_kmh=0.0, decel_mps2=1.5, label="brake"))
    ph.append(Phase("standstill", duration_s=8.0, label="standstill"))
    return ph


SPAN_MIN = 0.25
"""Shortest share of a coastdown run's speed band / a cruise hold at a small ``scale``."""


def template_count(value, rng: np.random.Generator) -> int:
    """A template count: an integer, or ``[lo, hi]`` drawn uniformly (inclusive)."""
    if isinstance(value, (list, tuple)):
        return int(rng.integers(int(value[0]), int(value[1]) + 1))
    return int(value)


def with_charging_stop(phases: list[Phase], stop: dict | None) -> list[Phase]:
    """``phases`` with a charging stop in the middle (``stop``: ``duration_s``, s, and
    ``power_w``, W, into the battery; None: unchanged): braking to standstill, then a standstill
    labelled ``charging`` during which a charger feeds the battery, as a logger that keeps
    recording at a charging station or a wallbox records it."""
    if not stop:
        return phases
    duration, power = float(stop["duration_s"]), float(stop["power_w"])
    if duration <= 0 or power <= 0:
        raise SampleError(f"sample_data charging_stop needs duration_s > 0 and power_w > 0, "
                          f"got {stop!r}")
    mid = len(phases) // 2
    return [*phases[:mid],
            Phase("speed", target_kmh=0.0, decel_mps2=1.5, label="brake"),
            Phase("standstill", duration_s=duration, label="charging",
                  meta={"charging_power_w": power}),
            *phases[mid:]]


def build_phases(rng: np.random.Generator, spec: dict, scale_reps: float,
                 max_speed_gear1_kmh: float) -> list[Phase]:
    """Phases of one drive template ``spec`` (a preset ``campaign.drives`` entry); repetition
    counts (``pairs``, ``passes``: a number or [lo, hi]) are multiplied by ``scale_reps`` (at
    least one) unless the template says ``exact: true``; below 1 it also shortens coastdown
    runs and cruise holds (to at least :data:`SPAN_MIN` of their full length)."""
    kind = spec["kind"]
    factor = 1.0 if spec.get("exact") else scale_reps
    span = min(1.0, max(factor, SPAN_MIN))  # small scale: shorter coast runs and holds

    def rep(n) -> int:
        return max(1, int(round(template_count(n, rng) * factor)))

    susp = spec.get("suspension", "auto")
    if kind == "coastdown":
        return coastdown_phases(rng, rep(spec.get("pairs", 2)), list(spec.get("spoil", [])), susp,
                                span)
    if kind == "cruise":
        return cruise_phases(rng, list(spec["speeds_kmh"]), float(spec.get("hold_s", 70)), susp,
                             span)
    if kind == "mixed":
        phases = mixed_phases(rng, float(spec.get("duration_s", 400)) * max(factor, 0.05),
                              spec.get("road", "country"))
        return with_charging_stop(phases, spec.get("charging_stop"))
    if kind == "shift_passes":
        return shift_pass_phases(rng, rep(spec.get("passes", 16)), max_speed_gear1_kmh)
    raise SampleError(
        f"sample_data campaign.drives: unknown kind {kind!r}; use coastdown, cruise, mixed or "
        "shift_passes"
    )
