"""Lazy command loading: ``--help`` lists every command without importing it; a command imports its own module."""

from __future__ import annotations

import subprocess
import sys

import typer.main
from typer._click import Context, HelpFormatter
from typer.core import TyperGroup
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.cli._lazy import COMMANDS, LazyGroup

runner = CliRunner()


def _fresh(code: str) -> str:
    """stdout of ``code`` run in a new interpreter (nothing imported by other tests)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()


def _all_loaded() -> LazyGroup:
    group = typer.main.get_command(app)
    assert isinstance(group, LazyGroup)
    dict(group.commands.items())  # iterating loads every command module
    return group


def test_registry_lists_exactly_the_registered_commands_with_their_help():
    group = _all_loaded()
    loaded = dict(dict.items(group.commands))
    assert list(group.commands) == list(COMMANDS)
    assert set(loaded) == set(COMMANDS)
    for name, entry in COMMANDS.items():
        cmd = loaded[name]
        first = (cmd.help or "").split("\n\n")[0].strip()
        assert " ".join(first.split()) == entry.help, name
        assert cmd.callback is None or cmd.callback.__module__ == entry.module, name


def test_help_listing_equals_the_one_built_from_the_loaded_commands():
    group = _all_loaded()
    ctx = Context(group, info_name="smqtool")
    lazy, eager = HelpFormatter(width=80), HelpFormatter(width=80)
    group.format_commands(ctx, lazy)
    TyperGroup.format_commands(group, ctx, eager)  # click's own listing: imports and asks every command
    assert lazy.getvalue() == eager.getvalue()
    assert all(name in lazy.getvalue() for name in COMMANDS)


def test_help_imports_no_command_module_and_no_numba():
    out = _fresh(
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from smqtool.cli import app\n"
        "from smqtool.cli._lazy import COMMANDS\n"
        "r = CliRunner().invoke(app, ['--help'])\n"
        "assert r.exit_code == 0 and all(n in r.stdout for n in COMMANDS), r.stdout\n"
        "mods = sorted({e.module for e in COMMANDS.values()} & set(sys.modules))\n"
        "print(mods, 'numba' in sys.modules)\n"
    )
    assert out == "[] False"


def test_a_command_imports_its_own_module_only():
    out = _fresh(
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from smqtool.cli import app\n"
        "from smqtool.cli._lazy import COMMANDS\n"
        "r = CliRunner().invoke(app, ['check-design', '--help'])\n"
        "assert r.exit_code == 0 and '--require' in r.stdout, r.stdout\n"
        "print(sorted({e.module for e in COMMANDS.values()} & set(sys.modules)))\n"
    )
    assert out == "['smqtool.cli.check_design']"


def test_errors_still_name_the_lazily_loaded_command(tmp_path):
    r = runner.invoke(app, ["check-design", str(tmp_path / "missing.yaml")])
    assert r.exit_code == 2
    assert r.stderr.startswith("error: check-design: "), r.stderr
    r = runner.invoke(app, ["feasible-set", "compute", "--no-such-option"])
    assert r.exit_code == 2
    assert r.stderr.startswith("error: feasible-set compute: "), r.stderr


def test_unknown_command_is_a_usage_error():
    r = runner.invoke(app, ["no-such-command"])
    assert r.exit_code == 2
    assert "no-such-command" in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
