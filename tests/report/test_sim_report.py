"""The simulation report's files: contents only (the CLI writes them), strict JSON, no temporary PNG."""

from __future__ import annotations

import json
import math
import tempfile

import pytest

from smqtool.report.serialize import dumps, nonfinite_as_json
from smqtool.report.sim_report import FILES, metrics_json, simulation_files, timeseries_header
from smqtool.wrenchset.force_moment_sets import feasible_sets


def _strict(text: str):
    def refuse(name: str):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def test_files_are_returned_not_written(synthetic, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)

    def no_temp_files(*a, **k):
        raise AssertionError("the report must not round-trip through a temporary file")

    monkeypatch.setattr(tempfile, "mkstemp", no_temp_files)
    monkeypatch.setattr(tempfile, "NamedTemporaryFile", no_temp_files)
    platform, res = synthetic()
    sets = feasible_sets(platform, directions=64, refine=1)
    files = simulation_files(res, platform, sets)
    assert list(files) == [FILES["metrics"], FILES["timeseries"], FILES["report"]]
    assert list(tmp_path.iterdir()) == []
    assert files["report.html"].count("data:image/png;base64,") == 4
    assert simulation_files(res, platform)["report.html"].count("data:image/png;base64,") == 3
    rows = files["timeseries.csv"].splitlines()
    assert rows[0].split(",") == timeseries_header(res.quadrotor_names)
    assert len(rows) == 1 + res.series.t.size
    assert all(len(r.split(",")) == len(rows[0].split(",")) for r in rows[1:])


def test_metrics_json_is_strict_json_equal_to_the_metrics(synthetic):
    _, res = synthetic()
    doc = _strict(metrics_json(res.metrics))
    assert doc["status"] == "completed" and "reason" not in doc and "stopped_at_s" not in doc
    assert doc["real_time_factor"] == "inf"  # zero wall time: unbounded, spelled as in every smqtool JSON
    assert doc["position_rms_m"] == pytest.approx(res.metrics.position_rms_m, rel=1e-15)
    assert doc["settings"] == {"seed": 0, "gains": {"eta": [1.0, 2.0]}}


def test_a_diverged_run_has_status_time_and_null_for_undefined_figures(synthetic):
    platform, res = synthetic(status="diverged at t = 0.118 s", nan_position=True)
    doc = _strict(metrics_json(res.metrics))
    assert doc["status"] == "diverged"
    assert doc["reason"] == "diverged at t = 0.118 s" and doc["stopped_at_s"] == pytest.approx(0.118)
    assert doc["position_rms_m"] is None
    html = simulation_files(res, platform)["report.html"]
    assert 'class="bad">Status: diverged at t = 0.118 s' in html


def test_nonfinite_as_json_and_dumps():
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": {"d": 2, "e": True, "f": None}}
    assert nonfinite_as_json(doc) == {"a": None, "b": ["inf", "-inf", 1.5], "c": {"d": 2, "e": True, "f": None}}
    from smqtool.errors import SolverError

    with pytest.raises(SolverError, match="non-finite"):
        dumps(doc)
    assert _strict(dumps(nonfinite_as_json(doc)))["b"] == ["inf", "-inf", 1.5]
