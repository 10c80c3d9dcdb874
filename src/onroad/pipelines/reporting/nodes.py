"""Nodes of the ``reporting`` pipeline: results of the run in, report sections out, one HTML page.

Each node is a thin, pure function over the section builders of ``onroad.reporting.report_*``
(which know nothing of Kedro). Per-case nodes are made by small factories because a node's
inputs are datasets only and the case's name (its namespace) has to be known to the builder;
the returned functions are plain closures with a readable name and docstring.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from datetime import datetime, timezone
from typing import Any

import pandas as pd

from onroad.reporting import (
    report_cycles,
    report_efficiency,
    report_gear,
    report_overview,
    report_road_load,
    report_sweeps,
)
from onroad.reporting.report import Part, Section, render_report


def extract_gnss_tracks(drives_primary: pd.DataFrame, options: Mapping[str, Any]) -> pd.DataFrame:
    """GNSS positions every ``options["gnss_track_step_s"]`` seconds (s) per drive."""
    return report_overview.gnss_tracks(drives_primary, float(options["gnss_track_step_s"]))


def build_overview_section(ingestion_report: pd.DataFrame, drives_meta: dict[str, Any],
                           vehicle: dict[str, Any], gnss_tracks: pd.DataFrame) -> Section:
    """Campaign overview: drives, durations, distances, signals, clock offsets, gaps, tracks."""
    return report_overview.overview_section(ingestion_report, drives_meta, vehicle, gnss_tracks)


def road_load_case_node(name: str) -> Callable[..., Part]:
    """The node function rendering the road-load case ``name`` (e.g. ``rlc_coastdown.low``)."""

    def render_road_load_case(road_load: dict[str, Any], points: pd.DataFrame,
                              comparison: pd.DataFrame, funnel: pd.DataFrame,
                              campaign_reference: dict[str, Any]) -> Part:
        return report_road_load.case_part(name, road_load, points, comparison, funnel,
                                          campaign_reference)

    render_road_load_case.__doc__ = f"Report part of the road-load case {name}: force figure, funnel."
    return render_road_load_case


def build_road_load_section(campaign_reference: dict[str, Any], *parts: Part) -> Section:
    """Road-load section: coefficients, comparison with the references, figures per case."""
    return report_road_load.road_load_section(campaign_reference, parts)


def efficiency_case_node(name: str) -> Callable[..., Part]:
    """The node function rendering the efficiency-map case ``name``."""

    def render_efficiency_map_case(efficiency_map: pd.DataFrame, comparison_points: pd.DataFrame,
                                   coverage_map: pd.DataFrame,
                                   campaign_reference: dict[str, Any]) -> Part:
        return report_efficiency.case_part(name, efficiency_map, comparison_points, coverage_map,
                                           campaign_reference)

    render_efficiency_map_case.__doc__ = f"Report part of {name}: contours, difference, coverage."
    return render_efficiency_map_case


def build_efficiency_map_section(comparison: pd.DataFrame | None, *parts: Part) -> Section:
    """Efficiency-map section: comparison table, coverage table, figures per case."""
    return report_efficiency.efficiency_section(comparison, parts)


def gear_mode_node(mode: str) -> Callable[..., Part]:
    """The node function rendering the gear strategy of drive mode ``mode``."""

    def render_gear_strategy_mode(shift_boundary: pd.DataFrame,
                                  shift_boundary_domains: pd.DataFrame,
                                  downshift_rule: dict[str, Any], gear_domains: pd.DataFrame,
                                  campaign_reference: dict[str, Any]) -> Part:
        return report_gear.mode_part(mode, shift_boundary, shift_boundary_domains,
                                     downshift_rule, gear_domains, campaign_reference)

    render_gear_strategy_mode.__doc__ = f"Report part of drive mode {mode}: boundary, gear domains."
    return render_gear_strategy_mode


def build_gear_strategy_section(vehicle: dict[str, Any], comparison: pd.DataFrame | None,
                                *parts: Part) -> Section:
    """Gear-strategy section: comparison with the reference, figures per drive mode."""
    return report_gear.gear_section(vehicle, comparison, parts)


def build_cycle_simulation_section(cycle_energy: pd.DataFrame | None, cycles: pd.DataFrame | None,
                                   comparison: pd.DataFrame | None,
                                   variation: pd.DataFrame | None,
                                   time_series: pd.DataFrame | None,
                                   options: dict[str, Any]) -> Section:
    """Cycle-simulation section: energy tables, differences, time series."""
    return report_cycles.cycle_section(cycle_energy, cycles, comparison, variation, time_series,
                                       options)


def build_drive_replay_section(drive_replay: pd.DataFrame | None,
                               details: pd.DataFrame | None) -> Section:
    """Drive-replay section: simulated vs measured energy per drive."""
    return report_cycles.replay_section(drive_replay, details)


def sweep_node(name: str) -> Callable[..., Part]:
    """The node function rendering the results of sweep ``name`` (absent results allowed)."""

    def render_sweep(anova: pd.DataFrame | None, level_statistics: pd.DataFrame | None,
                     selection: pd.DataFrame | None, selected: dict[str, Any] | None,
                     sweep_params: dict[str, Any], options: dict[str, Any]) -> Part:
        return report_sweeps.sweep_part(name, anova, level_statistics, selection, selected,
                                        sweep_params, options.get("loss_units") or {})

    render_sweep.__doc__ = f"Report part of sweeps.{name}: ANOVA, boxplots, selected set."
    return render_sweep


def build_sweeps_section(*parts: Part) -> Section:
    """Sweeps section: every declared sweep with results, or a note."""
    return report_sweeps.sweeps_section(parts)


def missing_section(section_id: str, title: str, reason: str) -> Callable[[], Section]:
    """A node function for a section whose pipeline is not in this build (no inputs)."""

    def build_unavailable_section() -> Section:
        return Section(id=section_id, title=title, unavailable=reason)

    build_unavailable_section.__doc__ = f"Section {section_id}: not available ({reason})."
    return build_unavailable_section


def headlines(*sections: Section) -> dict[str, Any]:
    """The headline numbers of every section: ``{"sections": {id: status}, "headlines":
    [[label, value], ...]}`` (the terminal summary prints them)."""
    return {
        "sections": {s.id: ("not available: " + s.unavailable) if s.unavailable else "ok"
                     for s in sections},
        "headlines": [[k, v] for s in sections for k, v in s.headlines],
    }


def build_campaign_report(vehicle: dict[str, Any] | None, raw_dir: str, options: dict[str, Any],
                          *sections: Section) -> tuple[str, dict[str, Any]]:
    """The self-contained HTML page and its headline numbers (JSON)."""
    name = str((vehicle or {}).get("name") or "vehicle")
    now = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [f"Vehicle: {name}", f"Campaign: {raw_dir}", f"Generated {now} by onroad"]
    page = render_report(list(sections), str(options.get("title", "Campaign report")), lines,
                         footer=str(options.get("footer", "")))
    return page, headlines(*sections)
