"""``certify-trajectory --time-optimal``: files, JSON, exit codes (CliRunner and a real subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def test_time_optimal_writes_a_task_that_certifies(tmp_path: Path) -> None:
    r = runner.invoke(
        app,
        [
            "certify-trajectory",
            "s3q-prototype",
            "s3q-hover-aggressive",
            "--time-optimal",
            "--grid",
            "40",
            "--samples",
            "101",
            "--json",
            "--out",
            str(tmp_path),
        ],
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    to = doc["time_optimal"]
    assert to["retimed_certified"] is True and to["profile_infeasible_samples"] == 0
    assert to["duration_s"] < to["uniform_duration_s"]
    assert to["check_samples"] == 4 * to["grid_intervals"] + 1
    for key in ("retimed_task", "retimed_csv", "speed_profile"):
        assert Path(doc["outputs"][key]).is_file()
    # the written task is accepted by certify-trajectory itself
    r2 = runner.invoke(app, ["certify-trajectory", "s3q-prototype", doc["outputs"]["retimed_task"], "--samples", "161"])
    assert r2.exit_code == 0, r2.output


def test_bad_options_and_hover_exit_2(tmp_path: Path) -> None:
    r = runner.invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--time-optimal", "--grid", "1"]
    )
    assert r.exit_code == 2 and "--grid" in r.output
    r = runner.invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--time-optimal", "--safety", "1.5"]
    )
    assert r.exit_code == 2 and "--safety" in r.output
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "smqtool",
            "certify-trajectory",
            "s3q-prototype",
            "s3q-hover",
            "--time-optimal",
            "--samples",
            "11",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "hover has no path" in p.stderr and "Traceback" not in p.stderr
    assert not list(tmp_path.glob("*time-optimal*"))


_CORNER = """name: corner
trajectory:
  primitive: waypoints
  points:
    - {position: [0.0, 0.0, -1.5]}
    - {position: [0.0, 1.0, -1.5], duration_s: 1.5}
    - {position: [1.0, 1.0, -1.5], duration_s: 1.5}
