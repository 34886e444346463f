"""Metric names: the catalogue matches check-design --json; the adapter gives check-design's numbers."""

import json

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.loader import load_design
from smqtool.studio.assess import design_figures
from smqtool.studio.metrics import CHECK_METRICS, task_metric
from smqtool.wrenchset.assessment import assess_design


def _flat(doc, prefix=""):
    out = {}
    for k, v in doc.items():
        if isinstance(v, dict):
            out |= _flat(v, f"{prefix}{k}.")
        elif isinstance(v, bool | int | float):
            out[f"{prefix}{k}"] = v
    return out


@pytest.mark.parametrize("design", ["s3q-prototype", "collinear-3q"])
def test_catalogue_is_every_scalar_of_check_design_json(design):
    r = CliRunner().invoke(app, ["check-design", design, "--json"])
    assert r.exit_code == 0, r.output
    flat = _flat(json.loads(r.stdout))
    constants = {"rank_rtol"}
    assert set(flat) - constants <= set(CHECK_METRICS)
    assert set(assess_design(load_design(design), hover="fast").figures()) - constants <= set(CHECK_METRICS)
    figs = design_figures(load_design(design))
    for k, v in flat.items():
        if k in constants:
            continue
        if isinstance(v, bool):
            assert figs[k] is v, k
        else:  # the studio's hover allocation is the fast exact one; capability figures are identical
            assert figs[k] == pytest.approx(v, rel=1e-6, abs=1e-9), k


def test_task_metric_names():
    assert task_metric("tasks.s3q-rectangle.alpha") == ("s3q-rectangle", "alpha")
    assert task_metric("tasks.a.b.time_optimal_s") == ("a.b", "time_optimal_s")
    assert task_metric("tasks.certified") is None
    assert task_metric("tasks.x.speed") is None
    assert task_metric("mass_kg") is None
