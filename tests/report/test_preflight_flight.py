"""What simulate and run share around the flight (smqtool.report.preflight): the inputs and folder, the files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smqtool.errors import ArgumentError
from smqtool.report.preflight import flight_inputs, flight_lines, write_flight

from .conftest import synthetic_result


def test_flight_inputs_load_and_name_the_default_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    f = flight_inputs("simulate", "s3q-prototype", "s3q-hover", None, None, 2.0, "quadrotors", None)
    assert f.out_dir == Path("smqtool-out/simulate-quadrotors_s3q-prototype_s3q-hover")
    assert f.scenario.duration == 2.0 and f.task.name == "s3q-hover" and f.design.platform.name == "s3q-prototype"
    assert list(f.used) == ["design", "task"] and not f.out_dir.exists()  # checked, not created
    assert flight_inputs("run", "s3q-prototype", "s3q-hover", None, None, None, "rigid", tmp_path / "o").out_dir == (
        tmp_path / "o"
    )


def test_an_unusable_out_is_refused_before_any_file_is_read(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x", encoding="utf-8")
    with pytest.raises(ArgumentError) as exc:
        flight_inputs("simulate", "no-such-design", "no-such-task", None, None, None, "rigid", tmp_path / "file")
    assert exc.value.name == "--out" and "is not a folder" in str(exc.value)


def test_write_flight_writes_the_report_with_the_inputs_provenance(tmp_path: Path) -> None:
    _, res = synthetic_result()
    f = flight_inputs("simulate", "s3q-prototype", "s3q-hover", None, None, None, "rigid", tmp_path / "o")
    prov, paths = write_flight(f, res, ["smqtool", "simulate", "x"], dpi=30)
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["metrics.json", "report.html", "timeseries.csv"]
    doc = json.loads(paths["metrics"].read_text(encoding="utf-8"))
    assert doc["provenance"]["command_line"] == "smqtool simulate x" == prov.command_line
    assert set(doc["provenance"]["files"]) == {"design", "task"}
    lines = flight_lines(res, paths["report"], step=True)
    assert str(lines[0]).startswith("[bold]3. simulate[/bold]") and lines[-1] == f"report: {paths['report']}"