"""


def test_time_optimal_through_an_interior_stop_writes_a_task_that_loads_and_certifies(tmp_path: Path) -> None:
    """The written profile has s_dot = 0 at the waypoint corner; the reader accepts its own file (issue 14)."""
    task = tmp_path / "corner.yaml"
    task.write_text(_CORNER, encoding="utf-8")
    out = tmp_path / "out"
    argv = ["certify-trajectory", "s3q-prototype", str(task), "--time-optimal", "--grid", "30", "--samples", "61"]
    r = runner.invoke(app, [*argv, "--json", "--out", str(out)])
    assert r.exit_code in (0, 1), r.output
    doc = json.loads(r.output)
    to = doc["time_optimal"]
    assert to["retimed_error"] is None and to["retimed_certified"] is True, to
    csv_lines = Path(doc["outputs"]["retimed_csv"]).read_text(encoding="utf-8").splitlines()
    stops = [ln for ln in csv_lines[2:-1] if ln.split(",")[1] == "0"]
    assert stops, "the profile should stop at the corner"
    r2 = runner.invoke(app, ["certify-trajectory", "s3q-prototype", doc["outputs"]["retimed_task"], "--samples", "121"])
    assert r2.exit_code == 0, r2.output


def test_time_scale_and_time_optimal_together_name_both_retimed_tasks(tmp_path: Path) -> None:
    argv = ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "101", "--grid", "30"]
    r = runner.invoke(app, [*argv, "--time-scale", "--time-optimal", "--json", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    outs = json.loads(r.output)["outputs"]
    assert Path(outs["retimed_task"]).name == "s3q-hover-aggressive-retimed.yaml"
    assert Path(outs["time_optimal_task"]).name == "s3q-hover-aggressive-time-optimal.yaml"
    assert all(Path(outs[k]).is_file() for k in ("retimed_task", "time_optimal_task", "retimed_csv"))


def test_written_retimed_tasks_still_certify_after_their_folder_is_moved(tmp_path: Path) -> None:
    """Retimed tasks refer to what they need by relative paths, copied beside them (issue 12)."""
    out = tmp_path / "out"
    argv = ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "101", "--grid", "30"]
    r = runner.invoke(app, [*argv, "--time-scale", "--time-optimal", "--json", "--out", str(out)])
    assert r.exit_code == 0, r.output
    outs = json.loads(r.output)["outputs"]
    assert (out / "s3q-hover-aggressive-time-optimal-base.yaml").is_file()
    text = Path(outs["time_optimal_task"]).read_text(encoding="utf-8")
    assert str(tmp_path) not in text.split("\n", 3)[-1]  # no absolute paths below the header
    moved = tmp_path / "archive" / "moved"
    moved.parent.mkdir()
    out.rename(moved)
    for key in ("time_optimal_task", "retimed_task"):
        task = moved / Path(outs[key]).name
        r2 = runner.invoke(app, ["certify-trajectory", "s3q-prototype", str(task), "--samples", "121"])
        assert r2.exit_code == 0, (key, r2.output)


def test_time_scaled_sampled_task_carries_its_csv(tmp_path: Path) -> None:
    out = tmp_path / "out"
    argv = ["certify-trajectory", "s3q-prototype", "s3q-figure-eight", "--samples", "200", "--time-scale"]
    r = runner.invoke(app, [*argv, "--json", "--out", str(out)])
    assert r.exit_code in (0, 1), r.output
    assert (out / "s3q-figure-eight-retimed.csv").is_file()
    moved = tmp_path / "moved"
    out.rename(moved)
    r2 = runner.invoke(app, ["certify-trajectory", "s3q-prototype", str(moved / "s3q-figure-eight-retimed.yaml")])
    assert r2.exit_code in (0, 1), r2.output


def test_an_interrupt_after_the_retimed_task_was_written_leaves_nothing_behind(tmp_path: Path, monkeypatch) -> None:
    """Ctrl-C while the certification files are written, after the time-optimal task and its plot: no file stays."""
    import smqtool.report.certify_plot as certify_plot

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(certify_plot, "write_certification_outputs", interrupted)
    out = tmp_path / "results"
    argv = ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--samples", "161", "--grid", "60"]
    r = runner.invoke(app, [*argv, "--time-optimal", "--time-scale", "--out", str(out)])
    assert r.exit_code == 130, r.output
    assert list(tmp_path.iterdir()) == []  # no folder, no retimed task, no plot, no temporary folder
    monkeypatch.undo()
    r = runner.invoke(app, [*argv, "--time-optimal", "--time-scale", "--out", str(out)])
    assert r.exit_code == 0, r.output
    names = {p.name for p in out.iterdir()}
    assert {"s3q-rectangle-time-optimal.yaml", "s3q-rectangle-retimed.yaml", "s3q-rectangle-certify.csv"} <= names
    assert not any(n.startswith(".") for n in names)


def test_time_optimal_exits_1_when_its_retimed_task_is_not_certified(tmp_path: Path) -> None:
    """A 2-interval grid without a safety margin: the profile is optimal on the grid but violates the limits
    between its points, so the retimed task fails the dense check; the exit code says so (like --time-scale's
    verdict, issue 12)."""
    argv = ["certify-trajectory", "s3q-prototype", "s3q-rectangle-aggressive", "--time-optimal", "--grid", "2",
            "--safety", "0", "--samples", "101", "--out", str(tmp_path)]  # fmt: skip
    r = runner.invoke(app, [*argv, "--json"])
    assert r.exit_code == 1, r.output
    to = json.loads(r.stdout)["time_optimal"]
    assert to["retimed_certified"] is False and to["retimed_error"] is None
    r = runner.invoke(app, argv)
    assert r.exit_code == 1 and "NOT certified" in r.stdout  # the retimed task's verdict, printed
