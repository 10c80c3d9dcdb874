"""Which parameters the cycle simulation and the replay use: the best estimate available.

One run per drive mode the campaign drove (``campaign_cases``). For each run and parameter:

* **road load**: a coastdown estimate (the mode's auto-levelling compound, else its levels'
  estimates composed by speed, else the level the mode drives at, else ``fixed_level``), else a
  constant-speed estimate (the levels composed by speed, else the mode's level, else
  ``fixed_level``, else ``all_levels``), else the laboratory reference, else the run is skipped;
  the reference set's road load is the laboratory's entry for the mode, else, for a mode that
  changes level with speed, its levels composed by speed (:func:`composed_reference`), else
  the level it drives at;
* **efficiency maps** (per gear and direction) and **shift strategy**: the estimate, else the
  reference, else the run is skipped (a missing regenerative map is the motoring map mirrored,
  a mode that holds a gear needs no strategy).

Every choice is a row of ``inputs_used`` (run, parameter, parameter set, source, case, note), so
a result always says what it rests on. Plain functions: data in, data out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from onroad.cases import ALL_LEVELS, FIXED_LEVEL, CaseRegistry, compound_name
from onroad.estimation import ESTIMATED
from onroad.pipelines.cycle_simulation.composition import (
    COMPOSED,
    at_reference_conditions,
    composed_estimate,
    composed_reference,
)

INPUTS_USED_COLUMNS = ("run", "drive_mode", "parameter", "parameter_set", "source", "case", "note")
ROAD_LOAD_SOURCES = ("coastdown", "constant_speed", "reference")


class EstimateLinks:
    """The estimates of the other pipelines a cycle simulation may read, by case (the links
    of :mod:`onroad.cases`, declared once): ``inputs`` are the dataset names in node-input
    order, ``collect(*values)`` gathers them into one dict."""

    def __init__(self, registry: CaseRegistry) -> None:
        self.links: list[tuple[str, Any, str]] = []
        for case in registry.road_load_cases():
            self.links.append(("road_load", (case.method, case.name), case.dataset("road_load")))
        for case in registry.cases("efficiency_map"):
            key = (int(case.selector["gear"]), str(case.selector["direction"]))
            self.links.append(("map", key, case.dataset("efficiency_map")))
            self.links.append(("map_status", key, case.dataset("status")))
        for case in registry.cases("gear_strategy"):
            self.links.append(("shift_boundary", case.name, case.dataset("shift_boundary")))
            self.links.append(("downshift_rule", case.name, case.dataset("downshift_rule")))

    @property
    def inputs(self) -> list[str]:
        return [ds for _, _, ds in self.links]

    def node_function(self):
        links = list(self.links)

        def collect_estimated_parameters(campaign_cases: Mapping[str, Any], *values: Any) -> dict:
            """The estimates of every case that was estimated: ``road_load`` {(method, case):
            model}, ``motoring`` / ``regen`` {gear: table}, ``shift_boundary`` {mode: table},
            ``downshift_rule`` {mode: rule}; cases that were not estimated are left out."""
            return collect(links, values)

        return collect_estimated_parameters


def collect(links: Sequence[tuple[str, Any, str]], values: Sequence[Any]) -> dict[str, Any]:
    out: dict[str, dict] = {"road_load": {}, "motoring": {}, "regen": {}, "shift_boundary": {},
                            "downshift_rule": {}}
    status: dict[Any, Any] = {}
    for (kind, key, _), value in zip(links, values):
        if kind == "map_status":
            status[key] = value
    for (kind, key, _), value in zip(links, values):
        if kind == "road_load" and isinstance(value, Mapping) and value.get("status") == ESTIMATED:
            out["road_load"][key] = dict(value)
        elif kind == "map":
            ok = (status.get(key) or {}).get("status") == ESTIMATED
            if ok and isinstance(value, pd.DataFrame) and len(value):
                out[key[1]][key[0]] = value
        elif kind == "shift_boundary" and isinstance(value, pd.DataFrame) and len(value):
            out["shift_boundary"][key] = value
        elif kind == "downshift_rule" and isinstance(value, Mapping):
            if value.get("status") == ESTIMATED:
                out["downshift_rule"][key] = dict(value)
    return out


def _level_order(facts: Mapping[str, Any]) -> list[str]:
    """The levels a drive mode uses, the dominant first, then ``fixed_level``."""
    levels = [facts.get("dominant_level")]
    levels += [b.get("level") for b in facts.get("levels_by_speed") or []]
    out = [lv for lv in dict.fromkeys(levels) if lv]
    return [*out, FIXED_LEVEL]


def road_load_candidates(mode: str, facts: Mapping[str, Any]) -> list[tuple[str, str]]:
    """(method, case) in order of preference for drive mode ``mode``: the coastdown compound,
    the coastdown levels composed by speed (an auto-levelling mode, :data:`COMPOSED`), the
    mode's coastdown levels, then the same for constant speed, then ``all_levels``."""
    levels = _level_order(facts)
    out = [("coastdown", compound_name(mode)), ("coastdown", COMPOSED),
           *(("coastdown", lv) for lv in levels)]
    out += [("constant_speed", COMPOSED), *(("constant_speed", lv) for lv in levels),
            ("constant_speed", ALL_LEVELS)]
    return out


