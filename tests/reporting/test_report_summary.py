"""The terminal summary after ``kedro run``: this run's headline numbers and the report path,
never numbers left over from an older run."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from kedro.io import DataCatalog
from kedro.pipeline import Node, Pipeline

from onroad.reporting import summary

RUN_1 = "2026-01-01T10.00.00.000Z"
RUN_2 = "2026-01-01T11.00.00.000Z"


def _catalog(tmp_path: Path, save_version: str) -> DataCatalog:
    config = {
        "campaign_report": {"type": "text.TextDataset", "filepath": str(tmp_path / "campaign_report.html"),
                            "versioned": True},
        "reporting.headlines": {"type": "json.JSONDataset", "filepath": str(tmp_path / "campaign_summary.json"),
                                "versioned": True},
        "ingestion_report": {"type": "pandas.CSVDataset", "filepath": str(tmp_path / "ingestion_report.csv"),
                             "versioned": True},
        "drive_replay": {"type": "pandas.CSVDataset", "filepath": str(tmp_path / "drive_replay.csv"),
                         "versioned": True},
    }
    return DataCatalog.from_config(config, save_version=save_version)


HEADLINES = {"sections": {"overview": "ok", "sweeps": "not available: no sweep has results yet"},
             "headlines": [["drives", "12 (12 ok), 2.49 h, 172.2 km"],
                           ["road load rlc_coastdown.low", "RMSE 7.4 N vs reference low"]]}


def test_report_run_prints_headlines_unavailable_sections_and_path(tmp_path, capsys):
    cat = _catalog(tmp_path, RUN_1)
    cat.save("campaign_report", "<html></html>")
    cat.save("reporting.headlines", HEADLINES)
    summary.print_run_summary(cat)
    out = capsys.readouterr().out
    assert "onroad: headline results" in out
    assert "RMSE 7.4 N vs reference low" in out
    assert "sweeps: not available: no sweep has results yet" in out
    expected = (tmp_path / "campaign_report.html" / RUN_1 / "campaign_report.html").resolve()
    assert summary.report_file(cat) == expected
    assert "campaign report:" in out and "campaign_report.html" in out


def test_results_of_an_older_run_are_not_reported(tmp_path, capsys):
    old = _catalog(tmp_path, RUN_1)
    old.save("campaign_report", "<html></html>")
    old.save("reporting.headlines", HEADLINES)
    new = _catalog(tmp_path, RUN_2)  # a later run that made only the ingestion report
    new.save("ingestion_report", pd.DataFrame({"drive": ["d1"], "duration_s": [3600.0], "distance_km": [50.0]}))
    assert summary.made_in_this_run(new, "ingestion_report")
    assert not summary.made_in_this_run(new, "reporting.headlines")
    assert not summary.made_in_this_run(new, "drive_replay")  # never saved at all
    summary.print_run_summary(new)
    out = capsys.readouterr().out
    assert "1 drives, 1.00 h, 50.0 km" in out
    assert "RMSE 7.4 N" not in out and "campaign report:" not in out


def test_pipeline_outputs_decide_when_given(tmp_path):
    cat = _catalog(tmp_path, RUN_1)
    cat.save("drive_replay", pd.DataFrame({"drive": ["d1", "d2"], "measured_kwh": [1.0, 2.0],
                                           "simulated_kwh": [1.1, 1.9], "error_pct": [10.0, -5.0]}))
    pipe = Pipeline([Node(lambda: pd.DataFrame(), None, "drive_replay", name="replay")])
    assert summary.headline_rows(cat, pipe) == [("replayed drives vs measured", "mean |error| 7.50 %")]
    other = Pipeline([Node(lambda: pd.DataFrame(), None, "ingestion_report", name="ingest")])
    assert summary.headline_rows(cat, other) == []


def test_summary_never_fails_a_run(capsys):
    summary.print_run_summary(object())  # not a catalog at all
    assert capsys.readouterr().out == ""
