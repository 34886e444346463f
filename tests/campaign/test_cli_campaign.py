"""The campaign command's module in-process: its outputs, --require on summary.json, bad options and files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import typer

from smqtool.cli._campaign import run_campaign_cmd
from smqtool.cli._interrupt import Interrupt
from smqtool.errors import ArgumentError, DesignError

BASE = {"runs": 4, "scenario": "s3q-hover-lab", "duration": 1.0, "workers": 0, "dpi": 30}


def test_outputs_and_require(tmp_path: Path, uncertainty_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "c"
    with pytest.raises(typer.Exit) as exc:
        run_campaign_cmd("s3q-prototype", "s3q-hover", **BASE, uncertainty=str(uncertainty_file), out=out,
                         success=["position_max_m<=1e-9"], require=["success_rate>=0.5"])  # fmt: skip
    assert exc.value.exit_code == 1  # no run is that precise
    assert "requirement not met: success_rate = 0" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["report.html", "results.csv", "summary.json", "worst"]
    doc = json.loads((out / "summary.json").read_text(encoding="utf-8"), parse_constant=lambda c: math.nan)
    assert doc["runs"] == 4 and doc["successes"] == 0 and doc["success_wilson95"]["high"] == pytest.approx(0.4899, 1e-3)
    assert set(doc["metrics"]["position_max_m"]) == {"n", "mean", "p50", "p95", "p99", "max", "min"}
    assert len(doc["worst"]) == 4 and all(Path(w["scenario_file"]).exists() for w in doc["worst"])
    html = (out / "report.html").read_text(encoding="utf-8")
    assert "Wilson 95 % interval" in html and html.count("<img") >= 4 and "smqtool simulate s3q-prototype" in html
    run_campaign_cmd("s3q-prototype", "s3q-hover", **BASE, uncertainty=str(uncertainty_file), out=out,
                     require=["runs>=4", "metrics.position_max_m.p95<=1"])  # fmt: skip
    assert "4 runs (0 simulated, 4 resumed)" in capsys.readouterr().out  # a rerun resumes every row


@pytest.mark.parametrize(
    ("kw", "option"),
    [
        ({"runs": 0}, "--runs"),
        ({"workers": -1}, "--workers"),
        ({"plant": "wind"}, "--plant"),
        ({"solver": "magic"}, "--solver"),
        ({"success": ["position_max_m=<0.1"]}, "--success"),
        ({"require": ["success_rate>>1"]}, "--require"),
        ({"duration": -1.0}, "--duration"),
    ],
)
def test_bad_options_name_the_option(tmp_path: Path, kw: dict[str, object], option: str) -> None:
    args = {**BASE, "out": tmp_path / "c", **kw}
    with pytest.raises(ArgumentError) as exc:
        run_campaign_cmd("s3q-prototype", "s3q-hover", **args)  # type: ignore[arg-type]
    assert exc.value.name == option
    assert not (tmp_path / "c").exists()


def test_unknown_success_metric_is_refused_before_any_row(tmp_path: Path) -> None:
    with pytest.raises(ArgumentError, match="did you mean position_max_m"):
        run_campaign_cmd("s3q-prototype", "s3q-hover", **{**BASE, "out": tmp_path / "c"}, success=["position_mx_m<=1"])
    assert not (tmp_path / "c" / "results.csv").exists()


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ("campaign: {fault: {window_s: [5, 1]}}\n", "campaign.fault.window_s"),
        ("campaign: {fault: {mode: molten}}\n", "campaign.fault.mode"),
        ("campaign: {fault: {mode: weak}}\n", "campaign.fault.thrust_scale"),
        ("campaign: {fault: {mode: dead, thrust_scale: 0.5}}\n", "campaign.fault.thrust_scale"),
        ("campaign: {gusts: {force_std_N: [0, -1]}}\n", "campaign.gusts.force_std_N"),
        ("campaign: {wind: 1}\n", "campaign.wind"),
        ("faults: {count: 1}\ncampaign: {fault: {window_s: [0, 1.0]}}\n", "campaign.fault.window_s"),  # the run is 1 s
        ("joint_range_deg_delta: [-2, 0]\n", "joint_range_deg_delta"),
        ("thrust_scale: {q1: [0.5, 1.0]}\n", "thrust_scale"),
        ("thrust_scale: [0.9, 1.2]\n", "thrust_scale"),
        ("faults: {count: 3}\n", "faults.count"),
    ],
)
def test_bad_uncertainty_files_name_the_file_and_field(tmp_path: Path, extra: str, field: str) -> None:
    path = tmp_path / "u.yaml"
    path.write_text("name: u\n" + extra, encoding="utf-8")
    with pytest.raises(DesignError) as exc:
        run_campaign_cmd("s3q-prototype", "s3q-hover", **{**BASE, "out": tmp_path / "c"}, uncertainty=str(path))
    assert str(path) in str(exc.value) and field in str(exc.value)
    assert not (tmp_path / "c").exists()


def test_interrupted_while_writing_the_outputs_keeps_only_the_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import smqtool.report.campaign as outputs

    out = tmp_path / "c"
    run_campaign_cmd("s3q-prototype", "s3q-hover", **BASE, out=out)
    assert (out / "summary.json").exists() and (out / "worst").is_dir()

    def interrupted(*args: object, **kw: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(outputs, "write_campaign_outputs", interrupted)
    monkeypatch.setattr(Interrupt, "hit", False)  # the command sets it (as the boundary would): restored after
    monkeypatch.setattr(Interrupt, "reported", False)
    with pytest.raises(typer.Exit) as exc:
        run_campaign_cmd("s3q-prototype", "s3q-hover", **BASE, out=out)
    assert exc.value.exit_code == 130
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith("interrupted while writing the outputs: all 4 rows are kept in ")
    assert "(summary.json, report.html, worst/ removed" in line
    assert sorted(p.name for p in out.iterdir()) == ["results.csv"]


def test_a_design_that_cannot_hover_is_refused_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from smqtool.io import load_design
    from smqtool.io.locate import designs_dir

    p = load_design("s3q-prototype").platform
    src = (designs_dir() / "s3q-prototype.yaml").read_text(encoding="utf-8")
    weak = tmp_path / "weak.yaml"
    weak.write_text(src.replace("  max_thrust: 11.8 ", f"  max_thrust: {0.99 * p.mbar * p.gravity / p.n!r} "))
    with pytest.raises(typer.Exit) as exc:
        run_campaign_cmd(str(weak), "s3q-hover", **{**BASE, "out": tmp_path / "c"})
    assert exc.value.exit_code == 1 and "cannot hover at level attitude" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()
