"""The thin CLI (issue 23, item 3): commands compose library calls, options are checked by typer, and a
threshold on an unknown figure is refused before anything is printed."""

import ast
import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()
CLI = Path(__file__).resolve().parents[2] / "smqtool" / "cli"
COMMAND_MODULES = ("allocate", "certify", "check_design", "compare", "design_cmd", "export", "feasible_set", "plan",
                   "run", "simulate")  # fmt: skip


def _cli_imports(module: str) -> set[str]:
    tree = ast.parse((CLI / f"{module}.py").read_text(encoding="utf-8"))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("smqtool.cli"):
            if node.module == "smqtool.cli":  # `from smqtool.cli import x`: a module x counts as smqtool.cli.x
                found.update(
                    f"smqtool.cli.{a.name}" if (CLI / f"{a.name}.py").exists() else node.module for a in node.names
                )
            else:
                found.add(node.module)
    return found


@pytest.mark.parametrize("module", COMMAND_MODULES)
def test_a_command_imports_no_other_command(module):
    """``run`` used to import ``certify._cert_dict`` and ``simulate``'s helpers: a command module imports only the
    CLI's shared modules (the boundary, the thresholds, the time-optimal options) and the library."""
    shared = {"smqtool.cli", "smqtool.cli._common", "smqtool.cli._interrupt"}
    own = {"simulate": {"smqtool.cli._campaign"}}
    allowed = shared | own.get(module, set())
    assert _cli_imports(module) <= allowed


def test_no_command_module_builds_a_json_document_or_redefines_a_shared_option():
    for module in COMMAND_MODULES:
        text = (CLI / f"{module}.py").read_text(encoding="utf-8")
        assert not re.search(r"^(DpiOpt|RequireOpt|SolverOpt) = ", text, re.M), module
        assert "def parse_dpi" not in text and "def _choice" not in text and "def _int(" not in text, module
        assert "_cert_dict" not in text and "def summary(" not in text, module


@pytest.mark.parametrize(
    "args, option",
    [
        (["allocate", "s3q-prototype", "--hover", "--solver", "fastest"], "--solver"),
        (["simulate", "s3q-prototype", "s3q-hover", "--plant", "jet"], "--plant"),
        (["run", "s3q-prototype", "s3q-hover", "--solver", "AUTO"], "--solver"),
        (["compare", "s3q-prototype", "s2q-prototype", "--directions", "7"], "--directions"),
        (["compare", "s3q-prototype", "s2q-prototype", "--grid", "20001"], "--grid"),
        (["design", "sweep", "s.yaml", "--out", "o", "--workers", "-1"], "--workers"),
        (["design", "optimize", "s.yaml", "--out", "o", "--budget", "0"], "--budget"),
        (["feasible-set", "compute", "s3q-prototype", "--method", "exact"], "--method"),
        (["export", "mjcf", "s3q-prototype", "--out", "m.xml", "--cone-fit", "best"], "--cone-fit"),
        (["certify-trajectory", "s3q-prototype", "s3q-hover", "--samples", "1"], "--samples"),
    ],
)
def test_typer_checks_the_option_with_one_line_naming_it(args, option, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith("error: ") and f"Invalid value for '{option}': " in line and line.endswith("(see --help)")
    assert r.stdout == "" and list(tmp_path.iterdir()) == []


def test_run_json_with_a_threshold_on_an_unknown_figure_prints_nothing_and_exits_2(tmp_path):
    """It used to print the whole --json document first, then refuse the threshold (a partial output)."""
    out = tmp_path / "o"
    args = ["run", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--out", str(out), "--json",
            "--require", "simulation.no_such_figure<=1"]  # fmt: skip
    r = runner.invoke(app, args)
    assert r.exit_code == 2, r.output
    assert r.stdout == "" and "no_such_figure" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    ok = runner.invoke(app, [*args[:-1], "simulation.position_rms_m<=1"])
    assert ok.exit_code == 0, ok.output
    assert json.loads(ok.stdout)["simulation"]["position_rms_m"] <= 1


def test_certify_reads_the_uncertainty_file_before_any_output(tmp_path):
    """A bad --uncertainty used to be read after the CSV, plots and retimed task were written (files left)."""
    out = tmp_path / "o"
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-hover", "--samples", "5", "--time-scale",
                            "--out", str(out), "--uncertainty", str(tmp_path / "missing.yaml")])  # fmt: skip
    assert r.exit_code == 2, r.output
    assert len(r.stderr.strip().splitlines()) == 1 and "missing.yaml" in r.stderr and r.stdout == ""
    assert not out.exists() and list(tmp_path.iterdir()) == []
