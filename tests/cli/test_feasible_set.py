"""``smqtool feasible-set compute|plot`` through CliRunner and a real subprocess."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

TOP_KEYS = {
    "design",
    "source",
    "slice",
    "method",
    "directions",
    "refine",
    "G",
    "G_feasible",
    "G_in_interior",
    "full_dimensional",
    "hover_margin_N",
    "characteristic_length_m",
    "sets",
}
SET_KEYS = {
    "set",
    "unit",
    "dimension",
    "measure",
    "normal",
    "directions",
    "method",
    "hausdorff_bound",
    "diameter",
    "relative_bound",
    "measure_inner",
    "measure_outer",
    "G_point",
    "G_margin",
}


def _json(args):
    r = runner.invoke(app, ["feasible-set", "compute", *args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_compute_json_keys_and_verdicts():
    d = _json(["s2q-prototype", "--directions", "200"])
    assert TOP_KEYS <= set(d) and set(d["sets"]) == {"force", "moment"}
    for s in d["sets"].values():
        assert SET_KEYS <= set(s)
        assert s["measure_inner"] <= s["measure_outer"]
        assert s["G_margin"]["lower"] <= s["G_margin"]["upper"]
    assert d["G_feasible"] and d["G_in_interior"] and not d["full_dimensional"]
    m = d["sets"]["moment"]
    assert m["dimension"] == 2 and m["measure"] == "area" and np.allclose(m["normal"], [1, 0, 0])


def test_compute_table_and_hover_slice():
    r = runner.invoke(app, ["feasible-set", "compute", "s3q-prototype", "--directions", "60", "--slice", "hover"])
    assert r.exit_code == 0, r.output
    assert "force | moment = G" in r.stdout and "Hausdorff bound" in r.stdout and "G in the interior: True" in r.stdout


def test_compute_out_writes_meshes_and_tables(tmp_path):
    d = _json(["s3q-prototype", "--directions", "100", "--out", str(tmp_path), "--format", "obj", "--tables", "json"])
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted(
        [f"s3q-prototype-{b}-{k}.obj" for b in ("force", "moment") for k in ("inner", "outer")]
        + ["s3q-prototype-force.json", "s3q-prototype-moment.json"]
    )
    assert sorted(os.path.basename(f) for f in d["files"]) == names


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["compute", "no-such-design"], "no such design"),
        (
            ["compute", "s3q-prototype", "--format", "fbx"],
            "Invalid value for '--format': Value error, 'fbx' is not one of",
        ),
        (["compute", "s3q-prototype", "--tables", "xml"], "Invalid value for '--tables'"),
        (
            ["compute", "s3q-prototype", "--directions", "0"],
            "Invalid value for '--directions': Input should be greater than or equal to 8",
        ),
        (["compute", "s3q-prototype", "--directions", "-5"], "'--directions'"),
        (
            ["compute", "s3q-prototype", "--directions", "abc"],
            "Invalid value for '--directions': Input should be a valid integer",
        ),
        (["compute", "s3q-prototype", "--refine", "-1"], "Invalid value for '--refine'"),
        (["compute", "s3q-prototype", "--slice", "top"], "Invalid value for '--slice'"),
        (["plot", "s3q-prototype", "--out", "x.png", "--directions", "0"], "'--directions'"),
        # over the library's MAX_DIRECTIONS: typer's one line, as compare's (was a hand-written check)
        (["compute", "s3q-prototype", "--directions", "50001"], "Invalid value for '--directions'"),
        (["plot", "s3q-prototype", "--out", "x.png", "--directions", "50001"], "Invalid value for '--directions'"),
        (["plot", "s3q-prototype", "--out", "figs", "--format", "gif"], "'--format'"),
        (["plot", "s3q-prototype", "--out", "x.png", "--format", "pdf"], "option --format: pdf contradicts"),
        (["plot", "s3q-prototype", "--out", "x.png", "--dpi", "0"], "'--dpi'"),
        (["plot", "s3q-prototype", "--out", "x.png", "--dpi", "2"], "'--dpi'"),  # fonts cannot rasterise
        (["plot", "s3q-prototype", "--out", "x.png", "--dpi", "100000"], "'--dpi'"),  # out of memory
    ],
)
def test_bad_options_exit_2_with_one_line(args, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # relative --out paths: nothing may be created there
    r = runner.invoke(app, ["feasible-set", *args])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and needle in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []


def test_non_numeric_wrench_file_exits_2_and_writes_nothing(tmp_path):
    w = tmp_path / "w.csv"
    w.write_text("0,0,0,-22,0,0,0\n0.1,0,0,oops,0,0,0\n")
    fig = tmp_path / "fig.png"
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--out", str(fig), "--wrenches", str(w)])
    assert r.exit_code == 2
    assert r.stderr.strip() == f"error: feasible-set plot: {w}: line 2, column u_f3: not a number: 'oops'"
    assert not fig.exists()


def test_plot_with_wrench_overlay(tmp_path):
    P_G = [0.0, 0.0, -22.6611]
    t = np.linspace(0, 1, 12)
    rows = [[tt, 3 * np.cos(6 * tt) * k, 3 * np.sin(6 * tt) * k, P_G[2], 0, 0, 0] for k in (1, 8) for tt in t]
    w = tmp_path / "w.csv"
    w.write_text("t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    fig = tmp_path / "fig.png"
    r = runner.invoke(
        app,
        [
            "feasible-set",
            "plot",
            "s3q-prototype",
            "--out",
            str(fig),
            "--wrenches",
            str(w),
            "--directions",
            "150",
            "--dpi",
            "50",
        ],
    )
    assert r.exit_code == 0, r.output
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "12 of 24 wrench samples feasible" in r.stdout  # radius 3 N inside, 24 N outside


def test_real_subprocess_plot_s2q(tmp_path):
    fig = tmp_path / "s2q.png"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "smqtool",
            "feasible-set",
            "plot",
            "s2q-prototype",
            "--out",
            str(fig),
            "--directions",
            "120",
            "--dpi",
            "40",
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert r.returncode == 0, r.stderr
    assert fig.stat().st_size > 1000 and not list(tmp_path.glob(".*part*"))
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "feasible-set", "compute", "s2q-prototype", "--format", "x"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_interrupted_export_leaves_no_files(tmp_path, monkeypatch):
    import trimesh

    real = trimesh.Trimesh.export
    calls = {"n": 0}

    def interrupted(self, *a, **k):
        calls["n"] += 1
        if calls["n"] == 2:
            raise KeyboardInterrupt
        return real(self, *a, **k)

    monkeypatch.setattr(trimesh.Trimesh, "export", interrupted)
    out = tmp_path / "meshes"
    r = runner.invoke(app, ["feasible-set", "compute", "s3q-prototype", "--directions", "60", "--out", str(out)])
    assert r.exit_code == 130 and "no partial output" in r.stderr
    assert not out.exists() or list(out.iterdir()) == []


def test_wrenches_naming_a_folder_is_refused_naming_the_option(tmp_path):
    """``--wrenches ''`` used to read '.' and fail naming no option (issue 14)."""
    out = str(tmp_path / "o" / "f.png")
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--out", out, "--wrenches", ""])
    assert r.exit_code == 2 and "option --wrenches: . is a folder" in r.stderr
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("fmt", [None, "svg", "pdf"])
def test_plot_out_is_a_folder_with_a_fixed_figure_name(tmp_path, fmt):
    """--out is a folder like every other command's; --format picks the figure type (issue 12)."""
    out = tmp_path / "figs" / "new"
    args = ["feasible-set", "plot", "s3q-prototype", "--out", str(out), "--directions", "16", "--refine", "0"]
    r = runner.invoke(app, [*args, "--dpi", "37", *(["--format", fmt] if fmt else [])])
    assert r.exit_code == 0, r.output
    fig = out / f"feasible-sets.{fmt or 'png'}"
    assert sorted(out.iterdir()) == [fig] and f"wrote {fig}" in r.stdout
    assert "design file: " in r.stdout and "s3q-prototype.yaml" in r.stdout
    head = fig.read_bytes()[:8]
    if fmt is None:
        from PIL import Image

        assert head.startswith(b"\x89PNG")
        dpi = Image.open(fig).info["dpi"]
        assert abs(dpi[0] - 37) < 0.1  # --dpi reaches the saved file
    else:
        assert head.startswith(b"%PDF" if fmt == "pdf" else b"<?xml")


