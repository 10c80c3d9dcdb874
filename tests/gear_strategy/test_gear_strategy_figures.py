"""Plotly figures: the right traces for a fitted mode, a message for a mode that holds a gear."""

import pytest

from onroad.pipelines.gear_strategy import outputs
from onroad.reporting import gear_figures as gf


@pytest.fixture()
def fitted(models):
    return models


def _names(fig):
    return [t.name for t in fig.data]


def test_event_figures_show_kinds_outliers_and_merged_points(fitted):
    m = fitted["normal"]
    raw = gf.raw_events_figure(m)
    assert any(n.startswith("upshift") for n in _names(raw))
    assert any(n.startswith("excluded") for n in _names(raw))
    # three domains: every event trace is drawn in each of the three panels
    assert sum(n.startswith("upshift") for n in _names(raw)) == 3
    out = gf.outliers_figure(m)
    assert any(n.startswith("outliers (") and not n.startswith("outliers (0") for n in _names(out))
    assert "medoids" in _names(gf.merged_figure(m))


def test_boundary_figure_has_estimate_and_reference(fitted, reference):
    fig = gf.boundary_figure(fitted["normal"], reference)
    names = _names(fig)
    assert names.count("estimated upshift") == 3
    assert "reference upshift" in names and "reference downshift" in names
    ann = " ".join(a.text for a in fig.layout.annotations if a.text)
    assert "km/h" in ann


def test_gear_domains_figure(fitted, synthetic, gs_params, reference):
    dom = outputs.gear_domains(synthetic[0], gs_params["normal"]["select_mode_drives"],
                               gs_params["normal"]["gear_domains"])
    fig = gf.gear_domains_figure(dom, fitted["normal"], reference)
    assert {"gear 1", "gear 2", "estimated upshift", "reference upshift"} <= set(_names(fig))


def test_a_mode_that_holds_a_gear_gets_a_message_not_an_empty_plot(fitted, tmp_path, reference):
    for build in (gf.raw_events_figure, gf.outliers_figure, gf.merged_figure):
        fig = build(fitted["range"])
        assert "holds gear 2" in fig.layout.annotations[0].text
    fig = gf.boundary_figure(fitted["range"], reference)
    fig.write_html(tmp_path / "range.html")
    assert (tmp_path / "range.html").stat().st_size > 1000
