"""``smqtool design sweep|optimize`` through CliRunner: outputs, exit codes, one-line errors."""

import textwrap

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

SMALL = textwrap.dedent("""\
    name: small
    base: s3q-prototype
    frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
    parameters:
      polygon.n: {values: [3, 4]}
      polygon.side_m: {values: [0.9]}
    constraints:
      - max_payload_kg >= 1.0
    objectives:
      - minimize: mass_kg
    best: 1
    """)


def _file(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _one_line_error(r, *parts):
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    for part in parts:
        assert part in lines[0], lines[0]


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        (
            "polygon.side_m: {values: [0.9]}",
            "polygon.side_m: {values: [0.9]}\n  wingspan: {values: [1]}",
            "parameters.wingspan: unknown parameter",
        ),
        ("max_payload_kg >= 1.0", "payload >= 1.0", "constraints[0]: unknown metric 'payload'"),
        ("minimize: mass_kg", "minimize: tasks.s3q-rectangle.speed", "objectives[0].minimize: unknown metric"),
        ("{values: [3, 4]}", "{values: [3, 4], bounds: [3, 5]}", "parameters.polygon.n: give exactly one of"),
        ("best: 1", "best: -1", "best: must be >= 0"),
    ],
)
def test_bad_sweep_file_exits_2_with_one_line(tmp_path, old, new, field):
    p = _file(tmp_path, SMALL.replace(old, new))
    r = runner.invoke(app, ["design", "sweep", str(p), "--out", str(tmp_path / "o"), "--workers", "0"])
    _one_line_error(r, str(p), field)
    assert not (tmp_path / "o").exists()


def test_budget_and_options(tmp_path):
    p = _file(tmp_path, SMALL)
    r = runner.invoke(app, ["design", "sweep", str(p), "--out", str(tmp_path / "o"), "--budget", "1"])
    _one_line_error(r, "--budget", "2 candidates, more than the budget of 1")
    r = runner.invoke(app, ["design", "sweep", str(p), "--out", str(tmp_path / "o"), "--workers", "-1"])
    _one_line_error(r, "--workers")
    r = runner.invoke(app, ["design", "optimize", str(p), "--out", str(tmp_path / "o"), "--workers", "0"])
    _one_line_error(r, "parameters.polygon.n: optimize needs bounds")


def test_sweep_writes_every_output_and_best_design_checks(tmp_path):
    p = _file(tmp_path, SMALL)
    out = tmp_path / "o"
    r = runner.invoke(app, ["design", "sweep", str(p), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 0, r.output
    for f in ("results.csv", "pareto.csv", "report.html"):
        assert (out / f).is_file()
    (best,) = sorted((out / "best").glob("*.yaml"))
    assert best.name == "01-small-c0.yaml"  # the triangle is lighter than the square
    html = (out / "report.html").read_text()
    assert html.count("<img") == 3  # Pareto scatter, metrics vs parameters, the best design's feasible sets
    r2 = runner.invoke(app, ["check-design", str(best), "--json"])
    assert r2.exit_code == 0, r2.output
    r3 = runner.invoke(app, ["design", "sweep", str(p), "--out", str(out), "--workers", "0"])
    assert r3.exit_code == 0 and "0 evaluated, 2 resumed" in r3.stdout


def test_ctrl_c_before_any_row_says_nothing_was_written(tmp_path, monkeypatch):
    import smqtool.studio.sweep as sweep

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "run_sweep", interrupted)
    r = runner.invoke(
        app, ["design", "sweep", str(_file(tmp_path, SMALL)), "--out", str(tmp_path / "o"), "--workers", "0"]
    )
    assert r.exit_code == 130
    assert [ln for ln in r.stderr.splitlines() if ln.startswith("interrupted")] == [
        "interrupted before any candidate finished: nothing was written"
    ]
    assert not (tmp_path / "o").exists()


def test_optimize_finds_the_lightest_quadrotors(tmp_path):
    text = textwrap.dedent("""\
        name: opt
        base: s3q-prototype
        parameters:
          quad_mass_kg: {bounds: [0.3, 0.9]}
        constraints:
          - hover_margin >= 0
        objectives:
          - maximize: max_payload_kg
        optimizer: {seed: 1, maxiter: 3, popsize: 3}
        """)
    out = tmp_path / "o"
    r = runner.invoke(app, ["design", "optimize", str(_file(tmp_path, text)), "--out", str(out), "--workers", "0"])
    assert r.exit_code == 0, r.output
    head, *rows = (out / "history.csv").read_text().splitlines()
    assert head == "generation,evaluations,feasible,max_payload_kg,violation,quad_mass_kg"
    scores = [float(x.split(",")[3]) for x in rows]
    assert scores == sorted(scores) and len(rows) >= 1  # the best (maximised) payload never gets worse
    assert (out / "convergence.png").stat().st_size > 1000
    from smqtool.io.loader import load_design

    p = load_design(out / "opt-optimum.yaml").platform
    assert p.quadrotors[0].mass < 0.45  # payload falls with quadrotor mass: the optimum is near the lower bound


def test_scheduler_from_the_environment_gives_the_serial_table(tmp_path, monkeypatch):
    from distributed import LocalCluster

    from smqtool.parallel import open_backend
    from smqtool.studio.spec import read_spec
    from smqtool.studio.sweep import run_sweep

    p = _file(tmp_path, SMALL)
    with open_backend(0) as b:
        run_sweep(read_spec(p), tmp_path / "serial", b)
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster:
        monkeypatch.setenv("SMQTOOL_DASK_SCHEDULER", cluster.scheduler_address)
        r = runner.invoke(app, ["design", "sweep", str(p), "--out", str(tmp_path / "dask")])
    assert r.exit_code == 0, r.output
    assert "evaluated: Dask cluster at" in r.stdout
    assert (tmp_path / "dask" / "results.csv").read_text() == (tmp_path / "serial" / "results.csv").read_text()


def test_unreachable_scheduler_is_one_line(tmp_path):
    p = _file(tmp_path, SMALL)
    r = runner.invoke(
        app, ["design", "sweep", str(p), "--out", str(tmp_path / "o"), "--scheduler", "tcp://127.0.0.1:9"]
    )
    _one_line_error(r, "--scheduler", "cannot connect")


def test_sweep_out_below_a_file_is_refused_before_the_progress_bar(tmp_path):
    """The refusal used to come after the progress bar had started: 2 lines on stderr (issue 14)."""
    (tmp_path / "f.txt").write_text("x")
    out = str(tmp_path / "f.txt" / "o")
    r = runner.invoke(app, ["design", "sweep", "designs/sweeps/bar-vs-task.yaml", "--workers", "0", "--out", out])
    assert r.exit_code == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and "option --out: cannot create folder" in r.stderr
