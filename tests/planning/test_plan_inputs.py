"""The inputs of ``smqtool plan`` (smqtool.planning.inputs) and its document and lines (smqtool.report)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.errors import DesignError, TaskError
from smqtool.planning.inputs import load_plan_inputs
from smqtool.report.documents.plan import unflyable_document


def test_load_plan_inputs_names_the_files_read() -> None:
    p = load_plan_inputs("s3q-prototype", "rectangle-route")
    assert p.platform.name == "s3q-prototype" and p.route.name == "rectangle-route" and p.uncertainty is None
    assert list(p.files) == ["design", "route"]
    assert Path(str(p.files["design"])).name == "s3q-prototype.yaml" and p.files["route"] == p.route.source


def test_load_plan_inputs_with_an_uncertainty_set_names_it_as_given() -> None:
    p = load_plan_inputs("s3q-prototype", "rectangle-route", "s3q-payload-1kg")
    assert p.uncertainty is not None and p.files["uncertainty"] == "s3q-payload-1kg"


@pytest.mark.parametrize(
    ("design", "route", "error", "text"),
    [
        ("s2q-prototype", "rectangle-route", DesignError, "plan needs a rank-6 design"),
        ("no-such-design", "rectangle-route", DesignError, "no-such-design"),
        ("s3q-prototype", "no-such-route", TaskError, "no-such-route"),
    ],
)
def test_load_plan_inputs_refuses_before_any_work(design: str, route: str, error: type, text: str) -> None:
    with pytest.raises(error, match=text):
        load_plan_inputs(design, route)


def test_unflyable_document() -> None:
    assert unflyable_document("r", "d", "why") == {"route": "r", "design": "d", "status": "unflyable", "reason": "why"}


def test_plan_lines_of_a_document() -> None:
    from smqtool.report.plan_plot import plan_lines

    doc = {
        "route": "r", "design": "d", "certified": True, "duration_s": 4.25, "baseline_time_optimal_s": 5.0,
        "ratio_to_baseline": 0.85, "lower_bound_s": None, "solve_time_s": 1.5, "cpu_time_s": 2.0, "iterations": 7,
        "socp_solves": 40, "path": "spline", "repair": {"local_rounds": 0, "alpha": 1.0},
        "certification": {"samples": 100, "dense_samples": 900, "infeasible_samples": 0, "dense_infeasible": 0,
                          "worst_utilisation": 0.875},
        "waypoints": [{}, {"distance_m": 0.01, "time_s": 2.0, "speed_m_s": 1.25}, {}],
        "robust": None, "outputs": {"task": "o/r-planned.yaml", "plot": "o/r-planned.png"},
    }  # fmt: skip
    assert plan_lines(doc) == [
        "r on d: CERTIFIED, 4.250 s; baseline 5.000 s (ratio 0.850)",
        "  solved in 1.50 s (2.00 s CPU), 7 candidate paths, 40 SOCPs; path: spline; repair: 0 local rounds, alpha 1",
        "  certified at 100 samples and 900 between them: 0 + 0 infeasible, peak use 87.5%",
        "  points[1]: passed at 0.010 m, t = 2.000 s, 1.25 m/s",
        "wrote task: o/r-planned.yaml",
        "wrote plot: o/r-planned.png",
    ]
    doc |= {"certified": False, "baseline_time_optimal_s": None, "lower_bound_s": 3.5,
            "robust": {"uncertainty": "u", "vertices": 8, "verdict": "robustly certified"}}  # fmt: skip
    lines = plan_lines(doc)
    assert lines[0] == "r on d: NOT CERTIFIED, 4.250 s; no baseline; lower bound 3.500 s"
    assert lines[4] == "  robust (u, 8 vertices): robustly certified"
