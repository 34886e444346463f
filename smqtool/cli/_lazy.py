"""Lazy loading of the commands: a command's module is imported only when that command runs.

Each command module registers its command (or command group) on the shared typer
``app`` when it is imported (:mod:`smqtool.cli._common`). Importing all of them at
start-up costs about a second (they import numpy, the solvers, the simulation ...),
so the root group (:class:`LazyGroup`) knows them by :data:`COMMANDS` only: name,
module and the first paragraph of its help, enough for ``smqtool --help`` to list
every command without importing any. Looking a command up by name (to run it, or
for its own ``--help``) imports just its module; asking for all of them (iterating
``group.commands``, shell completion, a misspelt name's suggestions) imports all.

A test checks that :data:`COMMANDS` lists exactly the commands the modules
register, with their help text (``tests/cli/test_lazy_commands.py``).
"""

from __future__ import annotations

import importlib
from collections.abc import ItemsView, Iterator, KeysView, ValuesView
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
    "allocate": CommandEntry(
        "smqtool.cli.allocate",
        "Allocate a wrench (or hover) to thrust vectors.",
    ),
    "certify-trajectory": CommandEntry(
        "smqtool.cli.certify",
        "Certify a task sample by sample (exit 1 if not).",
    ),
    "plan": CommandEntry(
        "smqtool.cli.plan",
        "Plan a certified trajectory through a route (exit 1 if none).",
    ),
    "check-design": CommandEntry(
        "smqtool.cli.check_design",
        "Check a design: actuation, hover, capability figures.",
    ),
    "compare": CommandEntry(
        "smqtool.cli.compare",
        "Compare designs side by side, figure by figure.",
    ),
    "simulate": CommandEntry(
        "smqtool.cli.simulate",
        "Fly a task in closed loop and write its report.",
    ),
    "run": CommandEntry(
        "smqtool.cli.run",
        "Check the design, certify the task, simulate it.",
    ),
    "design": CommandEntry(
        "smqtool.cli.design_cmd",
        "Design studio: sweep and optimise design families described by a sweep file (docs/studio.md).",
    ),
    "export": CommandEntry("smqtool.cli.export", "Export a design to other tools' formats (MuJoCo MJCF)."),
    "feasible-set": CommandEntry(
        "smqtool.cli.feasible_set",
        "Feasible force and moment sets, meshes and figures.",
    ),
}


def _load(name: str, into: dict[str, Any]) -> None:
    """Import the module of command ``name`` and add the click commands it registered to ``into``."""
    importlib.import_module(COMMANDS[name].module)
    from smqtool.cli._common import app

    fresh = typer.main.get_command(app)  # a group of every command registered so far
    for key, cmd in dict.items(getattr(fresh, "commands", {})):
        if not dict.__contains__(into, key):
            dict.__setitem__(into, key, cmd)


class _LazyCommands(dict):
    """``group.commands``: a name lookup loads that command; iteration loads them all."""

    def _one(self, name: object) -> None:
        if isinstance(name, str) and name in COMMANDS and not dict.__contains__(self, name):
            _load(name, self)

    def _all(self) -> None:
        for name in COMMANDS:
            self._one(name)

    def __contains__(self, name: object) -> bool:
        self._one(name)
        return dict.__contains__(self, name)

    def __getitem__(self, name: str) -> Any:
        self._one(name)
        return dict.__getitem__(self, name)

    def get(self, name: str, default: Any = None) -> Any:
        self._one(name)
        return dict.get(self, name, default)

    def _order(self) -> list[str]:
        self._all()
        keys = [k for k in COMMANDS if dict.__contains__(self, k)]
        return keys + [k for k in dict.keys(self) if k not in COMMANDS]

    def __iter__(self) -> Iterator[str]:
        return iter(self._order())

    def __len__(self) -> int:
        self._all()
        return dict.__len__(self)

    def keys(self) -> KeysView[str]:  # type: ignore[override]
        return {k: None for k in self._order()}.keys()

    def items(self) -> ItemsView[str, Any]:  # type: ignore[override]
        return {k: dict.__getitem__(self, k) for k in self._order()}.items()

    def values(self) -> ValuesView[Any]:  # type: ignore[override]
        return {k: dict.__getitem__(self, k) for k in self._order()}.values()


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
