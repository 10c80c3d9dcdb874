"""Report section "Road load": coastdown and constant-speed models per case, compared with the
laboratory references (seed sections 5.1 and 5.2, Tables 5.7-5.9, Figures 5.2, 5.13-5.15).

Per case (namespace ``rlc_coastdown.<case>`` / ``rlc_constant_speed.<case>``) the inputs are the
contract results: the model JSON (``road_load``), the velocity-domain points, the comparison
table (RMSE against every reference model) and the filter funnel.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from onroad.physics.road_load import RoadLoad
from onroad.reporting.report import (
    Part,
    Section,
    add_parts,
    comparison_block,
    figure_block,
    gather_rows,
    is_missing,
    table_block,
    unavailable_without_parts,
)
from onroad.reporting.road_load_figures import force_figure, models_figure

TITLE = "Road load"
INTRO = ("Resistive force F(v) = f0 + f1·v + f2·v² (v in km/h) estimated from coastdowns in "
         "neutral (seed 5.1) and from constant-speed drives (seed 5.2), per case; each model is "
         "compared with every laboratory reference model by the RMSE of the force over the "
         "speed range both cover (seed Tables 5.7-5.9).")
REFERENCE_NAME = "laboratory road-load models of reference/road_load.yml"


def _ci(model: Mapping[str, Any], key: str) -> str:
    ci = (model.get("ci90") or {}).get(key)
    if not ci or len(ci) != 2:
        return ""
    return f"[{float(ci[0]):.4g}, {float(ci[1]):.4g}]"


def coefficient_row(name: str, model: Mapping[str, Any], case: str | None = None) -> dict[str, Any]:
    """One table row of a model: coefficients (N, N/(km/h), N/(km/h)²), 90 % CIs, range."""
    rl = RoadLoad.from_mapping(dict(model))
    return {
        "model": name, "method": model.get("method", "reference"),
        "case": case or model.get("case", name),
        "f0_n": rl.f0_n, "f1_n_per_kmh": rl.f1_n_per_kmh, "f2_n_per_kmh2": rl.f2_n_per_kmh2,
        "f0_ci90_n": _ci(model, "f0_n"), "f1_ci90_n_per_kmh": _ci(model, "f1_n_per_kmh"),
        "f2_ci90_n_per_kmh2": _ci(model, "f2_n_per_kmh2"),
        "v_min_kmh": rl.v_min_kmh, "v_max_kmh": rl.v_max_kmh,
        "force_at_100_kmh_n": float(rl.force_n(100.0)),
        "n_segments": model.get("n_segments"),
    }


def case_part(name: str, road_load: Mapping[str, Any] | None, points: pd.DataFrame | None,
              comparison: pd.DataFrame | None, funnel: pd.DataFrame | None,
              campaign_reference: Mapping[str, Any] | None) -> Part:
    """The report content of one road-load case (``name`` = its namespace)."""
    if is_missing(road_load):
        return Part(name=name, unavailable="no road-load model was estimated")
    part = Part(name=name)
    part.rows["coefficients"] = pd.DataFrame([coefficient_row(name, road_load)])
    if not is_missing(comparison):
        part.rows["comparison"] = comparison.assign(model=name)
    if not is_missing(points):
        part.blocks.append(figure_block(force_figure(points, road_load, campaign_reference),
                                        "Resistive force over speed", group=name))
    if not is_missing(funnel):
        cols = [c for c in ("step", "kdd_step", "n_segments", "n_samples", "duration_s", "note")
                if c in funnel]
        part.blocks.append(table_block(funnel.loc[:, cols], "Filter funnel (segments left after "
                                       "each KDD step)", group=name, digits=1))
    if not is_missing(comparison):
        own = comparison[comparison["reference"].astype(str) == str(road_load.get("case"))]
        if len(own):
            part.headlines.append((f"road load {name}",
                                   f"RMSE {float(own['rmse_n'].iloc[0]):.1f} N vs reference "
                                   f"{own['reference'].iloc[0]}"))
    return part


def comparison_matrix(comparison: pd.DataFrame) -> pd.DataFrame:
    """RMSE (N) per estimated model (rows) and reference model (columns)."""
    piv = comparison.pivot_table(index="model", columns="reference", values="rmse_n",
                                 aggfunc="first", sort=False)
    piv.columns = [f"{c} rmse_n" for c in piv.columns]
    return piv.reset_index()


def best_reference(comparison: pd.DataFrame) -> pd.DataFrame:
    """Per model: the reference it matches best and the RMSE to the same-named reference."""
    rows = []
    for model, g in comparison.groupby("model", sort=False):
        g = g.dropna(subset=["rmse_n"])
        if g.empty:
            continue
        best = g.loc[g["rmse_n"].idxmin()]
        same = g[g["reference"].astype(str) == str(g["case"].iloc[0])]
        rows.append({
            "model": model, "closest_reference": best["reference"], "closest_rmse_n": best["rmse_n"],
            "same_case_reference": same["reference"].iloc[0] if len(same) else "",
            "same_case_rmse_n": float(same["rmse_n"].iloc[0]) if len(same) else np.nan,
        })
    return pd.DataFrame(rows)


def road_load_section(campaign_reference: Mapping[str, Any] | None, parts: Sequence[Part]) -> Section:
    """The road-load section from the per-case parts (one per namespace declared in conf)."""
    parts = list(parts)
    missing = unavailable_without_parts(
        parts, "road_load", TITLE, INTRO,
        "no road-load case is declared in conf/base/parameters_rlc_coastdown.yml or "
        "parameters_rlc_constant_speed.yml",
        "no case produced a road-load model",
    )
    if missing is not None:
        return missing
    sec = Section(id="road_load", title=TITLE, intro=INTRO)
    coeffs = gather_rows(parts, "coefficients")
    refs = ((campaign_reference or {}).get("road_load") or {})
    ref_rows = pd.DataFrame([coefficient_row(f"reference {k}", v, k) for k, v in sorted(refs.items())])
    table = pd.concat([coeffs, ref_rows], ignore_index=True) if len(ref_rows) else coeffs
    sec.add(table_block(table, "Road-load coefficients (estimated, then references)",
                        caption="ci90: 90 % bootstrap confidence interval over segments; "
                                "v in km/h.", digits=4))
    comparison = gather_rows(parts, "comparison")
    if not comparison.empty and refs:
        sec.add(comparison_block(best_reference(comparison), "Closest reference per model",
                                 REFERENCE_NAME, caption="RMSE of the force over the overlapping "
                                 "speed range, N."))
        sec.add(comparison_block(comparison_matrix(comparison), "RMSE against every reference "
                                 "model (seed Tables 5.7-5.9)", REFERENCE_NAME,
                                 caption="One column per reference model, N.", digits=1))
    elif not refs:
        sec.note("No reference road-load models (reference/road_load.yml absent): the models are "
                 "shown without comparison.")
    models = [p for p in parts if not p.unavailable]
    if models:
        dicts = [r for r in _models_from_rows(coeffs)]
        sec.add(figure_block(models_figure(dicts, campaign_reference),
                             "All models and references (seed Figures 5.14/5.15)"))
    for p in parts:
        sec.headlines.extend(p.headlines)
    add_parts(sec, parts)
    return sec


def _models_from_rows(coeffs: pd.DataFrame) -> list[dict[str, Any]]:
    out = []
    for r in coeffs.itertuples(index=False):
        out.append({"method": r.method, "case": r.case, "f0_n": r.f0_n,
                    "f1_n_per_kmh": r.f1_n_per_kmh, "f2_n_per_kmh2": r.f2_n_per_kmh2,
                    "v_min_kmh": r.v_min_kmh, "v_max_kmh": r.v_max_kmh})
    return out
