"""``simulate`` and ``run`` refuse a design that cannot hover at level attitude (issue 22, item 2).

Exit 1 and one line, before any work (no check-design, no certification, no output folder).
Before, ``simulate`` on such a design exited 3 ("could not decide").
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from smqtool.io import load_design

ROOT = Path(__file__).parents[2]


@pytest.fixture
def weak(tmp_path: Path) -> Path:
    """s3q-prototype with max_thrust lowered so that the lift is 0.99x the weight."""
    p = load_design("s3q-prototype").platform
    thrust = 0.99 * p.mbar * p.gravity / p.n
    src = (ROOT / "designs" / "s3q-prototype.yaml").read_text()
    old = "  max_thrust: 11.8 "
    assert old in src
    path = tmp_path / "s3q-weak.yaml"
    path.write_text(src.replace(old, f"  max_thrust: {thrust!r} ").replace("name: s3q-prototype", "name: s3q-weak"))
    return path


@pytest.mark.parametrize("command", ["simulate", "run"])
@pytest.mark.parametrize("json_out", [False, True])
def test_cannot_hover_is_refused_with_one_line_and_exit_1(weak, tmp_path, command, json_out):
    out = tmp_path / "out"
    args = [sys.executable, "-m", "smqtool", command, str(weak), "s3q-hover", "--out", str(out)]
    r = subprocess.run(args + (["--json"] if json_out else []), capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("cannot hover at level attitude: s3q-weak"), r.stderr
    assert "infeasible" in lines[0] and r.stdout == "" and not out.exists()


def test_a_design_that_hovers_is_not_refused(tmp_path):
    from typer.testing import CliRunner

    from smqtool.cli import app

    args = ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--no-sets", "--out", str(tmp_path)]
    r = CliRunner().invoke(app, args)
    assert r.exit_code == 0 and "cannot hover" not in r.output
