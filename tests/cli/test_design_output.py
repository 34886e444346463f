"""What design sweep / optimize print: no feasible candidate, widths, plurals, workers, help (issue 22)."""

import textwrap

import pytest
from rich.console import Console
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

ONE = textwrap.dedent("""\
    name: one
    base: s3q-prototype
    frame_model: {hub_mass_kg: 0.15, arm_mass_kg_per_m: 0.35}
    parameters:
      polygon.n: {values: [PLACEHOLDER_N]}
      polygon.circumradius_m: {values: [0.3, 0.6]}
    constraints:
      - max_payload_kg >= 2.9
      - hover_margin >= 5
    objectives:
      - minimize: mass_kg
    """)


def _sweep(tmp_path, text, *extra):
    f = tmp_path / "s.yaml"
    f.write_text(text)
    return runner.invoke(app, ["design", "sweep", str(f), "--out", str(tmp_path / "o"), *extra])


def test_no_feasible_candidate_says_which_constraint_failed_and_who_came_closest(tmp_path):
    r = _sweep(tmp_path, ONE.replace("PLACEHOLDER_N", "5, 6"), "--workers", "0")
    assert r.exit_code == 1, r.output
    out = r.stdout
    assert "Pareto front" not in out  # no empty table
    assert "no candidate meets every constraint (4 of 4 with status ok):" in out
    assert "max_payload_kg >= 2.9: failed by 4 of the 4 ok" in out
    assert "hover_margin >= 5: failed by 0 of the 4 ok" in out
    # the hexagon at 0.3 m carries 2.837 kg: the closest
    assert "closest: candidate 2 (polygon.n = 6, polygon.circumradius_m = 0.3): max_payload_kg = 2.837" in out


def test_plurals_and_one_line_summary(tmp_path):
    text = ONE.replace("PLACEHOLDER_N", "6").replace("[0.3, 0.6]", "[0.3]").replace("2.9", "2.5")
    r = _sweep(tmp_path, text, "--workers", "0")
    assert r.exit_code == 0, r.output
    assert "one: 1 candidate (1 evaluated, 0 resumed); 1 meets every constraint" in r.stdout
    assert "Pareto front (1 candidate, best first)" in r.stdout
    assert "1 candidates" not in r.output


def test_piped_output_is_not_cut(tmp_path):
    """CliRunner's stdout is not a terminal: full width, as in a log (no "polygo…", no "0.35…")."""
    text = ONE.replace("PLACEHOLDER_N", "4, 5, 6").replace("2.9", "1.5")
    r = _sweep(tmp_path, text, "--workers", "0")
    assert r.exit_code == 0, r.output
    assert "…" not in r.stdout and "…" not in r.stderr
    assert "polygon.circumradius_m" in r.stdout and "max_payload_kg" in r.stdout
    header = next(ln for ln in r.stdout.splitlines() if "cand." in ln)
    assert len(header) > 80  # one row per candidate, wider than 80 columns


def test_terminal_tables_fit_80_columns_without_cutting_names():
    from smqtool.report.studio import candidate_tables

    names = ["polygon.n", "polygon.circumradius_m", "tilt.outward_deg", "mass_kg", "hover_margin",
             "max_payload_kg", "tasks.s3q-rectangle.certified"]  # fmt: skip
    cells = [["4", "0.4", str(t), "3.11", "9.636", "1.701", "yes"] for t in range(9)]
    con = Console(width=80, record=True, color_system=None)
    tables = candidate_tables(con, "Pareto front", names, [str(10 + i) for i in range(9)], cells)
    assert len(tables) >= 2  # transposed, in blocks
    for t in tables:
        con.print(t)
    text = con.export_text()
    assert max(len(ln) for ln in text.splitlines()) <= 80
    assert "…" not in text
    for n in names:
        assert n in text
    assert all(str(10 + i) in text for i in range(9))
    wide = Console(width=200, record=True, color_system=None)
    assert len(candidate_tables(wide, "Pareto front", names, ["1"], [cells[0]])) == 1  # fits: one row per candidate


def test_workers_beyond_the_cores_warn(tmp_path, monkeypatch):
    import smqtool.parallel as backend

    monkeypatch.setattr(backend, "cores", lambda: 2)
    f = tmp_path / "s.yaml"
    f.write_text(ONE.replace("PLACEHOLDER_N", "6").replace("[0.3, 0.6]", "[0.3]").replace("2.9", "2.5"))
    r = runner.invoke(app, ["design", "sweep", str(f), "--out", str(tmp_path / "o"), "--workers", "3"])
    assert r.exit_code == 0, r.output
    assert "warning: --workers 3 is more than the 2 cores of this machine" in r.stderr
    assert "Dask LocalCluster of 3 worker processes" in r.stdout


def test_small_sweep_without_workers_runs_serially(tmp_path):
    """Default --workers: 2 candidates are far below the cluster's start-up cost, so no process is started."""
    r = _sweep(tmp_path, ONE.replace("PLACEHOLDER_N", "6"))
    assert r.exit_code == 1, r.output
    assert "evaluated: serial (in this process; too little work to gain from worker processes)" in r.stdout


def test_one_worker_is_singular(tmp_path):
    r = _sweep(tmp_path, ONE.replace("PLACEHOLDER_N", "6").replace("[0.3, 0.6]", "[0.3]"), "--workers", "1")
    assert r.exit_code == 1, r.output
    assert "Dask LocalCluster of 1 worker process" in r.stdout and "1 worker processes" not in r.stdout


@pytest.mark.parametrize("cmd", ["sweep", "optimize"])
def test_help_summaries_are_whole_sentences(cmd):
    r = runner.invoke(app, ["design", "--help"], env={"COLUMNS": "80"})
    line = next(ln for ln in r.stdout.splitlines() if ln.strip().startswith(cmd))
    assert not line.rstrip().endswith("...") and line.rstrip().endswith("."), line
