"""Command-line interface: thin typer commands over the library.

This is the only module that prints or exits, and the single error boundary:
``SmqError`` (bad input, impossible option values) becomes one line on stderr
and exit code 2; a failed verdict (``--require`` not met, trajectory not
certified) exits 1; success exits 0.
"""

from __future__ import annotations

import json
import sys
from typing import Any

import click
import typer
from rich.console import Console
from typer.core import TyperGroup

from smqtool.errors import SmqError

__all__ = ["app", "main"]

EXIT_OK, EXIT_VERDICT, EXIT_BAD_INPUT = 0, 1, 2


class _SmqGroup(TyperGroup):
    """Click group that turns library errors into one clean line and exit code 2."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except SmqError as exc:
            click.echo(f"error: {exc}", err=True)
            raise click.exceptions.Exit(EXIT_BAD_INPUT) from None
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            raise click.exceptions.Exit(130) from None


app = typer.Typer(
    cls=_SmqGroup,
    help="Analysis and design tool for SmQ aerial platforms (quadrotors on passive spherical joints).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

console = Console()


def _print_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2, sort_keys=False) + "\n")


# ---------------------------------------------------------------------------------------------
# check-design
# ---------------------------------------------------------------------------------------------
# (filled in below)


def main() -> None:
    """Console-script entry point (``smqtool``)."""
    app()


if __name__ == "__main__":
    main()
