"""Ctrl-C in design sweep / optimize: the closing message tells the truth, Dask workers die quietly (issue 22).

The subprocess tests send SIGINT to the whole process group, as a terminal's Ctrl-C does (the Dask
worker processes get it too); whichever phase it lands in, the message must match what is on disk.
"""

import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

from tests.cli.test_design_cmd import SMALL  # noqa: E402  (the same small sweep file)

#: Candidates of the interrupted sweep: enough that 6 s after the workers start it is still running on an idle
#: machine (400 finished before the signal once, in CI).
N_CANDIDATES = 1000


def _rows(path: Path) -> int:
    lines = path.read_text().splitlines()
    return len(lines) - 1


def test_ctrl_c_while_writing_the_outputs_removes_the_derived_files(tmp_path, monkeypatch):
    """Interrupted after every row: results.csv stays (all rows), pareto.csv / best/ / report.html go, and the
    message says so (it used to say "no partial output was kept" and leave them)."""
    import smqtool.report.studio as files

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(files, "write_sweep_report", interrupted)
    f = tmp_path / "s.yaml"
    f.write_text(SMALL)
    out = tmp_path / "o"
    r = runner.invoke(app, ["design", "sweep", str(f), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 130
    (line,) = [ln for ln in r.stderr.splitlines() if ln.startswith("interrupted")]
    assert line.startswith("interrupted while writing the outputs: all 2 rows are kept in ")
    assert "(pareto.csv, best/ removed" in line and "nothing is evaluated again" in line
    assert sorted(p.name for p in out.iterdir()) == ["results.csv"]
    assert _rows(out / "results.csv") == 2
    monkeypatch.undo()
    r = runner.invoke(app, ["design", "sweep", str(f), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 0 and "0 evaluated, 2 resumed" in r.stdout
    assert (out / "pareto.csv").is_file() and (out / "report.html").is_file()


def test_ctrl_c_while_writing_the_optimum_keeps_nothing(tmp_path, monkeypatch):
    import smqtool.report.studio as rs

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(rs, "plot_convergence", interrupted)  # after the design file and history.csv
    f = tmp_path / "o.yaml"
    f.write_text(
        textwrap.dedent("""\
            name: opt
            base: s3q-prototype
            parameters:
              quad_mass_kg: {bounds: [0.3, 0.9]}
            objectives:
              - maximize: max_payload_kg
            optimizer: {seed: 1, maxiter: 1, popsize: 2}
            """)
    )
    out = tmp_path / "out"
    r = runner.invoke(app, ["design", "optimize", str(f), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 130
    assert [ln for ln in r.stderr.splitlines() if ln.strip()] == ["interrupted: no partial output was kept"]
    assert not out.exists() or not any(out.iterdir())


def _sweep_file(tmp_path: Path, samples: int) -> Path:
    from smqtool.io.locate import sweeps_dir

    text = (sweeps_dir() / "capability-sobol.yaml").read_text().replace("samples: 1000", f"samples: {samples}")
    f = tmp_path / "sobol.yaml"
    f.write_text(text)
    return f


def _live_in_group(pgid: int) -> list[str]:
    live = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2 :].split()
        if int(fields[2]) == pgid and fields[0] != "Z":
            live.append(f"{d.name} {stat[: stat.rfind(')') + 1]}")
    return live


def _workers_in_group(pgid: int) -> int:
    n = 0
    for d in Path("/proc").iterdir():
        try:
            if d.name.isdigit() and os.getpgid(int(d.name)) == pgid and b"spawn_main" in (d / "cmdline").read_bytes():
                n += 1
        except OSError:
            pass
    return n


@pytest.mark.skipif(sys.platform != "linux", reason="process groups and /proc")
@pytest.mark.parametrize("after", [0.3, 6.0], ids=["during-start-up", "mid-sweep"])
def test_sigint_to_the_process_group_of_a_dask_sweep(tmp_path, after):
    """SIGINT ``after`` s once both worker processes exist (0.3 s: they are still importing, the cluster is not up)."""
    f = _sweep_file(tmp_path, N_CANDIDATES)
    out = tmp_path / "out"
    env = dict(os.environ, SMQTOOL_COMPILE_NOTICE="0", COLUMNS="200")
    cmd = [sys.executable, "-m", "smqtool", "design", "sweep", str(f), "--out", str(out), "--workers", "2"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                         start_new_session=True)  # fmt: skip
    deadline = time.monotonic() + 60.0
    while _workers_in_group(p.pid) < 2 and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.02)
    time.sleep(after)
    os.killpg(p.pid, signal.SIGINT)  # what a terminal does: every process of the foreground group
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err  # the workers die quietly
    lines = [ln for ln in err.splitlines() if ln.startswith("interrupted")]
    assert len(lines) == 1, err
    kept = rf"interrupted: (\d+) of {N_CANDIDATES} rows are kept in (\S+); rerun the same command to resume$"
    m = re.match(kept, lines[0])
    done = re.match(rf"interrupted while writing the outputs: all {N_CANDIDATES} rows are kept in (\S+) ", lines[0])
    if m:
        assert Path(m.group(2)) == out / "results.csv" and _rows(out / "results.csv") == int(m.group(1))
        assert sorted(x.name for x in out.iterdir()) == ["results.csv"]
    elif done:  # a fast machine finished every row before the signal: it came during the final writing
        assert Path(done.group(1)) == out / "results.csv" and _rows(out / "results.csv") == N_CANDIDATES
        assert sorted(x.name for x in out.iterdir()) == ["results.csv"]  # pareto.csv, best/ removed, as it says
    else:  # before any row finished (the cluster was still starting)
        assert lines[0] in (
            "interrupted before any candidate finished: nothing was written",
            "interrupted: no partial output was kept",
        ), lines[0]
        assert not out.exists()
    deadline = time.monotonic() + 20.0
    while _live_in_group(p.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _live_in_group(p.pid)  # no worker process left behind
