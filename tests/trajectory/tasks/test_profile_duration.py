"""A profile task flown for under 1 ms is one line naming the task file and its duration (issue 22, item 4)."""

import shutil
import warnings

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


@pytest.fixture(scope="module")
def profile_task(tmp_path_factory):
    out = tmp_path_factory.mktemp("prof")
    r = runner.invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--time-optimal", "--out", str(out)]
    )
    assert r.exit_code == 0, r.output
    return out / "s3q-rectangle-time-optimal.yaml"


def test_a_profile_task_scaled_to_1e_300_s_is_one_line_naming_the_task_file(profile_task, tmp_path):
    for f in profile_task.parent.iterdir():
        shutil.copy(f, tmp_path / f.name)
    task = tmp_path / profile_task.name
    task.write_text(task.read_text().replace("time_scale: 1.0", "time_scale: 1.0e-300"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy overflow warning on the way
        r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", str(task)])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and task.name in lines[0] and "too short" in lines[0] and "--rate" not in lines[0], lines
