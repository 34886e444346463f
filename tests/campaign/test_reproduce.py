"""A worst run's scenario file and command fly exactly the run of its row."""

from __future__ import annotations

import dataclasses
import json
import shlex
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.campaign import run_campaign
from smqtool.campaign.draws import draw_run
from smqtool.campaign.reproduce import scenario_document
from smqtool.campaign.setup import build_campaign
from smqtool.campaign.spec import CampaignSpec
from smqtool.campaign.table import flat_metrics
from smqtool.cli import app
from smqtool.parallel import open_backend
from smqtool.report.campaign import write_campaign_outputs
from smqtool.simulation.loop.runner import simulate
from smqtool.simulation.scenario.reader import load_scenario, parse_scenario


@pytest.fixture(scope="module")
def spec(uncertainty_file: Path) -> CampaignSpec:
    return build_campaign(
        "s3q-prototype", "s3q-hover", "s3q-hover-lab", runs=6, uncertainty=str(uncertainty_file), duration=1.0
    )


def _summary(out: Path) -> dict[str, Any]:
    return json.loads((out / "summary.json").read_text(encoding="utf-8"))


def _same(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.array_equal(a, b))  # type: ignore[arg-type]
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b):
        return all(_same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))  # type: ignore[arg-type]
    return a == b


def test_scenario_document_reads_back_to_the_runs_scenario(spec: CampaignSpec) -> None:
    for k in range(3):
        d = draw_run(spec, k)
        back = parse_scenario(scenario_document(spec, d), "run.yaml")
        for f in dataclasses.fields(back):
            if f.name not in ("description", "source"):
                assert _same(getattr(back, f.name), getattr(d.scenario, f.name)), f.name
        assert d.scenario.payload is not None and len(d.scenario.faults) == 1 and d.scenario.seed == spec.base_seed + k


def test_worst_run_file_reproduces_its_row(spec: CampaignSpec, tmp_path: Path) -> None:
    with open_backend(0) as b:
        res = run_campaign(spec, tmp_path, b)
    files = write_campaign_outputs(spec, res, tmp_path, dpi=30)
    assert files["summary"].exists() and files["report"].exists()
    worst = res.summary.worst[0]
    scen = tmp_path / "worst" / f"run-{worst}.yaml"
    text = scen.read_text(encoding="utf-8")
    assert f"smqtool simulate s3q-prototype s3q-hover --scenario {scen}" in text
    again = simulate(spec.platform, spec.task, load_scenario(scen), plant=spec.plant)
    row = next(r for r in res.rows if r.run == worst)
    got = flat_metrics(again.metrics.to_dict())
    assert got.keys() == row.metrics.keys()
    for key, value in row.metrics.items():
        assert got[key] == value or (value is None and got[key] is None), key
    # the command itself, in-process: its metrics.json holds the row's figures
    words = shlex.split(next(w["command"] for w in _summary(tmp_path)["worst"] if w["run"] == worst))
    assert words[:2] == ["smqtool", "simulate"]
    r = CliRunner().invoke(app, [*words[1:], "--no-sets", "--json", "--out", str(tmp_path / "again")])
    flat = flat_metrics(json.loads(r.stdout))
    assert flat == row.metrics  # every metric of metrics.json is a column, with the row's value


def test_gains_file_enters_the_runs_and_their_files(tmp_path: Path) -> None:
    gains = tmp_path / "gains.yaml"
    gains.write_text("k_x: 21\nk_r: 9\nk_v: 7\neta: [1.0, 1.1, 1.3]\n", encoding="utf-8")
    spec = build_campaign("s3q-prototype", "s3q-hover", "s3q-hover-lab", runs=2, duration=1.0, gains=gains)
    d = draw_run(spec, 1)
    assert d.scenario.gains.k_x == 21.0
    back = parse_scenario(scenario_document(spec, d), "run.yaml")
    assert _same(back.gains, d.scenario.gains)