def test_plot_out_with_a_figure_suffix_is_still_the_figure_file(tmp_path):
    fig = tmp_path / "old-style.svg"
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", "--out", str(fig), "--directions", "16",
                            "--refine", "0"])  # fmt: skip
    assert r.exit_code == 0, r.output
    assert fig.is_file() and fig.read_bytes().startswith(b"<?xml")


def test_long_wrench_file_is_drawn_decimated_with_every_infeasible_row(tmp_path):
    """Issue 22 item 4: a long --wrenches file used to be one cvxpy solve per row (minutes for 10^5 rows)."""
    import time

    rng = np.random.default_rng(3)
    m = 60_000
    force = [rng.normal(0, 3, m), rng.normal(0, 3, m), rng.normal(-22.66, 4, m)]
    U = np.column_stack([*force, rng.normal(0, 0.3, (m, 3))])
    U[::997, 2] = -80.0  # beyond the total thrust: infeasible whatever the stride
    w = tmp_path / "w.csv"
    w.write_text(
        "t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3\n"
        + "\n".join(f"{k * 1e-3:.6g}," + ",".join(f"{x:.6g}" for x in row) for k, row in enumerate(U))
        + "\n"
    )
    t0 = time.process_time()
    args = ["--out", str(tmp_path), "--wrenches", str(w), "--directions", "150"]
    r = runner.invoke(app, ["feasible-set", "plot", "s3q-prototype", *args])
    cpu = time.process_time() - t0
    assert r.exit_code == 0, r.output
    out = " ".join(r.stdout.split())
    assert "one row in every 3 and all" in out and f"of {m:,} wrench samples drawn" in out
    assert (tmp_path / "feasible-sets.png").is_file()
    assert cpu < 45.0, f"{cpu:.1f} s of CPU time for {m} rows"


def test_decimation_keeps_every_infeasible_row():
    from smqtool.report.feasible_plot import decimate_samples
    from smqtool.wrenchset.wrench_file import WrenchSamples

    m = 10_001
    inside = np.ones(m, dtype=bool)
    inside[[1, 2, 3, 5000, 9999]] = False
    s = WrenchSamples(t=np.arange(m, dtype=float), U=np.zeros((m, 6)), source="x")
    d = decimate_samples(s, inside, max_points=1000)
    assert d.stride == 11 and d.total == m
    assert (~d.inside).sum() == 5 and set(d.samples.t[~d.inside]) == {1.0, 2.0, 3.0, 5000.0, 9999.0}
    assert np.all(np.diff(d.samples.t) > 0) and "one row in every 11 and all 5 infeasible ones" in (d.note or "")
    assert decimate_samples(s, inside).note is None  # under WRENCH_POINTS rows: all drawn
