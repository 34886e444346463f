"""Names and paths (issue 12, part 3): ./designs/ of the working directory before the bundled copy, every
command says which files it used, and written task folders can be moved."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.locate import designs_dir

runner = CliRunner()
SMQ = [sys.executable, "-m", "smqtool"]


def _local_copy(cwd: Path, rel: str, old: str, new: str) -> Path:
    src = designs_dir() / rel
    dst = cwd / "designs" / rel
    dst.parent.mkdir(parents=True, exist_ok=True)
    text = src.read_text(encoding="utf-8")
    assert old in text
    dst.write_text(text.replace(old, new, 1), encoding="utf-8")
    return dst


def test_a_local_design_wins_over_the_bundled_one(tmp_path, monkeypatch):
    """The issue's case: max_thrust 20 in ./designs/s3q-prototype.yaml changes the payload of the name."""
    bundled = json.loads(runner.invoke(app, ["check-design", "s3q-prototype", "--json"]).stdout)
    local = _local_copy(tmp_path, "s3q-prototype.yaml", "max_thrust: 11.8", "max_thrust: 20")
    monkeypatch.chdir(tmp_path)
    by_name = runner.invoke(app, ["check-design", "s3q-prototype", "--json"])
    by_path = runner.invoke(app, ["check-design", str(local), "--json"])
    assert by_name.exit_code == 0 and by_path.exit_code == 0
    a, b = json.loads(by_name.stdout), json.loads(by_path.stdout)
    # the same file, both ways; equal to 1e-12 relative, not bit for bit: two identical in-process computations
    # were seen to differ by 4e-14 in a full run (the cause was not found in smqtool's caches, see issue 23)
    assert a["source"] == str(local) and a["max_payload_kg"] == pytest.approx(b["max_payload_kg"], rel=1e-12)
    # 3 x 20 N instead of 3 x 11.8 N of thrust at level hover: (60 - 22.66) / g more payload, about 3.8 kg
    assert a["max_payload_kg"] > 3.0 > 1.5 > bundled["max_payload_kg"]
    human = runner.invoke(app, ["check-design", "s3q-prototype"])
    assert str(local) in human.stdout.replace("\n", "")


def test_a_local_task_and_scenario_win_over_the_bundled_ones(tmp_path, monkeypatch):
    task = _local_copy(tmp_path, "tasks/s3q-hover.yaml", "duration_s: 30.0", "duration_s: 2.0")
    scen = _local_copy(tmp_path, "scenarios/s3q-hover-lab.yaml", "name: s3q-hover-lab", "name: local-lab")
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-hover", "--json"])
    doc = json.loads(r.stdout)
    assert doc["task_file"] == str(task) and doc["duration_s"] == 2.0 and doc["samples"] == 201  # 100 Hz
    r = runner.invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--scenario", "s3q-hover-lab",
                            "--duration", "0.1", "--no-sets", "--out", str(tmp_path / "o")])  # fmt: skip
    assert r.exit_code == 0, r.output
    assert f"scenario file: {scen}" in r.stdout and f"task file: {task}" in r.stdout
    assert json.loads((tmp_path / "o" / "metrics.json").read_text())["scenario"] == "local-lab"
    # a name without a local copy still comes from the bundled folder
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--samples", "11"])
    assert f"task file: {designs_dir() / 'tasks' / 's3q-rectangle.yaml'}" in r.stdout


SWEEP = textwrap.dedent("""\
    name: tiny
    base: s3q-prototype
    frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
    parameters:
      polygon.n: {values: [3]}
      polygon.circumradius_m: {values: [0.6]}
    constraints:
      - max_payload_kg >= 0.5
    objectives:
      - maximize: hover_margin
    best: 1
    """)
OPTIMIZE = SWEEP.replace("{values: [0.6]}", "{bounds: [0.4, 0.8]}").replace("best: 1\n", "") + (
    "optimizer: {seed: 0, maxiter: 1, popsize: 1}\n"
)


