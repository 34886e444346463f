"""The studio metric ``routes.<route>.planned_s``: the duration ``smqtool plan`` achieves, by the same call."""

import math
import textwrap

import pytest
import yaml

from smqtool.errors import DesignError
from smqtool.io.loader import parse_design
from smqtool.planning.plan import plan_route
from smqtool.planning.route_file import load_route
from smqtool.planning.route_metrics import route_metric, route_problem
from smqtool.studio.evaluate import CandidateStatus, evaluate
from smqtool.studio.spec import read_spec
from smqtool.studio.sweep import plan, settings_of

ROUTE = {"name": "short-corner", "points": [{"position": [0.0, 0.0, -1.5]}, {"position": [0.8, 0.3, -1.5]}]}

SWEEP = """\
name: routes
base: s3q-prototype
parameters:
  joint_range_deg: {values: [32]}
metrics:
  - mass_kg
  - routes.short-corner.planned_s
"""


@pytest.fixture()
def local_route(tmp_path, monkeypatch):
    """./designs/routes/short-corner.yaml in a fresh working folder (routes are found by name there first)."""
    (tmp_path / "designs" / "routes").mkdir(parents=True)
    (tmp_path / "designs" / "routes" / "short-corner.yaml").write_text(yaml.safe_dump(ROUTE))
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_metric_names():
    assert route_metric("routes.rectangle-route.planned_s") == ("rectangle-route", "planned_s")
    assert route_metric("routes.a.b.planned_s") == ("a.b", "planned_s")
    assert route_metric("routes.rectangle-route.duration") is None
    assert route_metric("tasks.x.alpha") is None
    assert route_problem("routes.rectangle-route.planned_s") is None
    assert "no such route" in (route_problem("routes.no-such-route.planned_s") or "")


def test_planned_s_is_what_plan_gives(local_route, tmp_path):
    p = tmp_path / "sweep.yaml"
    p.write_text(textwrap.dedent(SWEEP))
    spec = read_spec(p)
    (cand,) = plan(spec)
    res = evaluate(cand, settings_of(spec))
    assert res.status is CandidateStatus.OK, res.reason
    value = res.metrics["routes.short-corner.planned_s"]
    platform = parse_design(cand.doc, "candidate").platform
    direct = plan_route(platform, load_route("short-corner"), tmp_path / "direct", compare=False)
    assert direct.certified and math.isfinite(value)
    assert value == pytest.approx(direct.duration, rel=1e-12)


def test_unknown_route_is_one_error_naming_the_metric(local_route, tmp_path):
    p = tmp_path / "sweep.yaml"
    p.write_text(SWEEP.replace("routes.short-corner.planned_s", "routes.nowhere.planned_s"))
    with pytest.raises(DesignError, match=r"metrics\[1\].*no such route"):
        read_spec(p)
