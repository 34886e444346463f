"""Shared pieces of the command-line layer: the typer app, the error boundary, output helpers.

The ``smqtool.cli`` package is the only code that prints or exits, and
``_SmqGroup.invoke`` is its single error boundary: ``SmqError`` (bad input,
impossible option values) becomes one line on stderr and exit code 2; a failed
verdict (``--require`` not met, trajectory not certified) exits 1.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import typer
from rich.console import Console
from typer.core import TyperGroup

from smqtool.errors import SmqError

__all__ = ["EXIT_BAD_INPUT", "EXIT_OK", "EXIT_VERDICT", "app", "bad_option", "console", "err_console", "print_json"]

EXIT_OK, EXIT_VERDICT, EXIT_BAD_INPUT = 0, 1, 2


class _SmqGroup(TyperGroup):
    """Click group that turns library errors into one clean line and exit code 2."""

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except SmqError as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except MemoryError:
            typer.echo("error: out of memory: reduce the duration, rate, samples or directions asked for", err=True)
            raise typer.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt:
            typer.echo("interrupted: no partial output was kept", err=True)
            raise typer.Exit(130) from None


app = typer.Typer(
    cls=_SmqGroup,
    help="Analysis and design tool for SmQ aerial platforms (quadrotors on passive spherical joints).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)

console = Console()
err_console = Console(stderr=True)


def print_json(data: Any) -> None:
    """Write ``data`` as indented JSON to stdout (keys in insertion order)."""
    sys.stdout.write(json.dumps(data, indent=2) + "\n")


def bad_option(name: str, problem: str) -> SmqError:
    """An error for an impossible option value (exit 2 through the boundary)."""
    return SmqError(f"option {name}: {problem}")


def _version(value: bool) -> None:
    if value:
        from smqtool import __version__

        typer.echo(f"smqtool {__version__}")
        raise typer.Exit(EXIT_OK)


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", help="Print the version and exit.", callback=_version, is_eager=True
    ),
) -> None:
    """Analysis and design tool for SmQ aerial platforms (quadrotors on passive spherical joints)."""
