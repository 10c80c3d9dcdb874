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

import numpy as np
import pandas as pd

from onroad.cases import ALL_LEVELS, FIXED_LEVEL, CaseRegistry, compound_name
from onroad.estimation import ESTIMATED
from onroad.physics.road_load import RoadLoad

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


COMPOSED = "composed"
"""A candidate of :func:`road_load_candidates`: the method's level estimates composed by the
mode's speed bands (:func:`composed_estimate`)."""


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


def reference_road_load(reference: Mapping[str, Any], names: Sequence[str],
                        bands: Sequence[Mapping[str, Any]] | None = None) -> tuple[str, Any]:
    """The first of ``names`` in ``reference/road_load.yml`` (the mode's own entry or its
    compound), else the mode's levels composed by speed (:func:`composed_reference`, with the
    campaign facts' ``bands``: an auto-levelling mode), else the first of the remaining
    ``names`` (its levels); the only model when there is just one; else (``""``, None)."""
    models = dict((reference or {}).get("road_load") or {})
    own, levels = list(names[:2]), list(names[2:])
    for name in own:
        if name in models:
            return name, models[name]
    composed = composed_reference(models, bands or [])
    if composed is not None:
        return composed
    for name in levels:
        if name in models:
            return name, models[name]
    if len(models) == 1:
        return next(iter(models.items()))
    return "", None


def _bands(bands: Sequence[Mapping[str, Any]]) -> list[tuple[float, Any, Any]]:
    """``levels_by_speed`` as ``(from_kmh, to_kmh or None, level)``."""
    return [(float(b.get("from_kmh") or 0.0), b.get("to_kmh"), b.get("level")) for b in bands]


def compose_by_speed(curves: Mapping[str, RoadLoad], bands: Sequence[Mapping[str, Any]],
                     lo_kmh: float, hi_kmh: float, step_kmh: float = 1.0
                     ) -> tuple[float, float, float] | None:
    """``(f0 N, f1 N/(km/h), f2 N/(km/h)²)`` of one quadratic through the level ``curves``
    taken piecewise over the ``bands`` (``levels_by_speed``: each band's level between its
    ``from_kmh`` and ``to_kmh``), in ``step_kmh`` steps over ``lo_kmh`` .. ``hi_kmh``; None
    with less than 10 km/h or fewer than 3 speeds."""
    if not hi_kmh - lo_kmh >= 10.0:
        return None
    v = np.arange(lo_kmh, hi_kmh + 0.5 * step_kmh, step_kmh)
    force = np.full(v.shape, np.nan)
    for start, end, lv in _bands(bands):
        sel = (v >= start) & (v < (np.inf if end is None else float(end)))
        force[sel] = curves[lv].force_n(v[sel])
    ok = np.isfinite(force)
    if ok.sum() < 3:
        return None
    f2, f1, f0 = np.polyfit(v[ok], force[ok], 2)
    return float(f0), float(f1), float(f2)


def _composed_name(bands: Sequence[Mapping[str, Any]]) -> str:
    return "composed (" + ", ".join(f"{lv} from {start:.0f} km/h"
                                    for start, _, lv in _bands(bands)) + ")"


def _composable(bands: Sequence[Mapping[str, Any]], has: Any) -> bool:
    """Two bands or more, each with a level for which ``has(level)``."""
    used = _bands(bands)
    return len(used) >= 2 and all(lv is not None and has(lv) for _, _, lv in used)


def composed_reference(models: Mapping[str, Any], bands: Sequence[Mapping[str, Any]],
                       step_kmh: float = 1.0) -> tuple[str, dict] | None:
    """A drive mode's reference road load composed from the laboratory's levels, for a mode
    that changes level with speed (``bands``: ``levels_by_speed`` of the campaign facts,
    ``[{from_kmh, to_kmh, level}]``) and has no entry of its own.

    An auto-levelling mode drives one level below its switch speed and another above it, so no
    single level is its road load, while its estimate (``rlc_coastdown.compound_<mode>``)
    carries both. Like for like, the laboratory's level curves are taken piecewise over the
    bands and one quadratic is fitted through them (:func:`compose_by_speed`, over the speeds
    every used entry covers), as a laboratory reports an auto-levelling mode. ``(name,
    entry)`` with the entry in ``road_load.yml``'s keys (``f0`` N, ``f1`` N/(km/h), ``f2``
    N/(km/h)², ``v_min_kmh``, ``v_max_kmh``); None with fewer than two bands, a band without
    a level or with a level the file does not have, or less than 10 km/h covered by all."""
    if not _composable(bands, lambda lv: lv in models):
        return None
    curves = {lv: RoadLoad.from_mapping(dict(models[lv])) for _, _, lv in _bands(bands)}
    lo = max(c.v_min_kmh for c in curves.values())
    hi = min(c.v_max_kmh for c in curves.values())
    coef = compose_by_speed(curves, bands, lo, hi, step_kmh)
    if coef is None:
        return None
    return _composed_name(bands), {"f0": coef[0], "f1": coef[1], "f2": coef[2],
                                   "v_min_kmh": float(lo), "v_max_kmh": float(hi)}


