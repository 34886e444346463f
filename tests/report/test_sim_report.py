"""The simulation report's files: contents only (the CLI writes them), strict JSON, no temporary PNG."""

from __future__ import annotations

import datetime
import hashlib
import io
import json
import math
import re
import tempfile

import pytest
from rich.console import Console

from smqtool.report.provenance import collect_provenance
from smqtool.report.serialize import dumps, nonfinite_as_json
from smqtool.report.simulation.outputs import FILES, metrics_json, simulation_files, timeseries_header
from smqtool.report.simulation.tables import OUTCOME_STYLE, metrics_table, outcome_markup, sig
from smqtool.simulation.result import Outcome
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets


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
    assert files["report.html"].count(' src="data:image/png;base64,') == 4
    assert simulation_files(res, platform)["report.html"].count(' src="data:image/png;base64,') == 3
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
    assert 'class="status bad">Status: diverged at t = 0.118 s' in html


def test_nonfinite_as_json_and_dumps():
    doc = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": {"d": 2, "e": True, "f": None}}
    assert nonfinite_as_json(doc) == {"a": None, "b": ["inf", "-inf", 1.5], "c": {"d": 2, "e": True, "f": None}}
    from smqtool.errors import SolverError

    with pytest.raises(SolverError, match="non-finite"):
        dumps(doc)
    assert _strict(dumps(nonfinite_as_json(doc)))["b"] == ["inf", "-inf", 1.5]


def _banner(html: str) -> str:
    found = re.search(r'<p class="status (\w+)">Status: ([^<]*)</p>', html)
    assert found, "no status banner"
    return found.group(1), found.group(2)


def test_a_run_with_saturation_is_not_green(synthetic):
    platform, res = synthetic(saturated=(5, 6, 7))
    css, text = _banner(simulation_files(res, platform)["report.html"])
    assert css == OUTCOME_STYLE[Outcome.WARNINGS].css == "warn" != OUTCOME_STYLE[Outcome.COMPLETED].css
    assert text == "completed with warnings: 3 saturated steps"
    assert "green" not in outcome_markup(res.metrics) and "dark_orange" in outcome_markup(res.metrics)
    doc = _strict(metrics_json(res.metrics))
    assert doc["status"] == "completed" and doc["outcome"] == "completed with warnings"
    assert doc["warnings"]["saturated_steps"] == 3


def test_three_colours(synthetic):
    platform, clean = synthetic()
    _, infeasible = synthetic(infeasible=(1,))
    _, diverged = synthetic(status="diverged at t = 0.1 s")
    got = [_banner(simulation_files(r, platform)["report.html"])[0] for r in (clean, infeasible, diverged)]
    assert got == ["ok", "warn", "bad"]
    assert len({OUTCOME_STYLE[o].html for o in Outcome}) == 3  # green, amber, red (stopped is red too)


def test_metrics_table_has_units_and_four_significant_digits(synthetic):
    platform, res = synthetic()
    html = simulation_files(res, platform)["report.html"]
    rms_cm = sig(100 * res.metrics.position_rms_m)
    assert len(rms_cm.replace("0.", "", 1).lstrip("0")) == 4  # e.g. 0.1404 cm: 4 significant digits
    assert f"<td>position error RMS / max</td><td>{rms_cm} / " in html and "</td><td>cm</td>" in html
    assert "<th>peak thrust use [%]</th>" in html
    buf = io.StringIO()
    console = Console(file=buf, width=140, color_system=None)
    for t in metrics_table(res.metrics, res.quadrotor_names):
        console.print(t)
    text = buf.getvalue()
    assert "unit" in text and "cm" in text and rms_cm in text and "completed" in text


@pytest.mark.parametrize("x, text", [(0.00012346, "0.0001235"), (12345.6, "1.235e4"), (3.0, "3"), (None, "n/a"),
                                     (math.nan, "n/a"), (math.inf, "inf"), (7, "7"), (0.0, "0")])  # fmt: skip
def test_sig(x, text):
    assert sig(x) == text


def test_provenance_in_metrics_json_and_report(synthetic, tmp_path):
    design = tmp_path / "d.yaml"
    design.write_bytes(b"name: x\n")
    when = datetime.datetime(2026, 12, 16, 21, 5, 7, 123456, tzinfo=datetime.UTC)
    prov = collect_provenance({"design": design, "task": str(design), "scenario": ""}, ["smqtool", "run", "a b"], when)
    platform, res = synthetic()
    files = simulation_files(res, platform, provenance=prov)
    doc = _strict(files["metrics.json"])["provenance"]
    assert doc["timestamp_utc"] == "2026-12-16T21:05:07Z"
    assert doc["command_line"] == "smqtool run 'a b'"
    assert doc["smqtool_version"]
    assert set(doc["files"]) == {"design", "task"}  # an empty scenario (the ideal default) is left out
    assert doc["files"]["design"]["sha256"] == hashlib.sha256(b"name: x\n").hexdigest()
    assert doc["files"]["design"]["path"] == str(design.resolve())
    assert hashlib.sha256(b"name: x\n").hexdigest() in files["report.html"]
    assert "smqtool run &#x27;a b&#x27;" in files["report.html"]


def test_multibody_runs_add_stop_columns_and_a_section(synthetic):
    platform, res = synthetic(stops=True)
    files = simulation_files(res, platform)
    head = files["timeseries.csv"].splitlines()[0].split(",")
    assert head == timeseries_header(res.quadrotor_names, stops=True)
    assert head[-6:] == ["q1_on_stop", "q1_stop_torque_Nm", "q2_on_stop", "q2_stop_torque_Nm", "q3_on_stop",
                         "q3_stop_torque_Nm"]  # fmt: skip
    rows = [r.split(",") for r in files["timeseries.csv"].splitlines()[1:]]
    assert [float(r[-6]) for r in rows[8:22]] == [0.0] * 2 + [1.0] * 10 + [0.0] * 2
    assert float(rows[12][-5]) == 0.25
    html = files["report.html"]
    assert "<h2>Multibody effects</h2>" in html and "cannot show torque passed" in html
    assert html.count(' src="data:image/png;base64,') == 4  # + the joint-stop figure
    _, rigid = synthetic()
    assert "Multibody effects" not in simulation_files(rigid, platform)["report.html"]
    assert "_on_stop" not in simulation_files(rigid, platform)["timeseries.csv"].splitlines()[0]
