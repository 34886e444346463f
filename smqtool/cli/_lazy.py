"""Lazy loading of the commands: a command's module is imported only when that command runs.

Each command module registers its command (or command group) on the shared typer
``app`` when it is imported (:mod:`smqtool.cli._common`). Importing all of them at
start-up costs about a second (they import numpy, the solvers, the simulation ...),
so the root group (:class:`LazyGroup`) knows them by :data:`COMMANDS` only: name,
module and the first paragraph of its help, enough for ``smqtool --help`` to list
every command without importing any. ``group.commands`` knows every name from the start;
reading a command (to run it, or for its own ``--help``) imports just its module, and
reading all of them (``group.commands.items()``, shell completion) imports all.

A test checks that :data:`COMMANDS` lists exactly the commands the modules
register, with their help text (``tests/cli/test_lazy_commands.py``).
"""

from __future__ import annotations

import importlib
from collections.abc import ItemsView, Mapping, ValuesView
from typing import Any, NamedTuple

import typer.main
from typer._click import Context, HelpFormatter

from smqtool.cli._common import _SmqGroup

__all__ = ["COMMANDS", "CommandEntry", "LazyGroup"]


class CommandEntry(NamedTuple):
    """A command known before its module is imported."""

    module: str
    #: First paragraph of the command's help (its docstring), shown by ``smqtool --help``.
    help: str


#: Every top-level command, in the order of ``smqtool --help``.
COMMANDS: dict[str, CommandEntry] = {
    "allocate": CommandEntry("smqtool.cli.allocate", "Allocate a wrench (or hover) to thrust vectors."),
    "certify-trajectory": CommandEntry("smqtool.cli.certify", "Certify a task sample by sample (exit 1 if not)."),
    "plan": CommandEntry("smqtool.cli.plan", "Plan a certified trajectory through a route (exit 1 if none)."),
    "check-design": CommandEntry("smqtool.cli.check_design", "Check a design: actuation, hover, capability figures."),
    "compare": CommandEntry("smqtool.cli.compare", "Compare designs side by side, figure by figure."),
    "simulate": CommandEntry("smqtool.cli.simulate", "Fly a task in closed loop and write its report."),
    "run": CommandEntry("smqtool.cli.run", "Check the design, certify the task, simulate it."),
    "design": CommandEntry(
        "smqtool.cli.design_cmd",
        "Design studio: sweep and optimise design families described by a sweep file (docs/studio.md).",
    ),
    "export": CommandEntry("smqtool.cli.export", "Export a design to other tools' formats (MuJoCo MJCF)."),
    "feasible-set": CommandEntry("smqtool.cli.feasible_set", "Feasible force and moment sets, meshes and figures."),
}


#: The value of a command not loaded yet (its name is known from :data:`COMMANDS`).
_UNLOADED: Any = object()


def _load(name: str, into: dict[str, Any]) -> None:
    """Import the module of command ``name`` and put the click commands it registered into ``into``."""
    importlib.import_module(COMMANDS[name].module)
    from smqtool.cli._common import app

    fresh = typer.main.get_command(app)  # a group of every command registered so far
    for key, cmd in dict.items(getattr(fresh, "commands", {})):
        if cmd is not _UNLOADED and dict.get(into, key, _UNLOADED) is _UNLOADED:
            dict.__setitem__(into, key, cmd)


class _LazyCommands(dict):
    """``group.commands``: every name from the start, in :data:`COMMANDS` order (looking names up imports
    nothing); reading a command imports its module, reading them all (``items``, ``values``) every module."""

    def __init__(self, registered: Mapping[str, Any]) -> None:
        super().__init__(dict.fromkeys(COMMANDS, _UNLOADED) | dict(registered))

    def __getitem__(self, name: str) -> Any:
        if dict.get(self, name) is _UNLOADED:
            _load(name, self)
        return dict.__getitem__(self, name)

    def get(self, name: str, default: Any = None) -> Any:
        return self[name] if dict.__contains__(self, name) else default

    def items(self) -> ItemsView[str, Any]:  # type: ignore[override]
        return {k: self[k] for k in dict.keys(self)}.items()

    def values(self) -> ValuesView[Any]:  # type: ignore[override]
        return {k: self[k] for k in dict.keys(self)}.values()


class LazyGroup(_SmqGroup):
    """The root ``smqtool`` group: commands load on first use (module docstring)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.commands = _LazyCommands(self.commands)

    def format_commands(self, ctx: Context, formatter: HelpFormatter) -> None:
        """The "Commands" section of ``--help`` from :data:`COMMANDS` (no command module is imported)."""
        from typer._click.utils import make_default_short_help

        limit = formatter.width - 6 - max(len(name) for name in COMMANDS)
        rows = [(name, make_default_short_help(entry.help, limit)) for name, entry in COMMANDS.items()]
        with formatter.section("Commands"):
            formatter.write_dl(rows)
