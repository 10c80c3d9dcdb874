"""Road loads composed by speed for a drive mode that changes suspension level with speed, and
an estimate at reference conditions (helpers of :mod:`.inputs`).

An auto-levelling mode drives one level below its switch speed and another above it (the
campaign facts' ``levels_by_speed`` bands), so no single level's road load is the mode's. Where
neither the laboratory nor the on-road estimates have a curve for the mode itself, its levels'
curves are taken piecewise over the bands and one quadratic is fitted through them
(:func:`compose_by_speed`), as a laboratory reports an auto-levelling mode. Plain functions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from onroad.estimation import ESTIMATED
from onroad.physics.road_load import RoadLoad

COMPOSED = "composed"
"""A candidate of :func:`onroad.pipelines.cycle_simulation.inputs.road_load_candidates`: the
method's level estimates composed by the mode's speed bands (:func:`composed_estimate`)."""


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