def reference_road_load(reference: Mapping[str, Any], mode: str,
                        facts: Mapping[str, Any]) -> tuple[str, Any]:
    """Drive mode ``mode``'s model in ``reference/road_load.yml``: its own entry or its
    compound's, else its levels composed by speed (:func:`composed_reference`, with the campaign
    facts' ``levels_by_speed``: an auto-levelling mode), else the first of its levels
    (:func:`_level_order`); the only model when there is just one; else (``""``, None)."""
    models = dict((reference or {}).get("road_load") or {})
    for name in (mode, compound_name(mode)):
        if name in models:
            return name, models[name]
    composed = composed_reference(models, facts.get("levels_by_speed") or [])
    if composed is not None:
        return composed
    for name in _level_order(facts):
        if name in models:
            return name, models[name]
    if len(models) == 1:
        return next(iter(models.items()))
    return "", None


def _row(run: str, parameter: str, pset: str, source: str, case: str, note: str = "") -> dict:
    return {"run": run, "drive_mode": run, "parameter": parameter, "parameter_set": pset,
            "source": source, "case": case, "note": note}


def valid_range_note(model: Mapping[str, Any]) -> str:
    """The speed range with data of an estimate (``v_min_kmh`` .. ``v_max_kmh``), said where the
    simulation uses it: a cycle leaving that range runs on the extrapolated curve."""
    lo, hi = model.get("v_min_kmh"), model.get("v_max_kmh")
    if lo is None or hi is None:
        return ""
    return (f"valid {float(lo):.0f}-{float(hi):.0f} km/h (speeds with data); outside it the "
            "curve is extrapolated")


def choose_road_load(mode: str, facts: Mapping[str, Any], estimated: Mapping[str, Any],
                     reference: Mapping[str, Any],
                     sources: Sequence[str] = ROAD_LOAD_SOURCES,
                     at_reference: bool = True) -> tuple[dict, list[dict]]:
    """The estimated-set and reference-set road load of a run, with the rows saying which.
    ``at_reference``: an estimate's coefficients at reference conditions where it has them
    (:func:`at_reference_conditions`), else as driven."""
    models = estimated.get("road_load") or {}
    bands = facts.get("levels_by_speed") or []
    picked, rows = None, []
    for source in sources:
        if source == "reference":
            name, model = reference_road_load(reference, mode, facts)
            if model is not None:
                picked = model
                rows.append(_row(mode, "road_load", "estimated", "reference", f"reference:{name}",
                                 "no on-road estimate for this mode: the reference is used"))
            break
        for method, case in road_load_candidates(mode, facts):
            if method != source:
                continue
            if case == COMPOSED:
                composed = composed_estimate(models, method, bands, at_reference)
                if composed is None:
                    continue
                label, picked, note = composed
            elif (method, case) in models:
                picked, note = models[(method, case)], ""
                if at_reference:
                    picked, note = at_reference_conditions(picked)
                label = f"rlc_{method}.{case}"
            else:
                continue
            note = "; ".join(x for x in (note or "as driven", valid_range_note(picked)) if x)
            rows.append(_row(mode, "road_load", "estimated", method, label, note))
            break
        if picked is not None:
            break
    if picked is None:
        rows.append(_row(mode, "road_load", "estimated", "none", "",
                         "no road-load estimate and no reference: the run is skipped"))
    name, ref = reference_road_load(reference, mode, facts)
    rows.append(_row(mode, "road_load", "reference", "reference" if ref is not None else "none",
                     f"reference:{name}" if ref is not None else "",
                     "" if ref is not None else "no reference road load for this mode"))
    return {"estimated": picked, "reference": ref}, rows


