"""What the tool writes when no --out is given is ignored by git (issue 12, part 5)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()
GITIGNORE = Path(__file__).resolve().parents[2] / ".gitignore"


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_default_outputs_are_ignored_by_the_projects_gitignore(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runs = [
        ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.1", "--no-sets"],  # smqtool-out/<design>_<task>
        ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "101", "--grid", "20",
         "--time-scale", "--time-optimal"],  # retimed and time-optimal tasks, CSV, base task, speed profile
        ["certify-trajectory", "s3q-prototype", "s3q-figure-eight", "--samples", "100", "--time-scale"],  # + CSV
    ]  # fmt: skip
    for args in runs:
        r = runner.invoke(app, args)
        assert r.exit_code in (0, 1), r.output
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert any(w.startswith("smqtool-out/") for w in written) and any("speed-profile" in w for w in written)
    assert any(w.endswith("-time-optimal-base.yaml") for w in written) and any(w.endswith(".csv") for w in written)
    shutil.copy(GITIGNORE, tmp_path / ".gitignore")
    subprocess.run(["git", "init", "-q", str(tmp_path)], check=True)
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=tmp_path,
                            capture_output=True, text=True, check=True).stdout  # fmt: skip
    assert status.splitlines() == ["?? .gitignore"], (written, status)