def composed_estimate(models: Mapping[Any, Any], method: str,
                      bands: Sequence[Mapping[str, Any]], at_reference: bool = True,
                      step_kmh: float = 1.0) -> tuple[str, dict, str] | None:
    """An auto-levelling mode's road load from one method's level estimates, where the method
    has no compound for it (constant speed never has; a coastdown campaign may lack it): each
    band's level estimate (at reference conditions with ``at_reference``,
    :func:`at_reference_conditions`) over its band, one quadratic through them
    (:func:`compose_by_speed`) over the speeds any of them has data for. A single level would
    carry the other band's level wrong: on taycan seed 53 (no coastdowns) *medium* for the
    normal mode read its motorway cycles 6 % high. ``(case name, model, note)``: the model in
    the results contract's keys (``f0_n`` N, ``f1_n_per_kmh``, ``f2_n_per_kmh2``,
    ``v_min_kmh``, ``v_max_kmh``, ``composed_from``) with the first level's
    ``reference_conditions`` block carrying the composed coefficients (the corrections are the
    campaign's, the same for every level); None where the bands cannot be composed."""
    if not _composable(bands, lambda lv: (method, lv) in models):
        return None
    picked, notes = {}, []
    for _, _, lv in _bands(bands):
        model = models[(method, lv)]
        if at_reference:
            model, note = at_reference_conditions(model)
            notes.append(note)
        picked[lv] = model
    curves = {lv: RoadLoad.from_mapping(dict(m)) for lv, m in picked.items()}
    lo = min(c.v_min_kmh for c in curves.values())
    hi = max(c.v_max_kmh for c in curves.values())
    coef = compose_by_speed(curves, bands, lo, hi, step_kmh)
    if coef is None:
        return None
    keys = ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2")
    first = models[(method, _bands(bands)[0][2])]
    out = {"case": COMPOSED, "method": method, "status": ESTIMATED, **dict(zip(keys, coef)),
           "v_min_kmh": float(lo), "v_max_kmh": float(hi),
           "composed_from": {lv: f"rlc_{method}.{lv}" for lv in picked}}
    block = first.get("reference_conditions") if isinstance(first, Mapping) else None
    if at_reference and isinstance(block, Mapping):
        out["reference_conditions"] = {**dict(block), **dict(zip(keys, coef))}
    note = next((n for n in notes if n), "as driven" if not at_reference else "")
    note = "; ".join(x for x in ("levels composed by speed", note) if x)
    return f"rlc_{method}.{_composed_name(bands)}", out, note


def _row(run: str, parameter: str, pset: str, source: str, case: str, note: str = "") -> dict:
    return {"run": run, "drive_mode": run, "parameter": parameter, "parameter_set": pset,
            "source": source, "case": case, "note": note}


def at_reference_conditions(model: Any) -> tuple[Any, str]:
    """An estimated road load at reference conditions where its file carries them (results
    contract "Additions": ``reference_conditions``), as a contract dict, and a note; else the
    as-driven model and an empty note. The laboratory reference is at reference conditions, so
    the cycles compare like with like."""
    block = model.get("reference_conditions") if isinstance(model, Mapping) else None
    if not isinstance(block, Mapping) or any(block.get(k) is None for k in
                                             ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2")):
        return model, ""
    keys = ("f0_n", "f1_n_per_kmh", "f2_n_per_kmh2")
    out = {**dict(model), **{k: float(block[k]) for k in keys},
           "as_driven": {k: float(model[k]) for k in keys}}
    applied = ", ".join(block.get("corrections") or []) or "none"
    return out, (f"at reference conditions ({block.get('standard', 'gtr15')}, corrections: "
                 f"{applied})")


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
    levels = _level_order(facts)
    ref_names = [mode, compound_name(mode), *levels]
    bands = facts.get("levels_by_speed") or []
    picked, rows = None, []
    for source in sources:
        if source == "reference":
            name, model = reference_road_load(reference, ref_names, bands)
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
    name, ref = reference_road_load(reference, ref_names, bands)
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