def choose_maps(mode: str, n_gears: int, estimated: Mapping[str, Any],
                reference: Mapping[str, Any]) -> tuple[dict, list[dict]]:
    """Motoring and regenerative maps per gear for the estimated set (estimate, else reference)
    and the reference set, with the rows saying which."""
    ref_maps = {int(g): t for g, t in ((reference or {}).get("efficiency") or {}).items()}
    est = {"motoring": {}, "regen": {}}
    rows = []
    for gear in range(1, n_gears + 1):
        for direction in ("motoring", "regen"):
            table = (estimated.get(direction) or {}).get(gear)
            what = f"efficiency_map gear{gear} {direction}"
            if table is not None:
                est[direction][gear] = table
                rows.append(_row(mode, what, "estimated", "estimated",
                                 f"efficiency_map.gear{gear}_{direction}"))
            elif direction == "motoring" and gear in ref_maps:
                est[direction][gear] = ref_maps[gear]
                rows.append(_row(mode, what, "estimated", "reference",
                                 f"reference:efficiency_gear{gear}",
                                 "not estimated from the campaign: the dynamometer map is used"))
            else:
                rows.append(_row(mode, what, "estimated", "none", "",
                                 "regenerative map: the motoring map mirrored"
                                 if direction == "regen" else "no map: the run is skipped"))
    return {"estimated": est, "reference": {"motoring": ref_maps, "regen": {}}}, rows


def choose_shift_strategy(mode: str, facts: Mapping[str, Any], n_gears: int,
                          estimated: Mapping[str, Any],
                          reference: Mapping[str, Any]) -> tuple[dict, list[dict]]:
    """Shift boundary and downshift rule of the estimated set (estimate, else reference) and the
    reference set; ``hold_gear`` when the mode holds one gear."""
    if n_gears < 2:
        return {"hold_gear": None, "estimated": {}, "reference": {}}, []
    hold = facts.get("holds_gear")
    if hold is not None:
        row = _row(mode, "shift_strategy", "estimated", "campaign", "campaign_cases",
                   f"the mode holds gear {hold}")
        return {"hold_gear": int(hold), "estimated": {}, "reference": {}}, [row]
    ref_table = (reference or {}).get("shift_strategy")
    if isinstance(ref_table, pd.DataFrame) and "drive_mode" in ref_table:
        ref_table = ref_table[ref_table["drive_mode"].astype(str) == mode]
        ref_table = ref_table if len(ref_table) else None
    boundary = (estimated.get("shift_boundary") or {}).get(mode)
    rule = (estimated.get("downshift_rule") or {}).get(mode)
    rows = []
    if boundary is not None:
        rows.append(_row(mode, "shift_strategy", "estimated", "estimated", f"gear_strategy.{mode}",
                         "" if rule else "downshift rule not estimated: the reference or a "
                                         "hysteresis below the upshift line is used"))
        est = {"shift_boundary": boundary, "downshift_rule": rule}
    elif ref_table is not None:
        rows.append(_row(mode, "shift_strategy", "estimated", "reference", "reference:shift_strategy",
                         "not estimated from the campaign: the reference strategy is used"))
        est = {"shift_boundary": ref_table, "downshift_rule": None}
    else:
        rows.append(_row(mode, "shift_strategy", "estimated", "none", "",
                         "no shift strategy estimated and none in the reference: the run is "
                         "skipped"))
        est = {}
    return {"hold_gear": None, "estimated": est,
            "reference": {"shift_boundary": ref_table, "downshift_rule": None}}, rows


def choose_runs(campaign_cases: Mapping[str, Any], estimated: Mapping[str, Any],
                campaign_reference: Mapping[str, Any], vehicle: Mapping[str, Any],
                sources: Sequence[str] = ROAD_LOAD_SOURCES,
                at_reference: bool = True) -> tuple[dict, pd.DataFrame]:
    """One run per drive mode of the campaign with the inputs of its ``estimated`` and
    ``reference`` parameter sources; and the ``inputs_used`` table.

    A run is a dict ``drive_mode``, ``hold_gear``, ``estimated`` and ``reference`` (each with
    ``road_load``, ``motoring``, ``regen``, ``shift_boundary``, ``downshift_rule``)."""
    n_gears = int(vehicle.get("n_gears") or len(vehicle.get("gear_ratios") or [1]))
    runs, rows = {}, []
    for mode, facts in sorted((campaign_cases.get("drive_modes") or {}).items()):
        rl, r1 = choose_road_load(mode, facts, estimated, campaign_reference, sources,
                                  at_reference)
        maps, r2 = choose_maps(mode, n_gears, estimated, campaign_reference)
        ss, r3 = choose_shift_strategy(mode, facts, n_gears, estimated, campaign_reference)
        rows += [*r1, *r2, *r3]
        runs[mode] = {
            "drive_mode": mode, "hold_gear": ss["hold_gear"],
            "estimated": {"road_load": rl["estimated"], **maps["estimated"],
                          **ss["estimated"]},
            "reference": {"road_load": rl["reference"], **maps["reference"],
                          **ss["reference"]},
        }
    return runs, pd.DataFrame(rows, columns=list(INPUTS_USED_COLUMNS))
