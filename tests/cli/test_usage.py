"""Usage errors from the parser are one ``error:`` line with exit 2, for every command and group (issue 12).

Bare ``smqtool`` and a bare command group (``smqtool design``) are a request for help: the help on stdout,
exit 0. Usage lines name arguments the usual way (``DESIGN TASK``), not ``{design}``.
"""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import pytest
import typer.main
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def _leaves() -> dict[str, Any]:
    """Every leaf command of the real CLI by its name (``feasible-set plot``)."""
    out: dict[str, Any] = {}

    def walk(cmd: Any, prefix: str) -> None:
        if hasattr(cmd, "commands"):
            for name, sub in cmd.commands.items():
                walk(sub, f"{prefix} {name}".strip())
        else:
            out[prefix] = cmd

    walk(typer.main.get_command(app), "")
    return out


LEAVES = _leaves()
GROUPS = ["design", "export", "feasible-set"]


def _is_argument(p: Any) -> bool:
    return type(p).__name__.endswith("Argument")


def _valid_prefix(cmd: Any) -> list[str]:
    """Placeholder values for every required argument and option: parsing succeeds, nothing is run here."""
    args: list[str] = []
    for p in cmd.params:
        if _is_argument(p) and p.required:
            args += ["x"] * (2 if p.nargs != 1 else 1)
        elif not _is_argument(p) and p.required:
            args += [p.opts[0], "x"]
    return args


def _one_line(r: Any, command: str) -> str:
    assert r.exit_code == 2, (command, r.output)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith(f"error: {command}: ") and lines[0].endswith("(see --help)"), r.stderr
    assert "Usage:" not in r.stderr and "Traceback" not in r.stderr and r.stdout == ""
    return lines[0]


def test_every_command_is_covered():
    assert set(LEAVES) >= {"check-design", "allocate", "certify-trajectory", "simulate", "run", "compare",
                           "feasible-set compute", "feasible-set plot", "export mjcf", "design sweep",
                           "design optimize"}  # fmt: skip


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_missing_argument(name):
    assert "Missing argument" in _one_line(runner.invoke(app, name.split()), name)


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_unknown_option(name):
    r = runner.invoke(app, [*name.split(), *_valid_prefix(LEAVES[name]), "--no-such-option"])
    assert "No such option: --no-such-option" in _one_line(r, name)


@pytest.mark.parametrize("name", sorted(n for n in LEAVES if n != "compare"))  # compare takes any number of designs
def test_extra_argument(name):
    r = runner.invoke(app, [*name.split(), *_valid_prefix(LEAVES[name]), "extra-1", "extra-2"])
    assert "unexpected extra argument" in _one_line(r, name)


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_option_without_its_value(name):
    opt = next(p for p in LEAVES[name].params if not _is_argument(p) and not p.is_flag and p.opts[0] != "--help")
    r = runner.invoke(app, [*name.split(), *_valid_prefix(LEAVES[name]), opt.opts[0]])
    assert f"Option '{opt.opts[0]}' requires" in _one_line(r, name)


@pytest.mark.parametrize(
    "args, name",
    [
        (["certify-trajectory", "d", "t", "--samples", "abc"], "certify-trajectory"),
        (["compare", "a", "b", "--directions", "1.5"], "compare"),
        (["design", "sweep", "s.yaml", "--out", "o", "--workers", "many"], "design sweep"),
        (["allocate", "d", "--wrench", "1", "2", "3", "4", "5", "six"], "allocate"),
        (["run", "d", "t", "--rate", "fast"], "run"),
    ],
)
def test_a_value_of_the_wrong_type(args, name):
    assert "Invalid value" in _one_line(runner.invoke(app, args), name)


@pytest.mark.parametrize("group", GROUPS)
def test_groups_unknown_subcommand_and_option(group):
    assert "No such command 'nope'" in _one_line(runner.invoke(app, [group, "nope"]), group)
    assert "No such option: --nope" in _one_line(runner.invoke(app, [group, "--nope"]), group)
    assert "No such option: --nope" in _one_line(runner.invoke(app, ["--nope"]), "smqtool")


@pytest.mark.parametrize("args", [[], *[[g] for g in GROUPS]])
def test_bare_smqtool_or_group_prints_its_help_on_stdout_exit_0(args):
    r = runner.invoke(app, args, prog_name="smqtool")
    assert r.exit_code == 0 and r.stderr == ""
    assert r.stdout.startswith(" ".join(["Usage: smqtool", *args, "[OPTIONS] COMMAND"]))
    assert "Commands:" in r.stdout


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_usage_line_names_arguments_in_capitals(name):
    r = runner.invoke(app, [*name.split(), "--help"], prog_name="smqtool")
    assert r.exit_code == 0
    usage = r.stdout.splitlines()[0]
    assert "{" not in usage and "}" not in usage, usage
    args = [p for p in LEAVES[name].params if _is_argument(p)]
    assert all(p.name.upper() in usage for p in args), usage
    if name == "design sweep":
        assert usage == "Usage: smqtool design sweep [OPTIONS] SWEEP_FILE"


def test_usage_errors_in_a_real_process():
    smq = [sys.executable, "-m", "smqtool"]
    for args, name, words in (
        (["design", "sweep"], "design sweep", "Missing argument"),
        (["check-design", "s3q-prototype", "--no-such"], "check-design", "No such option"),
    ):
        p = subprocess.run([*smq, *args], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2 and p.stdout == "", p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {name}: ") and words in lines[0], p.stderr
    p = subprocess.run(smq, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0 and p.stderr == ""
    assert p.stdout.startswith("Usage: ") and "smqtool [OPTIONS] COMMAND" in p.stdout.splitlines()[0]