def _cases(tmp: Path) -> list[tuple[list[str], list[str]]]:
    d = str(designs_dir() / "s3q-prototype.yaml")
    task = str(designs_dir() / "tasks" / "s3q-hover.yaml")
    scen = str(designs_dir() / "scenarios" / "s3q-hover-lab.yaml")
    gains = tmp / "gains.yaml"
    gains.write_text("k_x: 30\nk_r: 12\nk_v: 8\neta: [1.0, 1.1, 1.2]\n")
    (tmp / "sweep.yaml").write_text(SWEEP)
    (tmp / "opt.yaml").write_text(OPTIMIZE)
    fs = ["--directions", "16", "--refine", "0"]
    return [
        (["feasible-set", "compute", "s3q-prototype", *fs], [f"design file: {d}"]),
        (["feasible-set", "plot", "s3q-prototype", *fs, "--out", str(tmp / "p"), "--dpi", "20"], [f"design file: {d}"]),
        (["allocate", "s3q-prototype", "--hover"], [f"design file: {d}"]),
        (["certify-trajectory", "s3q-prototype", "s3q-hover", "--samples", "11"],
         [f"design file: {d}", f"task file: {task}"]),
        (["simulate", "s3q-prototype", "s3q-hover", "--scenario", "s3q-hover-lab", "--gains", str(gains),
          "--duration", "0.1", "--no-sets", "--out", str(tmp / "s")],
         [f"design file: {d}", f"task file: {task}", f"scenario file: {scen}", f"gains file: {gains}"]),
        (["compare", "s3q-prototype", "s2q-prototype", "--directions", "16", "--task", "s3q-hover"],
         [f"design file: {d}", f"design file: {designs_dir() / 's2q-prototype.yaml'}", f"task file: {task}"]),
        (["export", "mjcf", "s3q-prototype", "--out", str(tmp / "m.xml")], [f"design file: {d}"]),
        (["design", "sweep", str(tmp / "sweep.yaml"), "--out", str(tmp / "sw"), "--workers", "0"],
         [f"sweep file: {tmp / 'sweep.yaml'}", f"base design file: {d}"]),
        (["design", "optimize", str(tmp / "opt.yaml"), "--out", str(tmp / "op"), "--workers", "0", "--budget", "2"],
         [f"sweep file: {tmp / 'opt.yaml'}", f"base design file: {d}"]),
    ]  # fmt: skip


@pytest.mark.parametrize("index", range(9))
def test_every_command_says_which_files_it_used(tmp_path, monkeypatch, index):
    monkeypatch.chdir(tmp_path)  # no ./designs here: the bundled files are used
    args, lines = _cases(tmp_path)[index]
    r = runner.invoke(app, args)
    assert r.exit_code in (0, 1), r.output
    out = r.stdout.splitlines()
    for line in lines:
        assert line in out, (line, r.stdout)


def test_json_stdout_has_no_file_lines():
    r = runner.invoke(app, ["allocate", "s3q-prototype", "--hover", "--json"])
    json.loads(r.stdout)
    assert "design file:" not in r.stdout


def test_retimed_task_folders_moved_with_mv_still_certify(tmp_path):
    """Real processes: certify --time-scale --time-optimal --out F, `mv F` elsewhere, certify both moved
    retimed tasks: exit 0 (the verdict of the first run is the time-optimal task's)."""
    out = tmp_path / "results"
    p = subprocess.run([*SMQ, "certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--samples", "101",
                        "--grid", "30", "--time-scale", "--time-optimal", "--json", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)  # fmt: skip
    assert p.returncode == 0, p.stderr
    outputs = json.loads(p.stdout)["outputs"]
    names = [Path(outputs[k]).name for k in ("retimed_task", "time_optimal_task")]
    for f in out.iterdir():  # no absolute path below the header comment of any written task file
        if f.suffix == ".yaml":
            body = "".join(ln for ln in f.read_text().splitlines(keepends=True) if not ln.startswith("#"))
            assert str(tmp_path) not in body and str(designs_dir()) not in body, f
    archive = tmp_path / "elsewhere" / "archive"
    archive.parent.mkdir()
    subprocess.run(["mv", str(out), str(archive)], check=True)
    assert not out.exists()
    code = (
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from smqtool.cli import app\n"
        "for task in sys.argv[1:]:\n"
        "    r = CliRunner().invoke(app, ['certify-trajectory', 's3q-prototype', task, '--samples', '121'])\n"
        "    print(r.exit_code, r.stdout.splitlines()[1] if r.exit_code == 0 else r.output)\n"
    )  # one process certifies both moved tasks (saves a start-up)
    p = subprocess.run([sys.executable, "-c", code, *(str(archive / n) for n in names)], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path / "elsewhere")  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == [f"0 task file: {archive / n}" for n in names], p.stdout


def test_a_retimed_task_written_to_the_working_folder_is_self_contained(tmp_path, monkeypatch):
    """--time-scale without --out writes into the working folder; that folder can be moved too."""
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-figure-eight", "--samples", "200",
                            "--time-scale"])  # fmt: skip
    assert r.exit_code in (0, 1), r.output
    assert sorted(p.name for p in work.iterdir()) == ["s3q-figure-eight-retimed.csv", "s3q-figure-eight-retimed.yaml"]
    shutil.move(str(work), str(tmp_path / "moved"))
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "moved/s3q-figure-eight-retimed.yaml"])
    assert r.exit_code in (0, 1) and "error" not in r.stderr, r.output
