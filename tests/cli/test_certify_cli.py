"""``smqtool certify-trajectory`` through CliRunner and a real subprocess."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()
BAD = Path(__file__).parents[1] / "trajectory" / "bad_tasks"
N = "60"  # samples: keeps the SOCP-backed runs quick


def _run(*args: str):
    return runner.invoke(app, ["certify-trajectory", *args], env={"COLUMNS": "160"})


def test_certified_task_exits_0_with_verdict_worst_sample_and_peaks():
    r = _run("s3q-prototype", "s3q-rectangle", "--samples", N)
    assert r.exit_code == 0, r.output
    for words in ("CERTIFIED", "worst sample", "q1", "q3", "tilt deg"):
        assert words in r.stdout


def test_aggressive_task_exits_1_and_json_has_stable_keys():
    r = _run("s2q-prototype", "s2q-circle-aggressive", "--samples", N, "--json")
    assert r.exit_code == 1, r.output
    d = json.loads(r.stdout)
    assert {
        "design",
        "task",
        "certified",
        "samples",
        "infeasible_samples",
        "worst_sample",
        "quadrotors",
        "outputs",
    } <= set(d)
    assert d["certified"] is False and d["samples"] == int(N) and d["infeasible_samples"] > 0
    assert set(d["worst_sample"]) == {"index", "time_s", "quadrotor", "limit", "measure", "value"}
    assert d["worst_sample"]["measure"] == "slowdown" and d["worst_sample"]["limit"] in ("thrust", "joint")
    assert [q["name"] for q in d["quadrotors"]] == ["q1", "q2"]


def test_out_writes_csv_and_plot(tmp_path):
    r = _run("s3q-prototype", "s3q-hover-aggressive", "--samples", N, "--out", str(tmp_path))
    assert r.exit_code == 1
    rows = list(csv.DictReader((tmp_path / "s3q-hover-aggressive-certify.csv").open()))
    assert len(rows) == int(N)
    feas = [row["feasible"] for row in rows]
    assert "0" in feas and "1" in feas
    bad = next(row for row in rows if row["feasible"] == "0")
    assert bad["utilisation"] == "inf" and bad["thrust_use_q1"] == "" and float(bad["slowdown"]) > 1
    good = rows[0]
    assert float(good["fz_N"]) == pytest.approx(-2.31 * 9.81) and 0 < float(good["utilisation"]) < 1
    for fig in ("utilisation", "orbit"):
        png = tmp_path / f"s3q-hover-aggressive-{fig}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if ".part" in p.name]


def test_time_scale_writes_a_retimed_task_that_certifies(tmp_path):
    r = _run("s3q-prototype", "s3q-hover-aggressive", "--samples", N, "--time-scale", "--json", "--out", str(tmp_path))
    assert r.exit_code == 1  # the task as given is still not certified
    ts = json.loads(r.stdout)["time_scale"]
    assert ts["status"] == "scaled" and ts["alpha"] > 1 and ts["retimed_certified"] and ts["below_certified"] is False
    retimed = tmp_path / "s3q-hover-aggressive-retimed.yaml"
    r2 = _run("s3q-prototype", str(retimed), "--samples", N)
    assert r2.exit_code == 0, r2.output
    # a feasible task: how much faster it could fly
    r3 = _run("s2q-prototype", "s2q-circle", "--samples", N, "--time-scale", "--out", str(tmp_path))
    assert r3.exit_code == 0 and "times faster" in r3.stdout


def test_hover_time_scale_is_static_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # without --out a retimed task would go to the current folder
    r = _run("s3q-prototype", "s3q-hover", "--samples", "5", "--time-scale", "--json")
    assert r.exit_code == 0
    d = json.loads(r.stdout)
    assert d["time_scale"]["status"] == "static" and d["time_scale"]["alpha"] == 0.0 and d["outputs"] == {}
    assert d["time_scale"]["speedup"] == "inf"
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--samples", "10", "--rate", "5"], "not both"),
        (["--samples", "1"], "'--samples': Input should be greater than or equal to 2"),  # typer's own check
        (["--rate", "0"], "must be a finite number > 0"),
        (["--solver", "bogus"], "'--solver': Value error, 'bogus' is not one of 'auto', 'socp'"),  # typer's Choice
        (["--rate", "1e308"], "option --rate: more than 200,000 samples"),  # was an OverflowError
        (["--time-optimal", "--max-speed", "1e308"], "option --max-speed: must be in [0.01, 1e+06] m/s"),
        (["--time-optimal", "--max-accel", "1e-300"], "option --max-accel: must be in [0.01, 1e+06] m/s^2"),
        (["--samples", "4000000"], "option --samples: 4000000 samples exceed the limit of 200,000: use fewer"),
        (["--rate", "1e9"], "option --rate: 30000000001 samples (30 s at 1e+09 Hz) exceed the limit of 200,000: use"),
    ],
)
def test_impossible_options_exit_2(args, words):
    r = _run("s3q-prototype", "s3q-hover", *args)
    assert r.exit_code == 2 and words in r.stderr


# ---- real subprocess: bad inputs give one line, exit 2, and no output files ----------------------
SUBPROCESS_CASES = {
    "malformed-yaml": ("s3q-prototype", BAD / "malformed.yaml", "malformed YAML"),
    "unknown-primitive": ("s3q-prototype", BAD / "unknown-primitive.yaml", "unknown primitive"),
    "malformed-csv": ("s3q-prototype", BAD / "csv-malformed.yaml", "lacks column"),
    "non-monotone": ("s3q-prototype", BAD / "csv-non-monotone.yaml", "backwards"),
    "duplicate-times": ("s3q-prototype", BAD / "csv-duplicate-times.yaml", "duplicate time"),
    "nan": ("s3q-prototype", BAD / "csv-nan.yaml", "finite"),
    "roll-on-s2q": ("s2q-prototype", BAD / "roll-task.yaml", "roll about its bar is not controllable"),
    "unknown-task": ("s3q-prototype", "no-such-task", "no such task file"),
}


@pytest.mark.parametrize("case", list(SUBPROCESS_CASES))
def test_bad_input_exits_2_with_one_line_in_a_real_process(case, tmp_path):
    design, task, words = SUBPROCESS_CASES[case]
    out = tmp_path / "out"
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "smqtool",
            "certify-trajectory",
            design,
            str(task),
            "--samples",
            "10",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0], p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""
    assert not out.exists() or not any(out.iterdir())


def test_time_scale_stages_a_folder_only_when_there_is_a_retimed_task_to_write(tmp_path, monkeypatch):
    """A static task has no retimed task: nothing is written, so no temporary folder may be made in the working
    folder (it may be read-only). The first certify_task version staged one for every --time-scale."""
    import smqtool.cli.certify as cmd

    staged = []
    real = cmd.staged_folder

    def spy(folder):
        staged.append(folder)
        return real(folder)

    monkeypatch.setattr(cmd, "staged_folder", spy)
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-hover", "--time-scale", "--samples", "5"])
    assert r.exit_code == 0, r.output
    assert staged == [] and list(tmp_path.iterdir()) == []
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--time-scale", "--samples", "20"])
    assert r.exit_code in (0, 1), r.output
    assert staged == [tmp_path] and [p.name for p in tmp_path.iterdir()] == ["s3q-rectangle-retimed.yaml"]
