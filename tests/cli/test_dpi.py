"""``--dpi`` wherever figures are written, and it reaches the saved figures (issue 12, part 5)."""

from __future__ import annotations

import base64
import io
import re
from pathlib import Path

import pytest
from PIL import Image
from typer.testing import CliRunner

from smqtool.cli import app
from tests.cli.test_names_and_paths import OPTIMIZE, SWEEP

runner = CliRunner()


def _dpi(data: bytes | Path) -> float:
    raw = data.read_bytes() if isinstance(data, Path) else data
    return float(Image.open(io.BytesIO(raw)).info["dpi"][0])


def _embedded(html: Path) -> list[bytes]:
    """The report's own figures: <img> elements with an inline PNG (not the data URIs inside plotly.js)."""
    pattern = r"<img[^>]*\ssrc=\"data:image/png;base64,([A-Za-z0-9+/=]+)\""
    return [base64.b64decode(m) for m in re.findall(pattern, html.read_text())]


def test_certify_out_and_time_optimal_figures_at_the_dpi_asked(tmp_path):
    args = ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "101", "--grid", "20",
            "--time-optimal", "--out", str(tmp_path)]  # fmt: skip
    r = runner.invoke(app, [*args, "--dpi", "33"])
    assert r.exit_code == 0, r.output
    pngs = sorted(tmp_path.glob("*.png"))
    assert [p.name.rsplit("-", 1)[-1] for p in pngs] == ["orbit.png", "profile.png", "utilisation.png"]
    assert all(abs(_dpi(p) - 33) < 0.1 for p in pngs)


def test_simulate_report_figures_at_the_dpi_asked(tmp_path):
    base = ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--no-sets"]
    assert runner.invoke(app, [*base, "--out", str(tmp_path / "a"), "--dpi", "31"]).exit_code == 0
    assert runner.invoke(app, [*base, "--out", str(tmp_path / "b")]).exit_code == 0
    small, default = _embedded(tmp_path / "a" / "report.html"), _embedded(tmp_path / "b" / "report.html")
    assert small and len(small) == len(default)
    assert all(abs(_dpi(p) - 31) < 0.1 for p in small)
    assert all(_dpi(p) > 31 for p in default)


def test_compare_figures_at_the_dpi_asked(tmp_path):
    r = runner.invoke(app, ["compare", "s3q-prototype", "s2q-prototype", "--directions", "16", "--out",
                            str(tmp_path), "--dpi", "29"])  # fmt: skip
    assert r.exit_code == 0, r.output
    pngs = list(tmp_path.glob("*.png"))
    assert len(pngs) > 3 and all(abs(_dpi(p) - 29) < 0.1 for p in pngs)


def test_sweep_and_optimize_figures_at_the_dpi_asked(tmp_path):
    (tmp_path / "s.yaml").write_text(SWEEP)
    (tmp_path / "o.yaml").write_text(OPTIMIZE)
    r = runner.invoke(app, ["design", "sweep", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "sw"),
                            "--workers", "0", "--dpi", "27"])  # fmt: skip
    assert r.exit_code == 0, r.output
    figs = _embedded(tmp_path / "sw" / "report.html")
    assert figs and all(abs(_dpi(p) - 27) < 0.1 for p in figs)
    r = runner.invoke(app, ["design", "optimize", str(tmp_path / "o.yaml"), "--out", str(tmp_path / "op"),
                            "--workers", "0", "--budget", "2", "--dpi", "27"])  # fmt: skip
    assert r.exit_code in (0, 1), r.output
    assert abs(_dpi(tmp_path / "op" / "convergence.png") - 27) < 0.1


@pytest.mark.parametrize(
    "args, command",
    [
        (["certify-trajectory", "s3q-prototype", "s3q-hover"], "certify-trajectory"),
        (["simulate", "s3q-prototype", "s3q-hover"], "simulate"),
        (["compare", "s3q-prototype", "s2q-prototype"], "compare"),
        (["design", "sweep", "s.yaml", "--out", "o"], "design sweep"),
        (["design", "optimize", "s.yaml", "--out", "o"], "design optimize"),
        (["feasible-set", "plot", "s3q-prototype", "--out", "o"], "feasible-set plot"),
    ],
)
@pytest.mark.parametrize("value", ["0", "5", "2000", "abc", "1.5"])
def test_a_bad_dpi_is_one_line_exit_2_before_any_work(args, command, value, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, [*args, "--dpi", value])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    # typer's own range check (min/max on the option), rendered by the boundary as one line naming the option
    assert len(lines) == 1 and lines[0].startswith(f"error: {command}: Invalid value for '--dpi': "), r.stderr
    assert list(tmp_path.iterdir()) == []
