"""``design sweep NAME`` finds a sweep file by name: ./designs/sweeps/ first, then the bundled ones (issue 22)."""

import textwrap

from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.locate import sweeps_dir
from smqtool.io.sweep_file import load_sweep

runner = CliRunner()


def test_bundled_sweep_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    doc = load_sweep("polygon-payload")
    assert doc["name"] == "polygon-payload"
    assert (sweeps_dir() / "polygon-payload.yaml").is_file()
    r = runner.invoke(app, ["design", "sweep", "polygon-payload", "--out", "o", "--budget", "1", "--workers", "0"])
    assert r.exit_code == 2, r.output
    assert "the sweep has 60 candidates, more than the budget of 1" in r.stderr  # it was found and read


def test_local_sweeps_folder_comes_first(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "designs" / "sweeps").mkdir(parents=True)
    (tmp_path / "designs" / "sweeps" / "polygon-payload.yaml").write_text(
        textwrap.dedent("""\
            name: my-local
            base: s3q-prototype
            parameters:
              polygon.n: {values: [3]}
              polygon.side_m: {values: [0.9]}
            """)
    )
    assert load_sweep("polygon-payload")["name"] == "my-local"


def test_unknown_name_is_one_line_listing_the_bundled_sweeps(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["design", "sweep", "no-such-sweep", "--out", "o", "--workers", "0"])
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert "no-such-sweep" in lines[0] and "no such sweep file or bundled sweep" in lines[0]
    assert "polygon-payload" in lines[0]
    assert not (tmp_path / "o").exists()
