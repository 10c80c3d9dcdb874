"""Settings the cycle runs and the replay share: road load per suspension level, the
regeneration power limit, the mass the campaign was driven at, the road loads a replayed
drive uses at its own conditions."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import pandas as pd

from onroad.rlc.reference import mass_during_test_kg
from onroad.simulation.conditions import drive_ambient
from onroad.simulation.parameter_sets import road_load_from


def level_road_loads(estimated: Mapping[str, Any],
                     sources: Sequence[str] = ("coastdown", "constant_speed")) -> dict[str, Any]:
    """Per suspension level (and ``fixed_level``) the best estimated road load: coastdown,
    else constant speed. The replay applies it wherever a drive logs that level."""
    from onroad.cases import FIXED_LEVEL, SUSPENSION_LEVELS

    models = estimated.get("road_load") or {}
    out = {}
    for level in (*SUSPENSION_LEVELS, FIXED_LEVEL):
        for method in sources:
            if (method, level) in models:
                out[level] = road_load_from(models[(method, level)], f"road load {method} {level}")
                break
    return out


def regen_limit(block: dict[str, Any], vehicle: Mapping[str, Any],
                campaign_cases: Mapping[str, Any] | None) -> tuple[dict[str, Any], str]:
    """The regeneration block with its power limit resolved, and where the limit came from.

    ``max_power_w: vehicle`` takes vehicle.yml ``max_regen_power_kw``; without it the
    campaign's own 99.5th percentile of the regenerative motor power
    (``campaign_cases.regen_power_p995_w``); without regeneration in the data, no limit. A
    number is used as given (W)."""
    value = block.get("max_power_w")
    if value != "vehicle":
        return block, "conf"
    if vehicle.get("max_regen_power_kw") is not None:
        return {**block, "max_power_w": 1000.0 * float(vehicle["max_regen_power_kw"])}, "vehicle.yml"
    observed = (campaign_cases or {}).get("regen_power_p995_w")
    if observed:
        return {**block, "max_power_w": float(observed)}, "campaign (99.5th percentile)"
    return {**block, "max_power_w": None}, "none (no regeneration in the data)"


def level_reference_road_loads(estimated: Mapping[str, Any],
                               sources: Sequence[str] = ("coastdown", "constant_speed")
                               ) -> dict[str, Any]:
    """Per suspension level the same estimate as :func:`level_road_loads`, at reference
    conditions (:class:`onroad.simulation.conditions.ReferenceRoadLoad`), where the estimate
    carries a ``reference_conditions`` block; levels without one are left out."""
    from onroad.cases import FIXED_LEVEL, SUSPENSION_LEVELS
    from onroad.simulation.conditions import reference_road_load

    models = estimated.get("road_load") or {}
    out = {}
    for level in (*SUSPENSION_LEVELS, FIXED_LEVEL):
        for method in sources:
            if (method, level) in models:
                ref = reference_road_load(models[(method, level)])
                if ref is not None:
                    out[level] = ref
                break
    return out


def driven_mass(vehicle: Mapping[str, Any]) -> tuple[float, str]:
    """The mass the campaign's drives were driven at, kg, and a note: m_av, the mean of
    vehicle.yml's weighings before and after the campaign (``test_mass_before_kg`` /
    ``test_mass_after_kg``, :func:`onroad.rlc.reference.mass_during_test_kg`, as the road-load
    pipelines use it), else ``test_mass_kg``. The cycles are simulated at the test mass TM;
    a replay reproduces the campaign's own drives, whose inertial and climbing forces are those
    of m_av (2-3 % above TM on the sample campaigns, where TM made every acceleration short
    and the loss fit took the difference up as a torque gain)."""
    m_av = mass_during_test_kg(vehicle)
    weighed = any(vehicle.get(k) is not None for k in ("test_mass_before_kg",
                                                       "test_mass_after_kg"))
    source = ("the weighings before/after the campaign" if weighed else
              "test_mass_kg (no weighing in vehicle.yml: the drives' own mass is assumed to be TM)")
    return m_av, f"drives replayed at {m_av:.1f} kg, from {source}"


@dataclass(frozen=True)
class DriveRoadLoads:
    """The estimated road loads a drive is replayed with: per level as driven (``levels``) and
    at reference conditions (``reference``), the runs' own models at reference conditions
    (``run_reference``), and ``mode``: ``drive`` (take the reference-condition models to each
    drive's ambient conditions where possible) or ``as_driven``."""

    levels: Mapping[str, Any]
    reference: Mapping[str, Any]
    run_reference: Mapping[str, Any]
    mode: str = "drive"

    def for_drive(self, d: pd.DataFrame, run: str, default: Any) -> tuple[dict, Any, str]:
        """Level models, the run's default model and a note for one drive's rows ``d``."""
        if self.mode != "drive" or not (self.reference or self.run_reference.get(run)):
            return dict(self.levels), default, "as driven (no reference-conditions estimate)"
        t, p = drive_ambient(d["ambient_temperature_c"].to_numpy(float)
                             if "ambient_temperature_c" in d else None,
                             d["ambient_pressure_kpa"].to_numpy(float)
                             if "ambient_pressure_kpa" in d else None)
        levels = dict(self.levels)
        n_done = 0
        for level, ref in self.reference.items():
            at = ref.at(t, p)
            if at is not None:
                levels[level], n_done = at, n_done + 1
        run_ref = self.run_reference.get(run)
        run_at = run_ref.at(t, p) if run_ref is not None else None
        if n_done == 0 and run_at is None:
            return dict(self.levels), default, "as driven (the drive has no ambient values)"
        where = "" if t is None else f" {t:.1f} degC"
        where += "" if p is None else f" {p:.1f} kPa"
        return levels, run_at if run_at is not None else default, f"at the drive's ambient{where}"
