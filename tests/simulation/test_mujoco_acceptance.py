"""Issue acceptance checks of the MuJoCo model end to end: the exported file (CLI) and the missing-package exit.

The library-level versions live in test_mjcf.py / test_mujoco_plant.py; these run the real command line.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.io.loader import load_design
from smqtool.simulation.plants.mjcf import platform_to_mjcf

_NO_MUJOCO = "import sys; sys.modules['mujoco'] = None; sys.argv = ['smqtool'] + sys.argv[1:]; " \
    "from smqtool.__main__ import run; run()"  # fmt: skip


def test_cli_export_loads_and_holds_level_for_5_s(tmp_path):
    """``smqtool export mjcf s3q-prototype --out X.xml``: from_xml_path, keyframe hover, 5 s level to 1e-6 rad."""
    mujoco = pytest.importorskip("mujoco")
    out = tmp_path / "x.xml"
    proc = subprocess.run([sys.executable, "-m", "smqtool", "export", "mjcf", "s3q-prototype", "--out", str(out)],
                          capture_output=True, text=True)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    m = mujoco.MjModel.from_xml_path(str(out))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "hover"))
    frame = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "frame")
    worst = 0.0
    for _ in range(int(round(5.0 / m.opt.timestep))):
        mujoco.mj_step(m, d)
        R = d.xmat[frame].reshape(3, 3)
        worst = max(worst, float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))
    assert d.time == pytest.approx(5.0) and worst < 1e-6


@pytest.mark.parametrize("command", ["simulate", "run"])
def test_plant_mujoco_without_the_package_exits_2_naming_it(tmp_path, command):
    """No mujoco importable: ``--plant mujoco`` exits 2 with one line naming the package and its install command."""
    argv = [command, "s3q-prototype", "s3q-hover", "--plant", "mujoco", "--duration", "0.1"]
    argv += ["--out", str(tmp_path / "o")] if command == "run" else ["--json"]
    proc = subprocess.run([sys.executable, "-c", _NO_MUJOCO, *argv], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "mujoco" in lines[0], proc.stderr
    assert 'pip install "smqtool[mujoco]"' in lines[0] and 'pip install ".[mujoco]"' in lines[0], proc.stderr
    assert not (tmp_path / "o").exists()


def test_cli_export_takes_the_design_files_joint_fields_unless_overridden(tmp_path):
    """A design with ``joint_offset`` / ``joint_friction`` exports them; the options override them."""
    src = (load_design("s3q-prototype").path).read_text()
    design = tmp_path / "s3q-offset.yaml"
    design.write_text(
        src.replace("  max_thrust: 11.8", "  max_thrust: 11.8\n  joint_offset: -0.02\n  joint_friction: 0.01")
    )
    p = load_design(str(design)).platform
    assert {q.joint_offset for q in p.quadrotors} == {-0.02} and {q.joint_friction for q in p.quadrotors} == {0.01}
    cli = CliRunner()
    for extra, kw in (
        ([], {}),
        (["--joint-offset", "0", "--joint-friction", "0"], {"joint_offset": 0.0, "joint_friction": 0.0}),
    ):
        out = tmp_path / f"x{len(extra)}.xml"
        r = cli.invoke(app, ["export", "mjcf", str(design), "--out", str(out), *extra])
        assert r.exit_code == 0, r.output
        assert out.read_text() == platform_to_mjcf(p, **kw)
    assert 'pos="0.0 0.0 -0.02"' in (tmp_path / "x0.xml").read_text()
    assert 'pos="0.0 0.0 -0.02"' not in (tmp_path / "x4.xml").read_text()


def test_the_mujoco_extra_installs_the_plants_dependency():
    """``pip install ".[mujoco]"`` installs mujoco (issue 22); CI's ``.[test]`` keeps it too."""
    import tomllib
    from pathlib import Path

    project = tomllib.loads((Path(__file__).parents[2] / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    for extra in ("mujoco", "test"):
        assert any(req.replace(" ", "").startswith("mujoco>=") for req in extras[extra]), extra
