"""Default output folders are named by command and plant (issue 22): ``run`` then ``simulate --plant mujoco``
used to write the same ``smqtool-out/<design>_<task>/``, and the run's report was gone without a word."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.cli.simulate import default_out_dir

runner = CliRunner()


def test_default_names():
    run = default_out_dir("run", "rigid", "s3q-prototype", "s3q-hover")
    assert run == Path("smqtool-out/run_s3q-prototype_s3q-hover")
    assert default_out_dir("simulate", "mujoco", "a b", "t/1") == Path("smqtool-out/simulate-mujoco_a_b_t_1")


def test_run_then_simulate_mujoco_keep_both_reports(tmp_path, monkeypatch):
    pytest.importorskip("mujoco")
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-hover", "--duration", "0.2"])
    assert r.exit_code == 0, r.output
    run_dir = tmp_path / "smqtool-out" / "run_s3q-prototype_s3q-hover"
    before = (run_dir / "report.html").read_text()
    assert "check-design" in before
    r = runner.invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--plant", "mujoco", "--duration", "0.2"])
    assert r.exit_code == 0, r.output
    sim_dir = tmp_path / "smqtool-out" / "simulate-mujoco_s3q-prototype_s3q-hover"
    assert (sim_dir / "report.html").is_file() and (run_dir / "report.html").read_text() == before
    assert sorted(p.name for p in (tmp_path / "smqtool-out").iterdir()) == sorted([run_dir.name, sim_dir.name])
