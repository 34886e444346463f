"""``smqtool export mjcf`` through CliRunner and a real subprocess."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.loader import load_design
from smqtool.simulation.plants.mjcf import platform_to_mjcf

runner = CliRunner()


def test_writes_the_library_xml(tmp_path):
    out = tmp_path / "sub" / "s3q.xml"
    r = runner.invoke(app, ["export", "mjcf", "s3q-prototype", "--out", str(out), "--thrust-lag", "0.02",
                            "--joint-offset", "0.01", "--cone-sides", "24"])  # fmt: skip
    assert r.exit_code == 0, r.output
    p = load_design("s3q-prototype").platform
    assert out.read_text() == platform_to_mjcf(p, thrust_lag=0.02, joint_offset=0.01, cone_sides=24)
    assert str(out) in r.stdout
    assert not [f for f in out.parent.iterdir() if f.name != "s3q.xml"]  # no temporary left behind


def test_exported_file_loads_in_mujoco(tmp_path):
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "s2q.xml"
    r = runner.invoke(app, ["export", "mjcf", "s2q-prototype", "-o", str(out), "--fixed-frame"])
    assert r.exit_code == 0, r.output
    m = mujoco.MjModel.from_xml_path(str(out))
    p = load_design("s2q-prototype").platform
    assert m.nq == 3 * p.n and m.nu == 4 * p.n and m.ntendon == 8 * p.n
    np.testing.assert_allclose(m.opt.gravity, [0, 0, p.gravity])


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--cone-sides", "7"], "--cone-sides"),
        (["--cone-sides", "x"], "--cone-sides"),
        (["--cone-sides", "10000000"], "--cone-sides"),  # used to take > 20 s (issue 14)
        (["--cone-sides", "1" + "0" * 400], "--cone-sides"),
        (["--cone-fit", "best"], "--cone-fit"),
        (["--thrust-lag", "-1"], "--thrust-lag"),
        (["--joint-friction", "nan"], "--joint-friction"),
        (["--solref-stop", "0.001"], "--solref-stop"),
        (["--timestep", "0"], "--timestep"),
        (["--joint-offset", "3"], "--joint-offset"),
    ],
)
def test_bad_options_exit_2_one_line_and_write_nothing(tmp_path, args, needle):
    out = tmp_path / "x.xml"
    r = runner.invoke(app, ["export", "mjcf", "s3q-prototype", "--out", str(out), *args])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    named = f"option {needle}:" in lines[0] or f"Invalid value for '{needle}':" in lines[0]  # ours, or typer's
    assert len(lines) == 1 and lines[0].startswith("error:") and named, r.stderr
    assert not out.exists() and not list(tmp_path.iterdir())


def test_cone_sides_bound_is_stated(tmp_path):
    out = str(tmp_path / "x.xml")
    r = runner.invoke(app, ["export", "mjcf", "s3q-prototype", "--out", out, "--cone-sides", "2048"])
    assert r.exit_code == 2 and "must be an even number in [8, 1024], got 2048" in r.stderr


def test_bad_design_and_directory_target(tmp_path):
    r = runner.invoke(app, ["export", "mjcf", "no-such-design", "--out", str(tmp_path / "x.xml")])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "no-such-design" in r.stderr
    r = runner.invoke(app, ["export", "mjcf", "s3q-prototype", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "--out" in r.stderr


def test_help_and_real_subprocess(tmp_path):
    r = runner.invoke(app, ["export", "mjcf", "--help"])
    assert r.exit_code == 0 and "--joint-offset" in r.stdout and "--cone-fit" in r.stdout
    out = tmp_path / "hex.xml"
    proc = subprocess.run([sys.executable, "-m", "smqtool", "export", "mjcf", "s6q-hexagon", "--out", str(out)],
                          capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert out.read_text().startswith("<?xml") and "h300_thrust" in out.read_text()


def test_out_below_a_file_is_refused_naming_the_option(tmp_path):
    """Used to fail late naming only the .part temporary (issue 14)."""
    (tmp_path / "existing.txt").write_text("x")
    r = runner.invoke(app, ["export", "mjcf", "s3q-prototype", "--out", str(tmp_path / "existing.txt" / "m.xml")])
    assert r.exit_code == 2 and "option --out: cannot create file" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["existing.txt"]
