"""``smqtool plan`` in process: exit codes, JSON keys, the files written, and certify-trajectory on them."""

import contextlib
import json
import os
import shutil

import pytest
import yaml
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

ROUTE = {
    "name": "small",
    "points": [
        {"position": [0.0, 0.0, -1.5]},
        {"position": [0.6, 0.0, -1.5], "tolerance_m": 0.1},
        {"position": [0.6, 0.5, -1.5]},
    ],
    "corridor": [
        {"min": [-0.3, -0.3, -1.8], "max": [0.9, 0.3, -1.2]},
        {"min": [0.3, -0.3, -1.8], "max": [0.9, 0.8, -1.2]},
    ],
}


def _write(tmp_path, doc, name="small.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc))
    return p


def _plan(*args, cwd=None):
    with contextlib.chdir(cwd or os.getcwd()):
        return runner.invoke(app, ["plan", *map(str, args)])


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plan")
    route = _write(tmp, ROUTE)
    r = _plan("s3q-prototype", route, "--json", cwd=tmp)  # default --out: smqtool-out/plan_<design>_<route>
    return tmp, r


def test_plan_json_and_files(planned):
    tmp, r = planned
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert {"duration_s", "solve_time_s", "task_file", "baseline_time_optimal_s", "lower_bound_s"} <= set(d)
    assert d["certified"] and d["status"] == "certified"
    assert d["lower_bound_s"] <= d["duration_s"] < d["baseline_time_optimal_s"]
    out = tmp / "smqtool-out" / "plan_s3q-prototype_small"
    names = sorted(p.name for p in out.iterdir())
    assert names == ["small-planned-base.csv", "small-planned-base.yaml", "small-planned.csv", "small-planned.png",
                     "small-planned.yaml"]  # fmt: skip
    assert d["outputs"]["plot"].endswith("small-planned.png")


def test_written_task_certifies_with_certify_trajectory_after_a_move(planned):
    tmp, r = planned
    moved = tmp / "moved"
    shutil.copytree(tmp / "smqtool-out" / "plan_s3q-prototype_small", moved)
    c = runner.invoke(app, ["certify-trajectory", "s3q-prototype", str(moved / "small-planned.yaml"), "--json"])
    assert c.exit_code == 0, c.output
    assert json.loads(c.stdout)["certified"]


def test_unflyable_route_exits_1_with_the_reason(tmp_path):
    doc = dict(ROUTE, corridor=[{"min": [-0.3, -0.3, -1.8], "max": [0.3, 0.3, -1.2]},
                                {"min": [0.0, -0.3, -1.8], "max": [0.3, 0.8, -1.2]}])  # fmt: skip
    r = _plan("s3q-prototype", _write(tmp_path, doc), "--out", tmp_path / "out")
    assert r.exit_code == 1, r.output
    assert "cannot fly" in r.stderr and "outside the corridor" in r.stderr and "points[1]" in r.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("s3q-prototype", "{bad}"), "bad.yaml: points[1].bogus: unknown key"),
        (("s3q-prototype", "{route}", "--uncertainty", "no-such-set"), "no-such-set"),
        (("s2q-prototype", "{route}"), "rank 5"),
        (("s3q-prototype", "no-such-route"), "no such route file"),
        (("s3q-prototype", "{tool}"), "tool.yaml: point: tool-tip, but design s3q-prototype has no tool_tip"),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    files = {
        "bad": _write(
            tmp_path,
            {**ROUTE, "points": [ROUTE["points"][0], {**ROUTE["points"][1], "bogus": 1}, ROUTE["points"][2]]},
            "bad.yaml",
        ),  # fmt: skip
        "route": _write(tmp_path, ROUTE),
        "tool": _write(tmp_path, {**ROUTE, "point": "tool-tip"}, "tool.yaml"),
    }
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in args]
    r = _plan(*argv, "--out", tmp_path / "out")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: plan: ") and needle in lines[0], r.stderr
    assert "Traceback" not in r.output
    assert r.stdout == ""  # no partial output (the rank-5 refusal printed the input files first)
    assert not (tmp_path / "out").exists()
