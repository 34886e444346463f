"""Finding input files by name: ./designs/ of the working directory first, then the bundled copy (issue 12)."""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.errors import DesignError, TaskError
from smqtool.io.loader import designs_dir, load_design, resolve_design_path
from smqtool.simulation.scenario.reader import load_scenario, resolve_scenario_path
from smqtool.trajectory.tasks.reader import load_task_spec, resolve_task_path


def _local_copy(tmp_path: Path, rel: str, old: str, new: str) -> Path:
    src = designs_dir() / rel
    dst = tmp_path / "designs" / rel
    dst.parent.mkdir(parents=True, exist_ok=True)
    text = src.read_text(encoding="utf-8")
    assert old in text
    dst.write_text(text.replace(old, new, 1), encoding="utf-8")
    return dst


def test_a_name_is_looked_up_in_the_working_directory_first(tmp_path, monkeypatch):
    d = _local_copy(tmp_path, "s3q-prototype.yaml", "name: s3q-prototype", "name: local-s3q")
    t = _local_copy(tmp_path, "tasks/s3q-hover.yaml", "name: s3q-hover", "name: local-hover")
    s = _local_copy(tmp_path, "scenarios/s3q-hover-lab.yaml", "name: s3q-hover-lab", "name: local-lab")
    monkeypatch.chdir(tmp_path)
    assert resolve_design_path("s3q-prototype") == d and d.is_absolute()
    assert load_design("s3q-prototype").platform.name == "local-s3q"
    assert resolve_task_path("s3q-hover") == t and load_task_spec("s3q-hover").name == "local-hover"
    assert resolve_scenario_path("s3q-hover-lab") == s and load_scenario("s3q-hover-lab").name == "local-lab"
    # names without a local copy still come from the bundled folder
    assert resolve_task_path("s3q-rectangle") == designs_dir() / "tasks" / "s3q-rectangle.yaml"
    assert load_design("s2q-prototype").path == designs_dir() / "s2q-prototype.yaml"


def test_without_a_local_folder_the_bundled_copy_is_used(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_design_path("s3q-prototype") == designs_dir() / "s3q-prototype.yaml"
    with pytest.raises(TaskError, match="no such task file or bundled task"):
        resolve_task_path("no-such-task")


def test_a_file_that_cannot_be_accessed_is_one_design_error(monkeypatch):
    def deny(self: Path) -> bool:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "is_file", deny)
    with pytest.raises(DesignError, match="cannot access the file") as e:
        resolve_design_path("s3q-prototype")
    assert "\n" not in str(e.value)
    with pytest.raises(TaskError, match="cannot access the file"):
        resolve_task_path("s3q-hover")
