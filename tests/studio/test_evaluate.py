"""One candidate's set volumes and per-task metrics equal what the commands report for the same design."""

import json
import math
import textwrap

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.loader import load_design
from smqtool.studio.evaluate import CandidateStatus, evaluate
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import plan, settings_of
from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    p = tmp_path_factory.mktemp("ev") / "one.yaml"
    p.write_text(
        textwrap.dedent("""\
        name: one
        base: s3q-prototype
        parameters:
          joint_range_deg: {values: [32]}
        task_options: {rate_hz: 50, grid: 40}
        metrics:
          - sets.force.volume
          - sets.moment.volume_outer
          - tasks.s3q-rectangle.certified
          - tasks.s3q-rectangle.alpha
          - tasks.s3q-rectangle.time_optimal_s
        """)
    )
    spec = read_spec(p)
    (cand,) = plan(spec)
    return evaluate(cand, settings_of(spec))


def test_set_volumes_are_those_of_feasible_sets(result):
    assert result.status is CandidateStatus.OK
    fs = feasible_sets(load_design("s3q-prototype").platform)
    assert result.metrics["sets.force.volume"] == pytest.approx(fs.force.inner.measure, rel=1e-12)
    assert result.metrics["sets.moment.volume_outer"] == pytest.approx(fs.moment.outer.measure, rel=1e-12)
    assert fs.force.inner.measure < fs.force.outer.measure


def test_task_metrics_match_certify_trajectory(result, tmp_path):
    r = CliRunner().invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--rate", "50", "--time-scale", "--json"]
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert result.metrics["tasks.s3q-rectangle.certified"] is doc["certified"] is True
    assert result.metrics["tasks.s3q-rectangle.alpha"] == pytest.approx(doc["time_scale"]["alpha"], rel=1e-12)
    t_opt = result.metrics["tasks.s3q-rectangle.time_optimal_s"]
    assert math.isfinite(t_opt) and 0 < t_opt < 24.0  # faster than the task as given (24 s)
    r = CliRunner().invoke(
        app,
        [
            "certify-trajectory",
            "s3q-prototype",
            "s3q-rectangle",
            "--time-optimal",
            "--grid",
            "40",
            "--json",
            "--out",
            str(tmp_path),
        ],
    )
    assert r.exit_code in (0, 1), r.output
    assert t_opt == pytest.approx(json.loads(r.stdout)["time_optimal"]["duration_s"], rel=1e-9)
